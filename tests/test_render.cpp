// render/: the reference ray-caster against closed forms and brute force, the rasterizer's exact
// coverage, image comparison, and the consistency of baked assets with the ray-caster (texel level
// and image level) on the ball, the torus and the dipole. The MRI head's are in test_cli.
#include "bake/bake.h"
#include "consistency.h"
#include "core/surface_box.h"
#include "export/gltf_reader.h"
#include "export/gltf_writer.h"
#include "extract/marching_cubes.h"
#include "models/patterns.h"
#include "models/volumes.h"
#include "render/compare.h"
#include "render/mesh_probe.h"
#include "render/rasterize.h"
#include "render/raycast.h"
#include "test_util.h"

#include <oneapi/tbb/global_control.h>

#include <catch2/catch.hpp>

#include <fstream>
#include <random>

using namespace homotex;
using namespace homotex::test;

namespace {

// A straightforward march: steps of step/8 with the field alone, then the same bisection.
std::optional<double> brute_crossing(const LevelSet& ls, const Vec3& o, const Vec3& d, double t0, double t1, double step)
{
    auto in = [&](double t) { return ls.field.value(o + t * d) >= ls.iso; };
    const bool start = in(t0 + 1e-6 * ls.field.min_spacing());
    for (double t = t0 + 1e-6 * ls.field.min_spacing(); t < t1;) {
        const double tn = std::min(t1, t + step / 8);
        if (in(tn) != start) {
            double lo = t, hi = tn;
            for (int i = 0; i < 80; ++i) {
                const double mid = 0.5 * (lo + hi);
                (in(mid) == start ? lo : hi) = mid;
            }
            return 0.5 * (lo + hi);
        }
        t = tn;
    }
    return std::nullopt;
}

// A model's surface, baked, written as .glb and read back: what a viewer gets.
struct Baked {
    models::VolumeModel model;
    std::unique_ptr<Field> field;
    std::unique_ptr<LevelSet> ls;
    MappingParams map;
    Image pattern;   // as the bake sampled it
    GltfScene scene;   // read back from the .glb

    // solve_seams: as the bake's default (false: the texels as evaluated, no seam solve).
    Baked(models::VolumeModel m, const Image& skin, double size, const std::string& file, bool solve_seams = true) : model(std::move(m))
    {
        field = std::make_unique<Field>(model.volume);
        ls = std::make_unique<LevelSet>(LevelSet{*field, model.iso, Inside::greater});
        MarchingCubesOptions o;
        o.iso = model.iso;
        const Mesh mesh = marching_cubes(model.volume, o);
        BakeParams p;
        p.pattern_size = size;
        p.box = surface_box(*ls, "model").box;
        p.solve_seams = solve_seams;
        const BakeResult r = bake_surface(mesh, *ls, skin, p, "model");
        map.box = p.box;
        map.density = 1 / size;
        pattern = bake_pattern(skin, r.stats.texel_size, size);
        GltfOptions g;
        write_gltf(file, GltfAsset{r.parts, r.texels.pages}, g);
        scene = read_gltf(file);
    }
};

}   // namespace

