// Patch sets: joins, poles and orientation of the Utah teapot; creases; tessellation within its
// chordal error and welded without cracks; the pattern continuous across smooth joins; texels
// evaluated at their true (u, v); the teapot's signed distance volume.
#include "bake/bake.h"
#include "export/gltf_reader.h"
#include "extract/mesh_analysis.h"
#include "extract/patch_joins.h"
#include "extract/tessellate.h"
#include "models/patterns.h"
#include "models/teapot.h"
#include "render/mesh_probe.h"
#include "test_util.h"

#include <algorithm>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

using namespace homotex;

namespace {

// Two bilinear squares sharing the edge x = 1 (y from 0 to 1), the second turned by `angle`
// degrees about that edge.
std::vector<BezierPatch> hinge(double angle)
{
    const double a = angle * M_PI / 180;
    BezierPatch p, q;
    p.n = p.m = q.n = q.m = 1;
    p.P = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}};
    q.P = {{1, 0, 0}, {1, 1, 0}, {1 + std::cos(a), 0, std::sin(a)}, {1 + std::cos(a), 1, std::sin(a)}};
    return {p, q};
}

Box bounds_of(const Mesh& m, double grow)
{
    Box b = mesh_bounds(m);
    b.lo.array() -= grow;
    b.hi.array() += grow;
    return b;
}

}   // namespace

TEST_CASE("patches: the teapot has 52 joins, 8 poles, 16 open sides in 4 connected sets, and is oriented outwards", "[patches]")
{
    std::vector<BezierPatch> P = models::utah_teapot();
    REQUIRE(P.size() == 32);
    const PatchTopology topo = orient_patches(P, 1e-9);
    CHECK(topo.joins.size() == 52);
    CHECK(topo.poles.size() == 8);   // 4 at the lid's knob, 4 at the bottom's centre
    CHECK(topo.open.size() == 16);   // rim's inner edge, lid's outer edge, handle's and spout's ends
    CHECK(topo.components == 4);   // body (rim, body, bottom), lid, handle, spout
    CHECK(topo.unorientable == 0);
    CHECK(topo.flipped.size() == 32);   // the file's normals point inwards
    CHECK(topo.creases().empty());
    for (const PatchJoin& j : topo.joins) CHECK(j.max_angle < 1e-3);
    // Outwards: on the body's equator the normal points away from the axis.
    for (int p = 4; p < 12; ++p) {
        const auto f = patch_frame(P[std::size_t(p)], 0.5, 0.5);
        REQUIRE(f);
        CHECK(f->N.dot(Vec3(f->P.x(), f->P.y(), 0).normalized()) > 0.5);
    }
    // A patch given the other way round is turned back, and nothing else changes.
    std::vector<BezierPatch> Q = models::utah_teapot();
    for (int i = 0; i <= 3; ++i)
        std::swap(Q[6].P[std::size_t(4 * i)], Q[6].P[std::size_t(4 * i + 3)]), std::swap(Q[6].P[std::size_t(4 * i + 1)], Q[6].P[std::size_t(4 * i + 2)]);
    const PatchTopology tq = orient_patches(Q, 1e-9);
    CHECK(tq.flipped.size() == 31);
    CHECK(std::find(tq.flipped.begin(), tq.flipped.end(), 6) == tq.flipped.end());
    for (std::size_t p = 0; p < 32; ++p) CHECK(Q[p].P == P[p].P);
}

TEST_CASE("patches: a join at an angle is reported as a crease, a flat one is not", "[patches]")
{
    for (double angle : {0.0, 0.3, 2.0, 90.0}) {
        std::vector<BezierPatch> P = hinge(angle);
        const PatchTopology topo = orient_patches(P, 1e-9);
        REQUIRE(topo.joins.size() == 1);
        CHECK(topo.joins[0].max_angle == Approx(angle).margin(1e-6));
        CHECK(topo.creases().size() == (angle > 0.5 ? 1u : 0u));
        CHECK(topo.open.size() == 6);
    }
}

