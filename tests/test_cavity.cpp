// Cavity mapping (docs/mapping.md §8): where the pattern is 0 the surface stays, where it is 1 it moves by
// the full depth, and in between the carved mesh follows the pattern to within half a fine voxel;
// the carved mesh is closed and manifold, the same at any thread count, and the ray-caster and the
// baked asset agree on it.
#include "bake/bake.h"
#include "core/cavity.h"
#include "core/fill.h"
#include "core/smooth.h"
#include "core/volume_io.h"
#include "core/surface_box.h"
#include "export/gltf_reader.h"
#include "export/gltf_writer.h"
#include "extract/carve.h"
#include "extract/decimate.h"
#include "extract/mesh_analysis.h"
#include "models/patterns.h"
#include "models/volumes.h"
#include "render/compare.h"
#include "render/rasterize.h"
#include "render/raycast.h"
#include "test_util.h"

#include <oneapi/tbb/global_control.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>

using namespace homotex;

namespace {

Image flat(float v)
{
    Image im;
    im.width = im.height = 8, im.channels = 3;
    im.pixels.assign(8 * 8 * 3, v);
    return im;
}

struct Model {
    models::VolumeModel model;
    std::unique_ptr<Field> field;
    std::unique_ptr<LevelSet> ls;
    Box box;
    explicit Model(models::VolumeModel m) : model(std::move(m))
    {
        field = std::make_unique<Field>(model.volume);
        ls = std::make_unique<LevelSet>(LevelSet{*field, model.iso, Inside::greater});
        box = surface_box(*ls, "model").box;
    }
    CavityParams depth(double D, double size) const
    {
        CavityParams p;
        p.mode = CavityMode::depth;
        p.depth = D;
        p.map.box = box;
        p.map.density = 1 / size;
        return p;
    }
};

Vec3 vertex(const Mesh& m, std::size_t i) { return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]}; }

// The exact distance below the surface for the models: the ball's B-spline sphere has radius
// 30 - 1/90 (test_render); the torus's tube radius 10 (its B-spline shift is second order too).
double ball_depth(const Vec3& x) { return (30 - 1.0 / 90) - (x - Vec3(50, 50, 50)).norm(); }
double torus_depth(const Vec3& x)
{
    const Vec3 c(50, 50, 50);
    const Vec3 q = x - c;
    const double ring = std::hypot(q.x(), q.y()) - 25;
    return 10 - std::hypot(ring, q.z());
}

}   // namespace

TEST_CASE("carving: p = 0 leaves the surface, p = 1 moves it by the full depth (ball, torus, depth and intensity modes)", "[cavity]")
{
    const Model ball(models::ball(101)), torus(models::torus(101));
    CarveOptions co;
    co.supersample = 2;
    const double half = 0.25;   // half a fine voxel
    struct Case {
        const Model* m;
        double (*depth)(const Vec3&);
        const char* name;
    } cases[] = {{&ball, ball_depth, "ball"}, {&torus, torus_depth, "torus"}};
    for (const Case& c : cases) {
        INFO(c.name);
        const Image black = flat(0), white = flat(1);
        for (const auto& [img, expect] : {std::pair{&black, 0.0}, std::pair{&white, 3.0}}) {
            const CarvedField g(*c.m->ls, *img, c.m->depth(3, 10));
            CarveStats st;
            const Mesh mesh = extract_carved(g, co, &st);
            REQUIRE(mesh.triangle_count() > 1000);
            const MeshAnalysis an = analyze_mesh(mesh, false);
            CHECK(an.closed_manifold());
            CHECK(st.dims == std::array<int, 3>{201, 201, 201});
            double worst = 0;
            for (std::size_t i = 0; i < mesh.vertex_count(); ++i) worst = std::max(worst, std::abs(c.depth(vertex(mesh, i)) - expect));
            INFO("p = " << expect / 3);
            CHECK(worst <= half);
            if (expect == 0) CHECK(st.undecided_samples > 0);
        }
    }
    // Intensity mode on the ball: the zone 0..3 of its signed distance, p = 1 carves to f = 3.
    CavityParams p = ball.depth(1, 10);
    p.mode = CavityMode::intensity;
    p.lo = 0, p.hi = 3;
    const Image white = flat(1);
    const CarvedField g(*ball.ls, white, p);
    const Mesh mesh = extract_carved(g, co);
    double worst = 0;
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i) worst = std::max(worst, std::abs(ball_depth(vertex(mesh, i)) - 3));
    CHECK(worst <= half);
}