TEST_CASE("raycast: the first crossing is the brute-force march's, and on the ball it is the sphere", "[render]")
{
    const models::VolumeModel torus = models::torus(61);
    const Field f(torus.volume);
    const LevelSet ls{f, 0.0, Inside::greater};
    const ValueBlocks blocks(torus.volume);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(-1, 1);
    const Vec3 centre(30, 30, 30);
    int hits = 0, misses = 0;
    for (int i = 0; i < 400; ++i) {
        const Vec3 eye = centre + 90 * Vec3(U(rng), U(rng), U(rng)).normalized();
        const Vec3 d = (centre + 25 * Vec3(U(rng), U(rng), 0.4 * U(rng)) - eye).normalized();
        const auto span = grid_interval(torus.volume, eye, d);
        REQUIRE(span);
        const auto a = first_crossing(ls, blocks, eye, d, (*span)[0], (*span)[1], 0.5);
        const auto b = brute_crossing(ls, eye, d, (*span)[0], (*span)[1], 0.5);
        REQUIRE(bool(a) == bool(b));
        if (!a) {
            ++misses;
            continue;
        }
        ++hits;
        // The same crossing (grazing rays take a small value error far along the ray).
        REQUIRE(std::abs(a->t - *b) < 1e-2);
        REQUIRE(std::abs(f.value(a->P)) <= 1e-6 * blocks.data_range());
        REQUIRE(a->cap_axis == -1);
    }
    CHECK(hits > 100);
    CHECK(misses > 20);

    const models::VolumeModel ball = models::ball(101);
    const Field fb(ball.volume);
    const LevelSet lb{fb, 0.0, Inside::greater};
    const ValueBlocks bb(ball.volume);
    for (int i = 0; i < 200; ++i) {
        const Vec3 eye = Vec3(50, 50, 50) + 200 * Vec3(U(rng), U(rng), U(rng)).normalized();
        const Vec3 d = (Vec3(50, 50, 50) + 20 * Vec3(U(rng), U(rng), U(rng)) - eye).normalized();
        const auto span = grid_interval(ball.volume, eye, d);
        REQUIRE(span);
        const auto h = first_crossing(lb, bb, eye, d, (*span)[0], (*span)[1], 0.5);
        // The analytic first intersection with the level set's sphere. The cubic B-spline's
        // kernel has variance 1/3 voxel^2 per axis, so it adds (1/6) times the Laplacian:
        // 30 - r becomes 30 - r - 1/(3r), whose zero is at r = 30 - 1/90 to 1e-6.
        const double R = 30 - 1.0 / 90;
        const Vec3 oc = eye - Vec3(50, 50, 50);
        const double B = oc.dot(d), C = oc.squaredNorm() - R * R, disc = B * B - C;
        REQUIRE(bool(h) == (disc > 0));
        if (!h) continue;
        CHECK(std::abs((h->P - Vec3(50, 50, 50)).norm() - R) < 2e-4);
        if (disc > 1) CHECK(std::abs(h->t - (-B - std::sqrt(disc))) < 2e-3);   // away from grazing
    }
}

TEST_CASE("raycast: value blocks bound the field, and a ray entering the object through the grid border hits the cap", "[render]")
{
    const models::VolumeModel dip = models::dipole(41);
    const Field f(dip.volume);
    const ValueBlocks blocks(dip.volume);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(-0.5, 40.5);
    for (int i = 0; i < 2000; ++i) {
        const Vec3 p(U(rng), U(rng), U(rng));
        int b[3];
        const ValueBlocks::Range& r = blocks.range(blocks.block_of(p, b));   // spacing 1, origin 0: grid = world
        const double v = f.value(p);
        REQUIRE(v >= r.lo - 1e-4 * std::abs(r.lo));
        REQUIRE(v <= r.hi + 1e-4 * std::abs(r.hi));
    }

    Volume full;
    full.nx = full.ny = full.nz = 9;
    full.data.assign(full.size(), 1.0f);
    const Field ff(full);
    const LevelSet ls{ff, 0.5, Inside::greater};
    const ValueBlocks fb(full);
    const Vec3 eye(4, 4, -10), d(0, 0, 1);
    const auto span = grid_interval(full, eye, d);
    REQUIRE(span);
    CHECK((*span)[0] == Approx(9.5));   // the cap half a voxel outside the grid, as Marching Cubes puts it
    const auto h = first_crossing(ls, fb, eye, d, (*span)[0], (*span)[1], 0.5);
    REQUIRE(h);
    CHECK(h->cap_axis == 2);
    CHECK(h->cap_sign == -1);
    CHECK(hit_normal(ls, *h) == Vec3(0, 0, -1));
}