TEST_CASE("patches: the tessellation stays within its chordal error and is welded at every join", "[patches]")
{
    std::vector<BezierPatch> P = models::utah_teapot();
    const PatchTopology topo = orient_patches(P, 1e-9);
    for (double e : {0.02, 0.005}) {
        TessellateOptions o;
        o.max_error = e;
        const PatchMesh pm = tessellate(P, topo, o, "teapot");
        CHECK(pm.max_error <= e);
        REQUIRE(pm.patch.size() == pm.mesh.triangle_count());
        REQUIRE(pm.params.size() == 6 * pm.mesh.triangle_count());
        const MeshAnalysis an = analyze_mesh(pm.mesh, false);
        CHECK(an.degenerate_triangles == 0);
        CHECK(an.misoriented_edges == 0);
        CHECK(an.nonmanifold_edges == 0);
        CHECK(an.components == 4);
        CHECK(an.volume > 0);
        // No cracks: the only boundary edges are those of the open sides, one per grid segment.
        std::size_t open_segments = 0;
        for (const PatchSide& s : topo.open) open_segments += std::size_t(pm.segments[std::size_t(s.patch)][s.side % 2 == 0 ? 0 : 1]);
        CHECK(an.boundary_edges == open_segments);
        // Every triangle corner's (u, v) is where the corner is.
        for (std::size_t t = 0; t < pm.mesh.triangle_count(); t += 7)
            for (int k = 0; k < 3; ++k) {
                const float* q = &pm.params[6 * t + 2 * std::size_t(k)];
                CHECK((evaluate(P[pm.patch[t]], q[0], q[1]).S - mesh_vertex(pm.mesh, pm.mesh.indices[3 * t + std::size_t(k)])).norm() < 1e-5);
            }
        // Chordal error, measured independently: random surface points to the mesh (CGAL).
        const std::vector<Mesh> parts{pm.mesh};
        const MeshProbe probe(parts);
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> U(0, 1);
        double worst = 0;
        for (int k = 0; k < 4000; ++k) {
            const Vec3 s = evaluate(P[std::size_t(k % 32)], U(rng), U(rng)).S;
            worst = std::max(worst, probe.nearest(s).distance);
        }
        CHECK(worst <= e);
        CHECK(worst > e / 20);   // and not far finer than asked
    }
}

TEST_CASE("patches: with the curvature blended across joins the pattern is continuous there, without it steps", "[patches]")
{
    std::vector<BezierPatch> P = models::utah_teapot();
    const PatchTopology topo = orient_patches(P, 1e-9);
    TessellateOptions o;
    o.max_error = 0.01;
    const Mesh m = tessellate(P, topo, o, "teapot").mesh;
    MappingParams mp;
    mp.box = bounds_of(m, 0.065);
    mp.density = 1 / 0.5;
    double blended = 0, raw = 0;
    for (double blend : {0.25, 0.0}) {
        double& worst = blend > 0 ? blended : raw;
        for (const PatchJoin& j : topo.joins)
            for (int i = 0; i <= 64; ++i) {
                const double t = i / 64.0;
                const Vec2 a = side_param(j.a.side, t), b = side_param(j.b.side, 1 - t);
                const auto fa = joined_frame(P, topo, j.a.patch, a.x(), a.y(), blend);
                const auto fb = joined_frame(P, topo, j.b.patch, b.x(), b.y(), blend);
                REQUIRE(fa);
                REQUIRE(fb);
                CHECK((fa->P - fb->P).norm() < 1e-12);
                const MapResult ra = map_frame(*fa, mp), rb = map_frame(*fb, mp);
                worst = std::max(worst, (ra.uv - rb.uv).norm());
            }
    }
    CHECK(blended < 1e-4);   // 1.6e-5 measured (near corners, where the corrections of two joins add)
    CHECK(raw > 0.05);   // the rim, body, bottom, handle, spout and lid joins differ in curvature
    // Away from joins the blend changes nothing.
    for (int p = 0; p < 32; ++p) {
        const auto f0 = joined_frame(P, topo, p, 0.5, 0.5, 0.0), f1 = joined_frame(P, topo, p, 0.5, 0.5, 0.05);
        REQUIRE(f0);
        REQUIRE(f1);
        CHECK((f0->W - f1->W).norm() == 0);
    }
}