TEST_CASE("carving: the depth follows the pattern to half a fine voxel, closed and manifold, the same at 1 and 2 threads", "[cavity]")
{
    const Model ball(models::ball(101));
    const Image ramp = models::ramp(256);
    const CarvedField g(*ball.ls, ramp, ball.depth(2, 10));
    CarveOptions co;
    co.supersample = 2;
    Mesh a, b;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        a = extract_carved(g, co);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        b = extract_carved(g, co);
    }
    CHECK(a.positions == b.positions);
    CHECK(a.indices == b.indices);
    CHECK(analyze_mesh(a, false).closed_manifold());
    // At every vertex the carved depth is the pattern's: d(x) = 2 p(x), to half a fine voxel
    // (the vertices sit on the fine grid's linear crossings of g).
    double worst = 0, deepest = 0;
    for (std::size_t i = 0; i < a.vertex_count(); ++i) {
        const Vec3 x = vertex(a, i);
        const double p = g.intensity(x, ball.field->sample(x));
        worst = std::max(worst, std::abs(ball_depth(x) - 2 * p));
        deepest = std::max(deepest, ball_depth(x));
    }
    CHECK(worst <= 0.25);
    CHECK(deepest > 1.3);   // the ramp's intensity (R + G + B) / 3 reaches 2/3: 1.33 deep
}

TEST_CASE("carving: a carved mesh decimates against the carved field, closed and manifold", "[cavity][extract]")
{
    const Model ball(models::ball(61));
    const Image skin = models::skin(256);
    const CarvedField g(*ball.ls, skin, ball.depth(1, 6));
    CarveOptions co;
    co.supersample = 2;
    const Mesh mesh = extract_carved(g, co);
    DecimateOptions d;
    d.max_triangles = mesh.triangle_count() / 2;
    DecimateReport rep;
    const CarvedDistance dist(g, 2);
    const Mesh dec = decimate(mesh, dist, d, &rep);
    CHECK(dec.triangle_count() <= d.max_triangles);
    CHECK(analyze_mesh(dec, false).closed_manifold());
    CHECK(dec.normals.size() == dec.positions.size());
    // Every face a collapse changed was checked at its centroid against half a fine voxel; the
    // others are Marching Cubes' own faces, whose centroids lie off g's zero set by up to what
    // the undecimated mesh shows.
    auto worst_centroid = [&](const Mesh& m) {
        double w = 0;
        for (std::size_t t = 0; t < m.triangle_count(); ++t)
            w = std::max(w, dist.estimate((vertex(m, m.indices[3 * t]) + vertex(m, m.indices[3 * t + 1]) + vertex(m, m.indices[3 * t + 2])) / 3));
        return w;
    };
    const double before = worst_centroid(mesh), after = worst_centroid(dec);
    CHECK(after <= std::max(0.25, before) + 1e-9);
    CHECK(rep.error.mean < 0.1);
}