TEST_CASE("raycast and rasterize: the same bytes at 1 and 2 threads", "[render]")
{
    TempDir dir("render_threads");
    const Baked b(models::ball(41), models::skin(128), 6, dir.file("ball.glb"));
    RaycastOptions ro;
    ro.camera = orbit_camera(Box{Vec3(5, 5, 5), Vec3(35, 35, 35)}, 20, 30);
    ro.width = 96, ro.height = 80;
    ro.map = b.map;
    ro.shading = Shading::lambert;
    RasterOptions rr;
    rr.camera = ro.camera;
    rr.width = 96, rr.height = 80, rr.samples = 2;
    Image r1, r2, p1, p2, s1, s2;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        r1 = raycast(*b.ls, b.pattern, ro);
        rr.shading = Shading::lambert;
        s1 = rasterize(b.scene, rr);
        ro.mode = RayMode::paint;
        p1 = raycast(*b.ls, b.pattern, ro);
        ro.mode = RayMode::surface;
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        r2 = raycast(*b.ls, b.pattern, ro);
        s2 = rasterize(b.scene, rr);
        ro.mode = RayMode::paint;
        p2 = raycast(*b.ls, b.pattern, ro);
    }
    CHECK(r1.pixels == r2.pixels);
    CHECK(s1.pixels == s2.pixels);
    CHECK(p1.pixels == p2.pixels);
    // Paint composites through the transition zone: it covers what surface mode covers.
    long surface = 0, paint = 0;
    for (int y = 0; y < r1.height; ++y)
        for (int x = 0; x < r1.width; ++x) surface += r1.at(x, y)[3] > 0, paint += p1.at(x, y)[3] > 0;
    CHECK(surface > 1000);
    CHECK(paint >= surface);
}

TEST_CASE("rasterize: exact coverage by the top-left rule, texture and mip levels", "[render]")
{
    // A square of two triangles, 0..10 world units, seen straight on: 1 unit = 10 pixels.
    GltfScene s;
    Mesh m;
    m.positions = {0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 10, 0};
    m.uvs = {0, 0, 1, 0, 1, 1, 0, 1};
    m.indices = {0, 1, 2, 0, 2, 3};
    s.asset.parts.push_back(m);
    Image tex;
    tex.width = 4, tex.height = 4, tex.channels = 3;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            for (float c : {float(x) / 3, float(y) / 3, 0.5f}) tex.pixels.push_back(c);
    s.asset.textures.push_back(tex);
    s.texture_of = {0};
    s.base_colour = {Color{1, 1, 1, 1}};
    RasterOptions o;
    o.width = o.height = 200;
    // Eye on the axis through (5,5); the fov so the 200 pixels span 20 units at distance 50.
    o.camera.eye = Vec3(5, 5, 50), o.camera.target = Vec3(5, 5, 0), o.camera.up = Vec3(0, 1, 0);
    o.camera.yfov_deg = 2 * std::atan(10.0 / 50) * 180 / M_PI;
    RasterStats st;
    const Image img = rasterize(s, o, &st);
    long covered = 0;
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 200; ++x) covered += img.at(x, y)[3] == 1.0f;
    CHECK(covered == 100 * 100);   // the shared diagonal draws no pixel twice, leaves none out
    CHECK(st.covered_pixels == 100 * 100);
    // Seen from +z with +y up, world +x runs right and +y up the image; glTF's v = 0 is the
    // texture's top row, so the square's top-left corner (uv 0,1) shows the bottom-left texel.
    CHECK(img.at(50, 50)[0] < 0.01f);
    CHECK(img.at(50, 50)[1] > 0.99f);
    CHECK(img.at(149, 50)[0] > 0.99f);
    CHECK(img.at(149, 149)[1] < 0.01f);
    const MipTexture mt(tex);
    REQUIRE(mt.levels() == 3);
    CHECK(mt.level(1).width == 2);
    CHECK(mt.level(2).width == 1);
    CHECK(mt.level(2).at(0, 0)[0] == Approx(0.5));
    // The texture is magnified 25x: level 0, bilinear. The pixel at the square's centre samples
    // uv (0.5, 0.5) up to half a pixel: red and green near the middle of 0..1.
    const float* c = img.at(100, 100);
    CHECK(c[0] == Approx(0.5).margin(0.02));
    CHECK(c[1] == Approx(0.5).margin(0.02));
    CHECK(c[2] == Approx(0.5).margin(1e-6));
}