TEST_CASE("patches: every texel is the mapping at its true (u, v) on the patch", "[patches]")
{
    std::vector<BezierPatch> P = read_bpt(std::string(HOMOTEX_SOURCE_DIR) + "/models/patch.bpt");
    const PatchTopology topo = orient_patches(P, 1e-9);
    TessellateOptions o;
    o.max_error = 0.5;   // coarse: the triangles are far from the patch, the texels are not
    const PatchMesh pm = tessellate(P, topo, o, "patch");
    const Image pattern = models::skin(128, 1);
    BakeParams bp;
    bp.pattern_size = 5;
    bp.box = bounds_of(pm.mesh, 0.4);
    bp.max_texture = 1024;
    bp.solve_seams = false;   // the texels as evaluated (the seam solve moves those along the seams)
    const BakeResult br = bake_patches(pm, P, topo, pattern, bp, "patch");
    CHECK(br.texels.planar_texels == 0);
    CHECK(br.texels.max_move > 0.1);   // texel points left their triangles for the patch
    MappingParams mp;
    mp.box = bp.box;
    mp.density = 1 / bp.pattern_size;
    const Image filtered = bake_pattern(pattern, br.stats.texel_size, bp.pattern_size);
    long checked = 0;
    double worst = 0;
    for (const Chart& c : br.atlas.charts) {
        const auto& owner = br.atlas.owner[std::size_t(c.page)];
        const int pw = br.atlas.pages[std::size_t(c.page)][0];
        for (int y = 0; y < c.height; y += 3)
            for (int x = 0; x < c.width; x += 3) {
                const std::int32_t own = owner[std::size_t(c.y + y) * std::size_t(pw) + std::size_t(c.x + x)];
                if (own < 0) continue;
                const auto t = std::uint32_t(own);
                Eigen::Vector2d q[3];
                for (int k = 0; k < 3; ++k) q[k] = {br.atlas.corners[6 * t + 2 * k], br.atlas.corners[6 * t + 2 * k + 1]};
                double b[3] = {0, 0, 0};
                PlaneTriangle(q).distance({c.x + x + 0.5, c.y + y + 0.5}, b);
                const float* uv = &pm.params[6 * t];
                const double u = b[0] * uv[0] + b[1] * uv[2] + b[2] * uv[4], v = b[0] * uv[1] + b[1] * uv[3] + b[2] * uv[5];
                auto f = joined_frame(P, topo, int(pm.patch[t]), u, v, 0);
                REQUIRE(f);
                f->P = f->P.cwiseMax(mp.box.lo).cwiseMin(mp.box.hi);
                const Color want = shade_frame(*f, mp, filtered);
                const float* got = br.texels.pages[std::size_t(c.page)].at(c.x + x, c.y + y);
                for (int k = 0; k < 3; ++k) worst = std::max(worst, double(std::abs(got[k] - want[std::size_t(k)])));
                ++checked;
            }
    }
    CHECK(checked > 1000);
    CHECK(worst < 1e-6);
}

