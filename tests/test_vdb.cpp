// OpenVDB (core/vdb.cpp and its module): grids written here with OpenVDB itself (a level set of the
// ball, a fog volume, a rotated grid, files of several grids), read back as dense volumes; the
// ball's level set baked at the defaults gives docs/mapping.md §7's figures.
#include "core/error.h"
#include "core/volume.h"
#include "core/volume_io.h"
#include "test_util.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <fstream>

using namespace homotex;

namespace {

void write_grids(const std::string& path, openvdb::GridPtrVec grids)
{
    openvdb::initialize();
    openvdb::io::File f(path);
    f.write(grids);
    f.close();
}

// The ball of docs/mapping.md §7: radius 30 about (50, 50, 50), 1-unit voxels, a band of 3 voxels.
openvdb::FloatGrid::Ptr ball_level_set()
{
    openvdb::initialize();
    auto g = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(30.0f, openvdb::Vec3f(50, 50, 50), 1.0f, 3.0f);
    g->setName("ball");
    return g;
}

}   // namespace

TEST_CASE("OpenVDB: a level set read dense over its band, negated (inside positive), at its transform", "[io][vdb]")
{
    test::TempDir dir("vdb");
    const openvdb::FloatGrid::Ptr ball = ball_level_set();
    write_grids(dir.file("ball.vdb"), {ball});
    const Volume v = read_volume(dir.file("ball.vdb"));
    // The band's bounding box (about 3 voxels beyond the radius), and one voxel more around it.
    const openvdb::CoordBBox band = ball->evalActiveVoxelBoundingBox();
    CHECK(v.nx == band.dim().x() + 2);
    CHECK(v.ny == band.dim().y() + 2);
    CHECK(v.nz == band.dim().z() + 2);
    CHECK((v.origin - Vec3(band.min().x() - 1, band.min().y() - 1, band.min().z() - 1)).norm() < 1e-12);
    CHECK(v.level_set);
    const VolumeStats st = volume_stats(v);
    CHECK(st.suggested_iso == 0);
    CHECK(st.suggested_by == IsoRule::level_set);
    CHECK((v.spacing - Vec3(1, 1, 1)).norm() < 1e-12);
    CHECK(v.axes == Mat3::Identity());
    CHECK(v.units == "unknown");
    CHECK(v.format == "OpenVDB level set 'ball' (float, grid 1 of 1), values negated: inside positive");
    // Inside the band, 30 - |p - c| (the distance, positive inside); beyond it, the band's +-3.
    double worst = 0;
    for (int k = 0; k < v.nz; ++k)
        for (int j = 0; j < v.ny; ++j)
            for (int i = 0; i < v.nx; ++i) {
                const double d = 30 - (v.position(i, j, k) - Vec3(50, 50, 50)).norm();
                if (std::abs(d) < 2) worst = std::max(worst, std::abs(v.at(i, j, k) - d));
                if (d > 4) REQUIRE(v.at(i, j, k) == 3.0f);
                if (d < -4) REQUIRE(v.at(i, j, k) == -3.0f);
            }
    CHECK(worst < 1e-4);
}

TEST_CASE("OpenVDB: a fog volume, a double grid, a rotated and scaled transform, the grid chosen by --grid", "[io][vdb]")
{
    test::TempDir dir("vdb_grids");
    openvdb::initialize();
    auto ls = ball_level_set();
    openvdb::FloatGrid::Ptr fog = ls->deepCopy();
    openvdb::tools::sdfToFogVolume(*fog);   // 0 outside, rising to 1 inside
    fog->setName("density");
    // A double grid under an affine transform: voxels 0.5 x 0.5 x 2, turned about (1, 2, 2).
    auto dbl = openvdb::DoubleGrid::create(0.0);
    dbl->setName("temperature");
    const Mat3 turn = Eigen::AngleAxisd(0.5, Vec3(1, 2, 2).normalized()).toRotationMatrix();
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    for (int a = 0; a < 3; ++a)
        for (int r = 0; r < 3; ++r) m(a, r) = turn(r, a) * (a == 2 ? 2.0 : 0.5);   // (OpenVDB's matrices act on row vectors)
    m.setTranslation(openvdb::Vec3d(10, -5, 3));
    dbl->setTransform(openvdb::math::Transform::createLinearTransform(m));
    auto acc = dbl->getAccessor();
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 5; ++i) acc.setValue(openvdb::Coord(i + 2, j - 1, k), 100.0 * i + 10.0 * j + k + 0.5);
    auto velocity = openvdb::Vec3SGrid::create();
    velocity->setName("v");
    velocity->tree().setValue(openvdb::Coord(0, 0, 0), openvdb::Vec3s(1, 0, 0));
    write_grids(dir.file("scene.vdb"), {fog, dbl, velocity});

    const std::string scene = dir.file("scene.vdb");
    CHECK(test::read_error(scene) ==
          scene + ": holds 2 float or double grids; choose one with --grid NAME: 'density' (fog volume, float, " + std::to_string(fog->activeVoxelCount()) +
              " active voxels); 'temperature' (grid, double, 60 active voxels); 'v' (grid, vec3s, 1 active voxels)");
    ReadOptions o;
    o.grid = "density";
    const Volume f = read_volume(scene, o);
    CHECK(f.format == "OpenVDB fog volume 'density' (float, grid 1 of 3)");
    CHECK(f.at(f.nx / 2, f.ny / 2, f.nz / 2) == 1.0f);
    CHECK(f.at(0, 0, 0) == 0.0f);
    CHECK(!f.level_set);
    o.grid = "temperature";
    const Volume t = read_volume(scene, o);
    CHECK(t.nx == 7);   // 5 x 3 x 4 active, and a voxel around them
    CHECK(t.ny == 5);
    CHECK(t.nz == 6);
    CHECK((t.spacing - Vec3(0.5, 0.5, 2)).norm() < 1e-12);
    CHECK((t.axes - turn).norm() < 1e-12);
    // Sample (1, 1, 1) is voxel (2, -1, 0): its world position through OpenVDB's transform.
    const openvdb::Vec3d w = dbl->transform().indexToWorld(openvdb::Vec3d(2, -1, 0));
    CHECK((t.axes * t.position(1, 1, 1) - Vec3(w.x(), w.y(), w.z())).norm() < 1e-9);
    CHECK(t.at(1, 1, 1) == 0.5f);
    CHECK(t.at(5, 3, 4) == float(100.0 * 4 + 10.0 * 2 + 3 + 0.5));
    CHECK(t.at(0, 0, 0) == 0.0f);   // the background around the active voxels
    o.grid = "v";
    CHECK(test::read_error(scene, o) ==
          scene + ": grid 'v' (grid, vec3s, 1 active voxels) holds vec3s values: homotex reads float and double grids (a level set or a fog volume)");
    o.grid = "none";
    CHECK(test::read_error(scene, o).rfind(scene + ": no grid 'none' here; the grids are: 'density' ", 0) == 0);
}