TEST_CASE("compare: statistics over interior pixels, silhouettes left out", "[render]")
{
    Image a;
    a.width = a.height = 40, a.channels = 4;
    a.pixels.assign(40 * 40 * 4, 0.0f);
    // A 20x20 covered square.
    for (int y = 10; y < 30; ++y)
        for (int x = 10; x < 30; ++x) {
            float* p = a.at(x, y);
            p[0] = p[1] = p[2] = 0.5f;
            p[3] = 1;
        }
    Image b = a;
    for (int y = 10; y < 30; ++y)
        for (int x = 10; x < 20; ++x) b.at(x, y)[1] = 0.5f + 10.0f / 255;   // left half: 10 levels apart in green
    Image diff;
    const ImageDiff d = compare_images(a, b, &diff, 1);
    CHECK(d.compared == 18 * 18);   // the ring of 20*4-4 = 76 pixels touches an uncovered one
    CHECK(d.excluded == 76);
    CHECK(d.uncovered == 40 * 40 - 400);
    CHECK(d.max == Approx(10).margin(1e-3));
    CHECK(d.mean == Approx(10.0 * 9 * 18 / (18 * 18)).margin(1e-3));
    CHECK(d.psnr == Approx(10 * std::log10(1 / ((10.0 / 255) * (10.0 / 255) / 3 * 0.5))).margin(1e-3));
    const ImageDiff same = compare_images(a, a);
    CHECK(same.max == 0);
    CHECK(std::isinf(same.psnr));
    Image small = a;
    small.width = 39;
    CHECK_THROWS_WITH(compare_images(a, small), Catch::Contains("differ in size"));
}

TEST_CASE("consistency: texels against the ray-caster and rays against the texture, ball, torus and dipole", "[render][bake][slow]")
{
    TempDir dir("consistency");
    const Image skin = models::skin(512);
    struct Case {
        const char* name;
        models::VolumeModel model;
    };
    Case cases[] = {{"ball", models::ball(101)}, {"torus", models::torus(101)}, {"dipole", models::dipole(101)}};
    for (Case& c : cases) {
        INFO(c.name);
        // Texel side, on the texels as evaluated (the seam solve then moves those along the seams by
        // design): the same mapping at nearly the same point, stored in 8 bits: within rounding.
        {
            const Baked e(c.model, skin, 10, dir.file(std::string(c.name) + "_evaluated.glb"), false);
            const Consistency k = check_consistency(e.scene, *e.ls, nullptr, e.map, e.pattern, orbit_camera(surface_box(*e.ls, c.name).surface, 30, 20), 3000);
            REQUIRE(k.texel_vs_ray.size() > 1000);
            CHECK(percentile_of(k.texel_vs_ray, 99) <= 0.51);
            CHECK(percentile_of(k.texel_vs_ray, 100) <= 1.5);
        }
        // The rest on the asset as delivered (seams solved).
        const Baked b(std::move(c.model), skin, 10, dir.file(std::string(c.name) + ".glb"));
        const SurfaceBoxInfo sb = surface_box(*b.ls, c.name);
        const Camera cam = orbit_camera(sb.surface, 30, 20);
        const Consistency k = check_consistency(b.scene, *b.ls, nullptr, b.map, b.pattern, cam, 3000);
        // Ray side: the texels' bilinear interpolation against the point value, 8-bit texels.
        // Measured median 0.80 / 0.99 / 1.03, p90 2.05 / 3.04 / 2.58 (ball / torus / dipole);
        // the tail is longer (p99 3.6 / 11 / 4.3; docs/render.md).
        REQUIRE(k.ray_vs_texture.size() > 300);
        CHECK(percentile_of(k.ray_vs_texture, 50) <= 1.5);
        CHECK(percentile_of(k.ray_vs_texture, 90) <= 4.0);

        // Image level, 256x256, a pixel spanning about two texels: the ray-cast reference against
        // the asset drawn by the rasterizer, both lambert.
        RaycastOptions ro;
        ro.camera = cam;
        ro.width = ro.height = 256;
        ro.samples = 2;
        ro.shading = Shading::lambert;
        ro.map = b.map;
        const Image ref = raycast(*b.ls, prefilter_pattern(skin, pixel_footprint(cam, 256) * b.map.density * (skin.width - 1)), ro);
        RasterOptions rr;
        rr.camera = cam;
        rr.width = rr.height = 256;
        rr.samples = 2;
        rr.shading = Shading::lambert;
        const Image img = rasterize(b.scene, rr);
        const ImageDiff d = compare_images(ref, img);
        // Measured median 0.88 / 0.88 / 1.47, p95 3.2 / 3.1 / 4.2 (ball / torus / dipole).
        CHECK(d.compared > 10000);
        CHECK(d.median <= 2);
        CHECK(d.p95 <= 6);
    }
}