TEST_CASE("carving: the ray-cast reference and the baked carved ball agree", "[cavity][render][slow]")
{
    test::TempDir dir("cavity");
    const Model ball(models::ball(101));
    const Image skin = models::skin(512);
    CavityParams cp = ball.depth(1, 10);
    const CarvedField g(*ball.ls, skin, cp);
    CarveOptions co;
    co.supersample = 2;
    const Mesh mesh = extract_carved(g, co);
    BakeParams bp;
    bp.pattern_size = 10;
    bp.box = ball.box;
    bp.project = false;
    const BakeResult br = bake_surface(mesh, *ball.ls, skin, bp, "ball");
    const std::string file = dir.file("carved.glb");
    write_gltf(file, GltfAsset{br.parts, br.texels.pages}, GltfOptions{});
    test::check_validator_clean(file);
    const GltfScene scene = read_gltf(file);

    const Camera cam = orbit_camera(surface_box(*ball.ls, "ball").surface, 30, 20);
    RaycastOptions ro;
    ro.camera = cam;
    ro.width = ro.height = 256;
    ro.samples = 2;
    ro.map = cp.map;
    ro.carved = &g;
    ro.step = 0.25;
    const Image ref = raycast(*ball.ls, prefilter_pattern(skin, pixel_footprint(cam, 256) / 10 * (skin.width - 1)), ro);
    RasterOptions rr;
    rr.camera = cam;
    rr.width = rr.height = 256;
    rr.samples = 2;
    const Image img = rasterize(scene, rr);
    const ImageDiff d = compare_images(ref, img);
    // Unlit: the colour mapped at the carved points. Measured median 1, p95 4 (8-bit PNGs of the CLI).
    CHECK(d.compared > 10000);
    CHECK(d.median <= 2);
    CHECK(d.p95 <= 6);
}