TEST_CASE("patches: the teapot's signed distance volume is positive inside, its distances those of the surface", "[patches]")
{
    models::DistanceVolumeStats st;
    const Volume v = models::patch_distance_volume(models::utah_teapot(), 64, &st);
    CHECK(v.nx == 64);   // x is the longest side (handle to spout tip)
    CHECK(v.units == "unknown");
    // An independent reference: a much finer tessellation and CGAL's nearest point.
    std::vector<BezierPatch> P = models::utah_teapot();
    const PatchTopology topo = orient_patches(P, 1e-9);
    TessellateOptions o;
    o.max_error = 1e-4;
    const std::vector<Mesh> parts{tessellate(P, topo, o, "teapot").mesh};
    const MeshProbe probe(parts);
    const Box b = bounds_of(parts[0], 0);
    CHECK(st.spacing == Approx(b.size().maxCoeff() / (64 - 1 - 8)).epsilon(1e-3));   // 4 voxels of margin each side
    CHECK((v.origin - (b.lo - Vec3::Constant(4 * st.spacing))).norm() < 1e-3);
    double worst = 0;
    for (int k = 0; k < v.nz; k += 3)
        for (int j = 0; j < v.ny; j += 3)
            for (int i = 0; i < v.nx; i += 3) worst = std::max(worst, std::abs(std::abs(double(v.at(i, j, k))) - probe.nearest(v.position(i, j, k)).distance));
    CHECK(worst < 2 * st.chordal_error + 1e-4);
    // Signs where the answer is known: inside the body, under the lid, in the handle's tube
    // (whose centre line passes x = -2.85 at z = 1.8: one of the 8 samples around it lies
    // within its radius 0.15), and in the air beside the body and inside the handle's loop.
    auto cell_max = [&](const Vec3& x) {
        const Vec3 g = (x - v.origin).cwiseQuotient(v.spacing);
        float best = -1e30f;
        for (int c = 0; c < 8; ++c) best = std::max(best, v.at(int(g.x()) + (c & 1), int(g.y()) + (c >> 1 & 1), int(g.z()) + (c >> 2)));
        return best;
    };
    auto nearest = [&](const Vec3& x) {
        const Vec3 g = (x - v.origin).cwiseQuotient(v.spacing);
        return v.at(int(std::lround(g.x())), int(std::lround(g.y())), int(std::lround(g.z())));
    };
    CHECK(nearest({0, 0, 1.2}) > 1.0);
    CHECK(nearest({0, 0, 2.5}) > 0);
    CHECK(cell_max({-2.85, 0, 1.8}) > 0);
    CHECK(nearest({0, 2.6, 1.2}) < -0.4);
    CHECK(nearest({-2.4, 0, 1.4}) < 0);
    CHECK(st.inside > 0);
}