TEST_CASE("gltf reader: an asset reads back as written, in world units with its camera", "[render][export]")
{
    TempDir dir("reader");
    Mesh m;
    m.positions = {0, 0, 0, 10, 0, 0, 0, 20, 0};
    m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    m.uvs = {0, 0, 1, 0, 0, 1};
    m.indices = {0, 1, 2};
    Image tex;
    tex.width = 2, tex.height = 2, tex.channels = 3;
    tex.pixels = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    GltfOptions g;
    g.axes << 0, 1, 0, 1, 0, 0, 0, 0, 1;   // a grid with i and j swapped in scanner space
    g.camera = Camera{Vec3(5, 5, 40), Vec3(5, 5, 0), Vec3(0, 1, 0), 35};
    for (const char* ext : {".glb", ".gltf"}) {
        const std::string file = dir.file(std::string("tri") + ext);
        write_gltf(file, GltfAsset{{m}, {tex}}, g);
        const GltfScene s = read_gltf(file);
        REQUIRE(s.world_frame);
        CHECK(s.metres_per_unit == 1e-3);
        REQUIRE(s.asset.parts.size() == 1);
        const Mesh& r = s.asset.parts[0];
        REQUIRE(r.positions.size() == m.positions.size());
        for (std::size_t i = 0; i < m.positions.size(); ++i) CHECK(r.positions[i] == Approx(m.positions[i]).margin(1e-4));
        for (std::size_t i = 0; i < m.normals.size(); ++i) CHECK(r.normals[i] == Approx(m.normals[i]).margin(1e-6));
        CHECK(r.uvs == m.uvs);
        // Winding back as written (the writer flips it where the transform mirrors).
        CHECK(r.indices == m.indices);
        REQUIRE(s.texture_of[0] == 0);
        for (std::size_t i = 0; i < tex.pixels.size(); ++i) CHECK(s.asset.textures[0].pixels[i] == tex.pixels[i]);
        REQUIRE(s.camera);
        CHECK((s.camera->eye - g.camera->eye).norm() < 1e-6);
        CHECK((s.camera->target - s.camera->eye).normalized().dot(Vec3(0, 0, -1)) == Approx(1));
        CHECK(s.camera->up.dot(Vec3(0, 1, 0)) == Approx(1));
        CHECK(s.camera->yfov_deg == Approx(35));
    }
    std::ofstream(dir.file("bad.glb")) << "glTF but not really";
    CHECK_THROWS_WITH(read_gltf(dir.file("bad.glb")), Catch::StartsWith(dir.file("bad.glb") + ": is too short for binary glTF (19 bytes;"));
    CHECK_THROWS_WITH(read_gltf(dir.file("none.glb")), Catch::EndsWith("none.glb: no such file"));
}