TEST_CASE("carving from the CLI: bake and raycast take the cavity options, bad ones get one line", "[cavity][cli]")
{
    test::TempDir dir("cavity_cli");
    const std::string ball = dir.file("ball.nii.gz"), skin = dir.file("skin.png"), out = dir.file("carved.glb"), rep = dir.file("carved.json");
    REQUIRE(test::run_homotex("models ball --size 41 -o '" + ball + "'").exit_code == 0);
    REQUIRE(test::run_homotex("models skin --size 128 -o '" + skin + "'").exit_code == 0);
    const std::string base = "bake '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 4 --cavity '" + skin + "'";
    const auto r = test::run_homotex(base + " --cavity-mode depth --cavity-depth 0.5 -o '" + out + "' --report '" + rep + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    // One warning at most, the size verdict's: a pattern of 4 mm on a ball of radius 12 mm is coarse
    // for the mapping (area scale p95 about 1.3).
    CHECK((r.err.empty() ||
           (r.err.rfind("homotex: warning: the pattern's size is not preserved: ", 0) == 0 && std::count(r.err.begin(), r.err.end(), '\n') == 1)));
    std::ifstream in(rep);
    const nlohmann::json j = nlohmann::json::parse(in);
    CHECK(j["parameters"]["cavity_mode"] == "depth");
    CHECK(j["carve"]["grid"][0] == 81);
    CHECK(j["carve"]["undecided_samples"].get<long>() > 0);
    CHECK(j["mesh"]["closed_manifold"] == true);
    test::check_validator_clean(out);
    const auto rc = test::run_homotex("raycast '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 4 --cavity '" + skin +
                                      "' --cavity-mode depth --cavity-depth 0.5 --size 64x64 -o '" + dir.file("rc.png") + "'");
    INFO(rc.out << rc.err);
    CHECK(rc.exit_code == 0);

    const std::string o = " -o '" + dir.file("x.glb") + "'";
    const std::vector<test::BadInput> cases = {
        {base + " --cavity-mode depth" + o, "--cavity-depth: depth mode needs a positive --cavity-depth"},
        {"bake '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 4 --cavity-depth 2" + o, "--cavity: the cavity options need --cavity IMG"},
        {base + " --supersample 9" + o, "--supersample: must be in 1 .. 8"},
        {base + " --cavity-mode carve" + o, "--cavity-mode: use intensity or depth, got 'carve'"},
        {base + " --cavity-range 3,0" + o, "--cavity-range: HI must lie on the object's side of LO (above it for --inside greater)"},
        {base + " --cavity-mode depth --cavity-depth 1 --cavity-range 0,3" + o, "--cavity-range: is for --cavity-mode intensity"},
        {"bake '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 4 --cavity '" + dir.file("none.png") + "'" + o,
         dir.file("none.png") + ": no such file"},
        {"raycast '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 4 --cavity '" + skin + "' --mode paint -o '" + dir.file("x.png") + "'",
         "--cavity: ray-casts in --mode surface only"},
    };
    test::check_bad_input(cases, dir);
}

TEST_CASE("carving the MRI head: a validator-clean, closed, manifold asset whose depths follow the pattern", "[cavity][mri][slow]")
{
    test::TempDir dir("cavity_head");
    const std::string head = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz", skin = dir.file("skin.png"), out = dir.file("carved.glb"),
                      rep = dir.file("carved.json");
    REQUIRE(test::run_homotex("models skin -o '" + skin + "'").exit_code == 0);
    // The skin carved 1.5 mm deep where the pattern is white, at the volume's own resolution
    // (--supersample 1: 40 s; 2 takes minutes), decimated to the default 200,000 triangles.
    const auto r = test::run_homotex("bake '" + head + "' --outer --keep largest --pattern '" + skin + "' --pattern-size 12 --pattern-smooth 16 --cavity '" +
                                     skin + "' --cavity-mode depth --cavity-depth 1.5 --supersample 1 -o '" + out + "' --report '" + rep + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    test::check_validator_clean(out);
    std::ifstream in(rep);
    const nlohmann::json j = nlohmann::json::parse(in);
    CHECK(j["mesh"]["closed_manifold"] == true);
    CHECK(j["mesh"]["genus"] == 0);   // the carve does not reach the filled interior
    CHECK(j["mesh"]["triangles"] == 200000);
    CHECK(j["carve"]["undecided_samples"].get<long>() > 1000000);

    // The depths, in process (the same carve): at every vertex d(x) - 1.5 p(x), d by the walk onto
    // the level set. Measured (bench_carve, every vertex): all but 1 of 155,462 within half a voxel.
    const Volume vol = fill_cavities(read_volume(head), 35, Inside::greater);
    const Field f(vol);
    const LevelSet ls{f, 35.0};
    const Volume smooth = gaussian_smooth(vol, 16);
    const Field sf(smooth);
    const Image pattern = read_image(skin);
    CavityParams cp;
    cp.mode = CavityMode::depth;
    cp.depth = 1.5;
    cp.map.box = surface_box(ls, head).box;
    cp.map.density = 1.0 / 12;
    cp.mapping_field = &sf;
    const CarvedField g(ls, pattern, cp);
    CarveOptions co;
    co.supersample = 1;
    const Mesh m = extract_carved(g, co);
    CHECK(analyze_mesh(m, false).closed_manifold());
    std::vector<double> err;
    for (std::size_t i = 0; i < m.vertex_count(); i += 3) {
        const Vec3 x = vertex(m, i);
        if ((x.array() < vol.lo().array()).any() || (x.array() > vol.hi().array()).any()) continue;   // caps
        ProjectOptions po;
        po.max_distance = 3.5;
        po.max_steps = 40;
        const auto P = project_to_level(f, 35, x, po);
        if (!P) continue;
        const FieldSample s = f.sample(x);
        err.push_back(std::abs((s.value >= 35 ? 1.0 : -1.0) * (*P - x).norm() - 1.5 * g.intensity(x, s)));
    }
    REQUIRE(err.size() > 40000);   // every third vertex
    std::sort(err.begin(), err.end());
    CHECK(err[err.size() / 2] < 0.01);
    CHECK(double(std::upper_bound(err.begin(), err.end(), 0.5) - err.begin()) / double(err.size()) > 0.9999);
    CHECK(err[err.size() * 99 / 100] < 0.01);
}