TEST_CASE("patches from the CLI: the teapot bakes to a validator-clean asset, creases are reported, bad input refused", "[patches][cli][slow]")
{
    test::TempDir dir("patches_cli");
    const std::string teapot = std::string(HOMOTEX_SOURCE_DIR) + "/models/teapot.bpt", skin = dir.file("skin.png"), out = dir.file("teapot.glb"),
                      rep = dir.file("teapot.json");
    REQUIRE(test::run_homotex("models skin --size 256 -o '" + skin + "'").exit_code == 0);
    // At 64 texels per instance (the automatic texel is finer: the seam figure below was measured at 64).
    const auto r = test::run_homotex("bake '" + teapot + "' --pattern '" + skin + "' --pattern-size 0.5 --texel-size 0.0078125 --units in -o '" + out +
                                     "' --report '" + rep + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    // The one warning: the teapot's small, tightly curved parts (spout, handle) do not keep a pattern
    // of half an inch at its size (area scale p95 about 3).
    CHECK(r.err.rfind("homotex: warning: the pattern's size is not preserved: area scale p5 0.688 < 0.85", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.out.find("teapot.bpt: 32 patches in 4 connected sets, 52 joins (0 creases), 8 poles, 16 open sides; ") != std::string::npos);
    test::check_validator_clean(out);
    std::ifstream in(rep);
    const nlohmann::json j = nlohmann::json::parse(in);
    CHECK(j["size"]["preserved"] == false);
    CHECK(j["patches"]["joins"] == 52);
    CHECK(j["patches"]["creases"].empty());
    CHECK(j["patches"]["poles"] == 8);
    CHECK(j["parameters"]["join_blend"] == 0.25);
    CHECK(j["parameters"]["units"] == "in");
    CHECK(j["mesh"]["chordal_error"].get<double>() <= j["parameters"]["max_error"].get<double>());
    CHECK(j["atlas"]["planar_texels"] == 0);
    CHECK(j["seam_error_8bit"]["median"].get<double>() <= 1);
    CHECK(j["seam_error_8bit"]["p99"].get<double>() <= 16);   // 12.2 measured: aliasing where the rim's focal points near the box
    CHECK(j["scale"]["area_median"].get<double>() == Approx(1).margin(0.05));
    // Read back: what was written.
    const GltfScene s = read_gltf(out);
    std::size_t tris = 0;
    float lo = 1e30f, hi = -1e30f;
    for (const Mesh& m : s.asset.parts) {
        tris += m.triangle_count();
        for (std::size_t i = 0; i < m.vertex_count(); ++i) lo = std::min(lo, m.positions[3 * i]), hi = std::max(hi, m.positions[3 * i]);
    }
    CHECK(tris == j["mesh"]["triangles"].get<std::size_t>());
    CHECK(hi - lo == Approx(6.433).epsilon(1e-3));   // read back in world units,
    CHECK(s.metres_per_unit == 0.0254);   // which are inches: the teapot is 16 cm wide
    CHECK(s.asset.textures.size() == j["atlas"]["pages"].size());

    // The same bytes on one thread (the image is named after the file: same name, other folder).
    std::filesystem::create_directory(dir.file("one"));
    REQUIRE(test::run_homotex("bake '" + teapot + "' --pattern '" + skin + "' --pattern-size 0.5 --texel-size 0.0078125 --units in --threads 1 -o '" +
                              dir.file("one/teapot.glb") + "'")
                .exit_code == 0);
    {
        std::ifstream a(out, std::ios::binary), b(dir.file("one/teapot.glb"), std::ios::binary);
        const std::string x((std::istreambuf_iterator<char>(a)), {}), y((std::istreambuf_iterator<char>(b)), {});
        CHECK(x.size() > 100000);
        CHECK(x == y);
    }

    // The single bicubic patch of models/ (the paper's Figure 7): one patch, four open sides.
    const auto rf = test::run_homotex("bake '" + std::string(HOMOTEX_SOURCE_DIR) + "/models/patch.bpt' --pattern '" + skin + "' --pattern-size 5 -o '" +
                                      dir.file("patch.glb") + "'");
    INFO(rf.out << rf.err);
    REQUIRE(rf.exit_code == 0);
    CHECK(rf.out.find("patch.bpt: 1 patches in 1 connected set, 0 joins (0 creases), 0 poles, 4 open sides; ") != std::string::npos);
    test::check_validator_clean(dir.file("patch.glb"));
    // Open surfaces are drawn from both sides: the patch and the teapot (open at its lid's rim).
    CHECK(test::all_double_sided(dir.file("patch.glb")));
    CHECK(test::all_double_sided(out));

    // A crease: two squares at right angles.
    const std::string hinge_file = dir.file("hinge.bpt");
    {
        std::ofstream h(hinge_file);
        h << "2\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 0\n1 1\n1 0 0\n1 1 0\n1 0 1\n1 1 1\n";
    }
    const auto rh = test::run_homotex("bake '" + hinge_file + "' --pattern '" + skin + "' --pattern-size 0.5 -o '" + dir.file("hinge.glb") + "'");
    INFO(rh.out << rh.err);
    REQUIRE(rh.exit_code == 0);
    CHECK(rh.out.find("crease: patches 1 and 2 meet with only C0 continuity (normals differ by up to 90.00 degrees); the pattern has a seam there") !=
          std::string::npos);

    const std::string bad = dir.file("bad.bpt"), o = " -o '" + dir.file("x.glb") + "'", tail = " --pattern '" + skin + "' --pattern-size 1" + o;
    {
        std::ofstream b(bad);
        b << "1\n3 3\n1 2 3\n";
    }
    const std::vector<test::BadInput> cases = {
        {"bake '" + bad + "'" + tail, bad + ": line 4: the file ends where control point 2 of patch 1 should be"},
        {"bake '" + teapot + "' --iso 3" + tail, teapot + ": --iso applies to volumes, not to Bezier patches"},
        {"bake '" + teapot + "' --cavity '" + skin + "'" + tail, teapot + ": --cavity applies to volumes, not to Bezier patches"},
        {"bake '" + teapot + "' --frame 0" + tail, teapot + ": --frame applies to volumes, not to Bezier patches"},
        {"bake '" + teapot + "' --max-triangles 100" + tail, teapot + ": --max-triangles applies to volumes, not to Bezier patches"},
        {"bake '" + teapot + "' --join-blend -1" + tail, "--join-blend: must be positive or 0"},
        {"bake '" + teapot + "' --max-error 1e-7" + tail,
         teapot + ": patch 1 needs more than 512 segments along u to stay within a chordal error of 1e-07; raise --max-error"},
        {"bake '" + skin + "' --join-blend 1" + tail, skin + ": --join-blend applies to Bezier patches (.bpt), not to volumes"},
        {"models teapot-volume --size 8" + o, "--size: teapot-volume takes 16 to 1024 samples along its longest side, got 8"},
        {"models teapot-volume -o '" + dir.file("x.png") + "'",
         dir.file("x.png") + ": volume models are written as .nii, .nii.gz, .nrrd, .mha, .dcm (one multi-frame DICOM file) or FOLDER/ (a DICOM series)"},
    };
    test::check_bad_input(cases, dir);
}

TEST_CASE("the volumetric teapot bakes through the head's pipeline and agrees with the patch-baked teapot in pattern scale", "[patches][cli][slow]")
{
    test::TempDir dir("teapot_volume");
    const std::string teapot = std::string(HOMOTEX_SOURCE_DIR) + "/models/teapot.bpt", skin = dir.file("skin.png"), vol = dir.file("teapot.nii.gz");
    REQUIRE(test::run_homotex("models skin --size 256 -o '" + skin + "'").exit_code == 0);
    const auto rv = test::run_homotex("models teapot-volume -o '" + vol + "'");
    INFO(rv.out << rv.err);
    REQUIRE(rv.exit_code == 0);
    CHECK(rv.out.find("128x83x68 samples") != std::string::npos);
    // The head's pipeline (read, extract, keep the largest component, decimate if needed, bake,
    // export), the mapping's variables from a copy smoothed by two voxels as for the head, every
    // surface, at 64 texels per instance (as the patches below).
    const auto rb = test::run_homotex("bake '" + vol + "' --iso 0 --surfaces all --keep largest --pattern '" + skin +
                                      "' --pattern-size 0.25 --texel-size 0.00390625 --pattern-smooth 0.1 -o '" + dir.file("volume.glb") + "' --report '" +
                                      dir.file("volume.json") + "'");
    INFO(rb.out << rb.err);
    REQUIRE(rb.exit_code == 0);
    const auto rp = test::run_homotex("bake '" + teapot + "' --pattern '" + skin + "' --pattern-size 0.25 --texel-size 0.00390625 -o '" +
                                      dir.file("patches.glb") + "' --report '" + dir.file("patches.json") + "'");
    INFO(rp.out << rp.err);
    REQUIRE(rp.exit_code == 0);
    for (const char* f : {"volume.glb", "patches.glb"}) test::check_validator_clean(dir.file(f));
    std::ifstream iv(dir.file("volume.json")), ip(dir.file("patches.json"));
    const nlohmann::json jv = nlohmann::json::parse(iv), jp = nlohmann::json::parse(ip);
    CHECK(jv["mesh"]["closed_manifold"] == true);
    CHECK(jv["mesh"]["genus"] == 1);   // the handle
    // The outer surface on a distance field: its air level is taken next to the surface, so it fills
    // nothing of the real outside and warns of nothing (before 2026-12-21 it filled 96%).
    const auto ro = test::run_homotex("bake '" + vol + "' --iso 0 --surfaces outer --pattern '" + skin + "' --pattern-size 1 --max-texture 1024 -o '" +
                                      dir.file("outer.glb") + "' --report '" + dir.file("outer.json") + "'");
    INFO(ro.out << ro.err);
    CHECK(ro.exit_code == 0);
    CHECK(ro.err.find("outer surface filled") == std::string::npos);
    std::ifstream io(dir.file("outer.json"));
    const nlohmann::json jo = nlohmann::json::parse(io);
    CHECK(jo["mesh"]["filled_samples"].get<long>() <= 10);   // 7: a slot narrower than the rim, where the lid meets the body
    CHECK(jo["mesh"]["components"] == 1);
    // Measured: volume 0.601 / 1.009 / 2.304, anisotropy 1.390; patches 0.609 / 1.011 / 2.318, 1.350.
    const nlohmann::json &sv = jv["scale"], &sp = jp["scale"];
    INFO("volume " << sv.dump() << "\npatches " << sp.dump());
    CHECK(std::abs(sv["area_median"].get<double>() - sp["area_median"].get<double>()) < 0.03);
    CHECK(std::abs(sv["area_p5"].get<double>() - sp["area_p5"].get<double>()) < 0.05);
    CHECK(sv["area_p95"].get<double>() / sp["area_p95"].get<double>() == Approx(1).margin(0.1));
    CHECK(std::abs(sv["anisotropy_median"].get<double>() - sp["anisotropy_median"].get<double>()) < 0.1);
}

TEST_CASE("patches: the baked teapot's texture agrees across the joins of its patches", "[patches]")
{
    // Where a join is also a chart seam, each side's texels (gutter included) come from its own
    // patch: the 8-bit colours sampled bilinearly on both sides at 4 points of the edge.
    std::vector<BezierPatch> P = models::utah_teapot();
    const PatchTopology topo = orient_patches(P, 1e-9);
    TessellateOptions o;
    o.max_error = 0.00725;
    const PatchMesh pm = tessellate(P, topo, o, "teapot");
    const Image pattern = models::skin(256, 1);
    BakeParams bp;
    bp.pattern_size = 0.5;
    bp.texel_size = 0.5 / 64;   // the figures below were measured at 64 texels per instance (the automatic size is finer)
    bp.box = bounds_of(pm.mesh, 0.065);
    bp.solve_seams = false;   // the joins' blend as evaluated: the seam solve would close both
    std::vector<double> d[2];
    for (int blended = 0; blended < 2; ++blended) {
        bp.join_blend = blended ? 0.25 : 0;
        const BakeResult br = bake_patches(pm, P, topo, pattern, bp, "teapot");
        const Mesh& m = pm.mesh;
        const std::vector<std::int64_t> nb = edge_neighbours(m);
        auto corner = [&](std::size_t t, int k) { return Eigen::Vector2d(br.atlas.corners[6 * t + 2 * k], br.atlas.corners[6 * t + 2 * k + 1]); };
        for (std::size_t t = 0; t < m.triangle_count(); ++t)
            for (int k = 0; k < 3; ++k) {
                if (nb[3 * t + std::size_t(k)] <= std::int64_t(t)) continue;
                const auto u = std::size_t(nb[3 * t + std::size_t(k)]);
                if (pm.patch[t] == pm.patch[u]) continue;   // joins only
                const std::uint32_t a = m.indices[3 * t + std::size_t(k)], b = m.indices[3 * t + std::size_t(k + 1) % 3];
                int ua = 0, ub = 0;
                while (m.indices[3 * u + std::size_t(ua)] != a) ++ua;
                while (m.indices[3 * u + std::size_t(ub)] != b) ++ub;
                if (br.atlas.triangle_chart[t] == br.atlas.triangle_chart[u] && corner(t, k) == corner(u, ua) && corner(t, (k + 1) % 3) == corner(u, ub))
                    continue;   // laid out continuously: both sides read the same texels
                const Image& pt = br.texels.pages[std::size_t(br.atlas.charts[br.atlas.triangle_chart[t]].page)];
                const Image& pu = br.texels.pages[std::size_t(br.atlas.charts[br.atlas.triangle_chart[u]].page)];
                for (int j = 0; j < 4; ++j) {
                    const double f = (j + 0.5) / 4;
                    const Eigen::Vector2d x = corner(t, k) + f * (corner(t, (k + 1) % 3) - corner(t, k)),
                                          y = corner(u, ua) + f * (corner(u, ub) - corner(u, ua));
                    const Color c1 = sample_page(pt, x.x(), x.y()), c2 = sample_page(pu, y.x(), y.y());
                    double worst = 0;
                    for (int c = 0; c < 3; ++c) worst = std::max(worst, 255.0 * std::abs(double(c1[std::size_t(c)] - c2[std::size_t(c)])));
                    d[blended].push_back(worst);
                }
            }
    }
    REQUIRE(d[1].size() > 400);   // 656: 164 join edges that are chart seams, 4 samples each
    const double med = percentile(d[1], 50), p99 = percentile(d[1], 99), raw_p99 = percentile(d[0], 99);
    INFO("blended: median " << med << ", p99 " << p99 << "; not blended: median " << percentile(d[0], 50) << ", p99 " << raw_p99);
    // Measured: blended median 0.87, p99 11.6 (the asset's seams as a whole: 0.87, 12.2);
    // not blended 1.39, 19.2.
    CHECK(med <= 1);
    CHECK(p99 <= 14);
    CHECK(p99 < 0.75 * raw_p99);
}