TEST_CASE("OpenVDB: not linked by the executable (its start-up does not pay for it)", "[io][vdb]")
{
    // (This test program links OpenVDB to write its grids, so only the executable is asked.)
    CHECK(test::homotex_libraries().find("openvdb") == std::string::npos);
}

TEST_CASE("bad OpenVDB input: one line naming the file", "[io][vdb]")
{
    test::TempDir dir("vdb_bad");
    std::ofstream(dir.file("text.vdb")) << "not a VDB file";
    CHECK(test::read_error(dir.file("text.vdb")) == dir.file("text.vdb") + ": cannot read as OpenVDB: not a VDB file");
    openvdb::initialize();
    auto empty = openvdb::FloatGrid::create(0.0f);
    empty->setName("nothing");
    write_grids(dir.file("empty.vdb"), {empty});
    CHECK(test::read_error(dir.file("empty.vdb")) == dir.file("empty.vdb") + ": grid 'nothing' has no active voxels");
    auto ints = openvdb::Int32Grid::create(0);
    ints->setName("labels");
    ints->tree().setValue(openvdb::Coord(1, 2, 3), 7);
    write_grids(dir.file("ints.vdb"), {ints});
    CHECK(test::read_error(dir.file("ints.vdb")) ==
          dir.file("ints.vdb") + ": no float or double grid to read; the grids are: 'labels' (grid, int32, 1 active voxels)");
    auto frustum = ball_level_set();
    frustum->setTransform(openvdb::math::Transform::createFrustumTransform(openvdb::BBoxd(openvdb::Vec3d(0, 0, 0), openvdb::Vec3d(100, 100, 100)), 0.5, 10, 1));
    write_grids(dir.file("frustum.vdb"), {frustum});
    CHECK(test::read_error(dir.file("frustum.vdb")) ==
          dir.file("frustum.vdb") + ": grid 'ball': its transform (NonlinearFrustumMap) is not linear: homotex reads linear grids");
    write_grids(dir.file("ball.vdb"), {ball_level_set()});
    ReadOptions small;
    small.max_voxels = 1000;
    CHECK(test::read_error(dir.file("ball.vdb"), small) ==
          dir.file("ball.vdb") + ": dims 67x67x67 (300763 voxels) exceed the limit of 1000 voxels (--max-voxels)");
    const std::string bytes = test::file_bytes(dir.file("ball.vdb"));
    std::ofstream(dir.file("cut.vdb"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    const std::string cut = test::read_error(dir.file("cut.vdb"));
    CHECK(cut.rfind(dir.file("cut.vdb") + ": cannot read as OpenVDB: ", 0) == 0);
    CHECK(cut.find('\n') == std::string::npos);
}

TEST_CASE("the ball's OpenVDB level set bakes at the defaults with docs/mapping.md §7's figures", "[cli][vdb][slow]")
{
    test::TempDir dir("vdb_bake");
    write_grids(dir.file("ball.vdb"), {ball_level_set()});
    REQUIRE(test::run_homotex("models skin -o '" + dir.file("skin.png") + "'").exit_code == 0);
    const auto r = test::run_homotex("bake '" + dir.file("ball.vdb") + "' --pattern '" + dir.file("skin.png") + "' --pattern-size 5 -o '" +
                                     dir.file("ball.glb") + "' --report '" + dir.file("ball.json") + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("iso 0 (suggested: the file's level set: its zero)") != std::string::npos);
    test::check_validator_clean(dir.file("ball.glb"));
    std::ifstream in(dir.file("ball.json"));
    const nlohmann::json j = nlohmann::json::parse(in);
    CHECK(j["inputs"]["format"] == "OpenVDB level set 'ball' (float, grid 1 of 1), values negated: inside positive");
    CHECK(j["mesh"]["closed_manifold"] == true);
    // §7's row for 5 world units per instance: area scale 0.89 / 1.02 / 1.13, anisotropy 1.21
    // median (the margins of tests/test_bake.cpp's ball).
    const nlohmann::json& s = j["scale"];
    CHECK(s["area_p5"].get<double>() == Approx(0.89).margin(0.05));
    CHECK(s["area_median"].get<double>() == Approx(1.02).margin(0.02));
    CHECK(s["area_p95"].get<double>() == Approx(1.13).margin(0.03));
    CHECK(s["anisotropy_median"].get<double>() == Approx(1.21).margin(0.05));
}
