// bake/: the atlas, texel evaluation and the quality of the result, measured from the atlas and its
// pages alone; and the textured glTF it exports.
#include "bake/bake.h"
#include "bake/pipeline.h"
#include "bake/uv_mesh.h"
#include "core/fill.h"
#include "core/mapping_analysis.h"
#include "core/smooth_choice.h"
#include "core/surface_box.h"
#include "core/volume_io.h"
#include "extract/decimate.h"
#include "export/gltf_writer.h"
#include "extract/marching_cubes.h"
#include "models/patterns.h"
#include "models/volumes.h"
#include "test_util.h"

#include <tiny_gltf.h>
#include <oneapi/tbb/global_control.h>

#include <catch2/catch.hpp>

#include <Eigen/SVD>

#include <cstring>
#include <functional>
#include <memory>

using namespace homotex;

namespace {

// A model volume, its surface and everything a bake needs, kept alive together.
struct Scene {
    models::VolumeModel model;
    std::unique_ptr<Field> field;
    std::unique_ptr<LevelSet> ls;
    Mesh mesh;
    Box box;

    explicit Scene(models::VolumeModel m) : model(std::move(m))
    {
        field = std::make_unique<Field>(model.volume);
        ls = std::make_unique<LevelSet>(LevelSet{*field, 0.0, Inside::greater});
        MarchingCubesOptions o;
        o.iso = 0;
        mesh = marching_cubes(model.volume, o);
        box = surface_box(*ls, "model").box;
    }

    BakeResult bake(const Image& pattern, double size, MappingKind kind = MappingKind::homotopy, int scale_every = 64) const
    {
        BakeParams p;
        p.pattern_size = size;
        p.mapping = kind;
        p.box = box;
        p.scale_every = scale_every;
        return bake_surface(mesh, *ls, pattern, p, "model");
    }
};

Eigen::Vector2d corner(const Atlas& a, std::size_t t, int k) { return {a.corners[6 * t + 2 * k], a.corners[6 * t + 2 * k + 1]}; }

// Calls f(x, y, distance) for the page texels within distance g of triangle t.
template <class F>
void texels_near(const Atlas& a, std::size_t t, double g, F&& f)
{
    const Eigen::Vector2d q[3] = {corner(a, t, 0), corner(a, t, 1), corner(a, t, 2)};
    const double x0 = std::min({q[0].x(), q[1].x(), q[2].x()}) - g, x1 = std::max({q[0].x(), q[1].x(), q[2].x()}) + g;
    const double y0 = std::min({q[0].y(), q[1].y(), q[2].y()}) - g, y1 = std::max({q[0].y(), q[1].y(), q[2].y()}) + g;
    const PlaneTriangle tri(q);
    for (int y = int(std::floor(y0)); y <= int(std::ceil(y1)); ++y)
        for (int x = int(std::floor(x0)); x <= int(std::ceil(x1)); ++x) {
            double b[3];
            const double d = tri.distance(Eigen::Vector2d(x + 0.5, y + 0.5), b);
            if (d <= g) f(x, y, d);
        }
}

// docs/mapping.md §7 read from a baked ramp texture alone: at texels inside a triangle whose four
// neighbours are inside it too, the pattern coordinates (red, green) differenced across texels,
// divided by the texel size (the layout is isometric to within AtlasOptions::max_stretch), give
// the Jacobian d(px,py)/ds. Texels near
// the pattern's fold lines (px or py near 0 or 1, where the path turns back) or where it jumps
// (a wall change) are skipped.
std::vector<ScaleSample> scale_from_texture(const Mesh& m, const BakeResult& r, double density, int every, const std::function<bool(std::size_t)>& keep = {})
{
    std::vector<ScaleSample> out;
    long n = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        if (keep && !keep(t)) continue;
        const Image& page = r.texels.pages[std::size_t(r.atlas.charts[r.atlas.triangle_chart[t]].page)];
        std::vector<std::pair<int, int>> inside;
        texels_near(r.atlas, t, 0, [&](int x, int y, double) { inside.emplace_back(x, y); });
        auto in = [&](int x, int y) { return std::find(inside.begin(), inside.end(), std::pair{x, y}) != inside.end(); };
        for (const auto& [x, y] : inside) {
            if (!in(x - 1, y) || !in(x + 1, y) || !in(x, y - 1) || !in(x, y + 1) || n++ % every) continue;
            auto uv = [&](int i, int j) { return Eigen::Vector2d(page.at(i, j)[0], page.at(i, j)[1]); };
            const Eigen::Vector2d s[5] = {uv(x, y), uv(x - 1, y), uv(x + 1, y), uv(x, y - 1), uv(x, y + 1)};
            bool ok = true;
            for (const auto& v : s) ok = ok && v.minCoeff() > 0.03 && v.maxCoeff() < 0.97;
            // Central differences, or the steeper half where a turn of the mirrored tiling lies
            // between (slope_across_turns, as measure_scale).
            Eigen::Matrix2d J;
            for (int k = 0; k < 2; ++k)
                for (int c = 0; c < 2; ++c) {
                    const double fwd = s[2 + 2 * k][c] - s[0][c], back = s[0][c] - s[1 + 2 * k][c];
                    J(c, k) = slope_across_turns(fwd, back, 0.5 * (fwd + back)) / r.stats.texel_size;
                }
            if (!ok || J.norm() > 6 * density) continue;
            const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(J).singularValues();
            if (!(sv[1] > 0)) continue;
            out.push_back({std::sqrt(sv[0] * sv[1]) / density, sv[0] / sv[1]});
        }
    }
    return out;
}

}   // namespace

TEST_CASE("atlas: no two charts overlap, gutters included, and every triangle is at the target density", "[bake]")
{
    for (const char* name : {"ball", "torus"}) {
        models::VolumeModel vm;
        REQUIRE(models::make_volume_model(name, 61, 1, vm));
        MarchingCubesOptions o;
        o.iso = 0;
        const Mesh m = marching_cubes(vm.volume, o);
        AtlasOptions ao;
        ao.texel_size = 0.1;
        ao.max_texture = 512;   // several pages
        const Atlas a = build_atlas(m, ao, name);
        INFO(name << ": " << a.charts.size() << " charts on " << a.pages.size() << " pages");
        REQUIRE(a.pages.size() >= 2);
        // Every texel within the gutter of a triangle belongs to that triangle's chart only.
        std::vector<std::vector<std::int64_t>> owner;
        for (const auto& [w, h] : a.pages) owner.emplace_back(std::size_t(w) * std::size_t(h), -1);
        long clashes = 0, outside = 0, claimed = 0;
        for (std::size_t t = 0; t < m.triangle_count(); ++t) {
            const std::uint32_t c = a.triangle_chart[t];
            const auto [w, h] = a.pages[std::size_t(a.charts[c].page)];
            texels_near(a, t, a.gutter, [&](int x, int y, double) {
                if (x < 0 || y < 0 || x >= w || y >= h) return void(++outside);
                std::int64_t& o = owner[std::size_t(a.charts[c].page)][std::size_t(y) * std::size_t(w) + std::size_t(x)];
                if (o >= 0 && o != c) ++clashes;
                if (o < 0) ++claimed;
                o = c;
            });
        }
        CHECK(claimed > 0);
        CHECK(clashes == 0);
        CHECK(outside == 0);
        // Every triangle within 2% of the target texel density (conformal charts bend triangles by
        // up to max_stretch, unfolded ones not at all).
        const std::vector<double> d = texel_density_ratios(m, a);
        CHECK(d.size() == m.triangle_count());
        CHECK(*std::min_element(d.begin(), d.end()) > 0.98);
        CHECK(*std::max_element(d.begin(), d.end()) < 1.02);
        // Every edge of the closed mesh is either laid out continuously or a seam.
        CHECK(a.unfolded_edges + a.seam_edges == long(3 * m.triangle_count() / 2));
        CHECK(a.unfolded_edges > a.seam_edges);
    }
}

TEST_CASE("atlas: conformal charts on the ball keep most edges continuous and fill more of the page than unfolding alone", "[bake]")
{
    models::VolumeModel vm;
    REQUIRE(models::make_volume_model("ball", 61, 1, vm));
    MarchingCubesOptions o;
    o.iso = 0;
    const Mesh m = marching_cubes(vm.volume, o);
    AtlasOptions conformal;
    conformal.texel_size = 0.2;
    AtlasOptions unfolded = conformal;
    unfolded.disk_radius = 0;
    const double inside = surface_area(m) / (conformal.texel_size * conformal.texel_size);
    auto utilization = [&](const Atlas& a) {
        double texels = 0;
        for (const auto& [w, h] : a.pages) texels += double(w) * double(h);
        return inside / texels;
    };
    const Atlas c = build_atlas(m, conformal, "ball"), u = build_atlas(m, unfolded, "ball");
    INFO("conformal: " << c.charts.size() << " charts, " << c.seam_edges << " seam edges, utilization " << utilization(c) << "; unfolded: " << u.charts.size()
                       << " charts, " << u.seam_edges << " seam edges, utilization " << utilization(u));
    // Measured: 92 charts, 2,019 seam edges of 18,084, utilization 0.446; unfolding alone: 87
    // charts, 6,115 seam edges, 0.378.
    CHECK(double(c.seam_edges) < 0.12 * double(c.seam_edges + c.unfolded_edges));
    CHECK(c.seam_edges < u.seam_edges / 2);
    CHECK(utilization(c) > utilization(u) + 0.05);
    const std::vector<double> d = texel_density_ratios(m, c);
    CHECK(*std::min_element(d.begin(), d.end()) > 0.98);
    CHECK(*std::max_element(d.begin(), d.end()) < 1.02);
}

TEST_CASE("an atlas that cannot fit is one clear error", "[bake]")
{
    const models::VolumeModel vm = models::ball(41);
    MarchingCubesOptions o;
    o.iso = 0;
    const Mesh m = marching_cubes(vm.volume, o);
    AtlasOptions ao;
    ao.texel_size = 0.001;
    ao.max_texture = 64;
    CHECK_THROWS_WITH(build_atlas(m, ao, "ball.nii"),
                      Catch::StartsWith("ball.nii: triangle ") && Catch::Contains("more than a 64-texel page; raise --texel-size"));
    ao.texel_size = 0.05;
    ao.max_pages = 2;
    CHECK_THROWS_WITH(build_atlas(m, ao, "ball.nii"),
                      "ball.nii: the atlas needs more than 2 pages of 64 texels at texel size 0.05; raise --texel-size or --max-texture");
}

TEST_CASE("the ball with the ramp: the size read from the texture alone is the specification's, the baselines are worse", "[bake][slow]")
{
    const Scene s(models::ball());   // radius 30 in a 101^3 grid at 1 mm
    const Image ramp = models::ramp(512);
    const BakeResult h = s.bake(ramp, 5);
    REQUIRE(h.texels.planar_texels == 0);
    const ScaleStats t = summarize(scale_from_texture(s.mesh, h, 0.2, 7));
    INFO("texture: " << t.count << " samples, area " << t.area_p5 << " / " << t.area_median << " / " << t.area_p95 << ", anisotropy " << t.aniso_median << " / "
                     << t.aniso_p95 << "; frames: area " << h.stats.scale.area_p5 << " / " << h.stats.scale.area_median << " / " << h.stats.scale.area_p95);
    REQUIRE(t.count > 20000);
    // The acceptance: median area scale within 3% of 1; and docs/mapping.md §7's row for 5 units per
    // instance (0.89 / 1.02 / 1.13, anisotropy 1.21).
    CHECK(std::abs(t.area_median - 1) < 0.03);
    CHECK(t.area_median == Approx(1.02).margin(0.02));
    CHECK(t.area_p5 == Approx(0.89).margin(0.05));
    CHECK(t.area_p95 == Approx(1.13).margin(0.03));
    CHECK(t.aniso_median == Approx(1.21).margin(0.05));
    // The report's figures (from the frame at each texel) agree with the texture's.
    CHECK(h.stats.scale.area_median == Approx(t.area_median).margin(0.02));
    CHECK(h.stats.scale.aniso_median == Approx(t.aniso_median).margin(0.05));

    // Environment mapping, measured the same way: a fixed tiling per wall, too small on the ball and
    // varying over it (on this tight box: median 1.33, p5 1.05, p95 1.86).
    const BakeResult eb = s.bake(ramp, 5, MappingKind::envmap);
    const ScaleStats e = summarize(scale_from_texture(s.mesh, eb, 0.2, 7));
    INFO("envmap: area " << e.area_p5 << " / " << e.area_median << " / " << e.area_p95 << "; frames " << eb.stats.scale.area_p5 << " / "
                         << eb.stats.scale.area_median << " / " << eb.stats.scale.area_p95);
    CHECK(e.area_median > 1.25);
    CHECK(e.area_p95 / e.area_p5 > 1.25 * t.area_p95 / t.area_p5);
    CHECK(eb.stats.scale.area_median == Approx(e.area_median).margin(0.03));
    // Triplanar: the blend of three projections leaves the coordinates mixed where walls meet.
    const ScaleStats tp = summarize(scale_from_texture(s.mesh, s.bake(ramp, 5, MappingKind::triplanar), 0.2, 7));
    INFO("triplanar: area " << tp.area_p5 << " / " << tp.area_median << " / " << tp.area_p95 << ", anisotropy " << tp.aniso_p95);
    CHECK(std::abs(tp.area_median - 1) > std::abs(t.area_median - 1));
    CHECK(tp.aniso_p95 > t.aniso_p95);
}

TEST_CASE("seams: both sides of every seam agree on the skin pattern, and the measure sees a broken atlas", "[bake]")
{
    const Scene s(models::ball(61));
    BakeResult r = s.bake(models::skin(512), 5, MappingKind::homotopy, 0);
    INFO("seams: " << r.stats.seams.edges << " edges, median " << r.stats.seams.median << ", p99 " << r.stats.seams.p99);
    REQUIRE(r.stats.seams.edges > 1000);
    CHECK(r.stats.seams.median <= 1);
    CHECK(r.stats.seams.p99 <= 8);
    CHECK(r.stats.utilization > 0.4);
    // Paint one chart in another colour: its seams now disagree by that much.
    const Chart& c = r.atlas.charts[0];
    Image& page = r.texels.pages[std::size_t(c.page)];
    for (int y = c.y; y < c.y + c.height; ++y)
        for (int x = c.x; x < c.x + c.width; ++x) page.at(x, y)[0] = 0;
    const SeamStats broken = measure_seams(s.mesh, r.atlas, r.texels.pages);
    CHECK(broken.max > 100);
    // By kind and by level: every seam edge is a chart border or a crack inside a chart, and the
    // painted chart shows at the mip levels too (a viewer's 2 x 2 means reach across its border).
    CHECK(broken.borders.edges + broken.cracks.edges == broken.edges);
    CHECK(broken.borders.edges > 0);
    for (const SeamFigures& l : broken.levels) CHECK(l.edges == broken.edges);
    CHECK(broken.levels[0].p99 == broken.p99);
    CHECK(broken.levels[1].max > 50);
    CHECK(broken.levels[2].max > 50);
    // One colour everywhere, gutters included: no seam at any level.
    for (Image& pg : r.texels.pages)
        for (float& v : pg.pixels) v = 0.37f;
    const SeamStats flat = measure_seams(s.mesh, r.atlas, r.texels.pages);
    for (const SeamFigures& l : flat.levels) CHECK(l.max < 1e-9);
}

TEST_CASE("baking is deterministic: the same bytes at 1 and 2 threads", "[bake][slow]")
{
    const Scene s(models::torus(48));
    const Image skin = models::skin(256);
    std::vector<BakeResult> r;
    for (const int threads : {1, 2}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        r.push_back(s.bake(skin, 4));
    }
    REQUIRE(r[0].texels.pages.size() == r[1].texels.pages.size());
    CHECK(r[0].atlas.corners == r[1].atlas.corners);
    for (std::size_t p = 0; p < r[0].texels.pages.size(); ++p) CHECK(r[0].texels.pages[p].pixels == r[1].texels.pages[p].pixels);
    CHECK(r[0].stats.seams.p99 == r[1].stats.seams.p99);
    for (int l = 0; l < seam_levels; ++l) CHECK(r[0].stats.seams.levels[std::size_t(l)].p99 == r[1].stats.seams.levels[std::size_t(l)].p99);
    CHECK(r[0].stats.scale.area_median == r[1].stats.scale.area_median);
}

TEST_CASE("textured glTF: ball, torus and dipole pass the validator and read back as written", "[bake][export][slow]")
{
    test::TempDir dir("bakegltf");
    const Image skin = models::skin(256);
    std::size_t files = 0;
    for (const char* name : {"ball", "torus", "dipole"}) {
        models::VolumeModel vm;
        REQUIRE(models::make_volume_model(name, 48, 1, vm));
        const Scene s(std::move(vm));
        const BakeResult r = s.bake(skin, 6);
        files += 3 + r.texels.pages.size();   // .glb; .gltf, .bin and the images
        GltfAsset asset{r.parts, r.texels.pages};
        GltfOptions g;
        g.unlit = std::string(name) == "torus";
        g.camera = Camera{Vec3(24, -60, 24), Vec3(24, 24, 24), Vec3::UnitZ(), 40};
        g.extras_json = R"({"homotex":{"pattern_size":6}})";
        for (const char* ext : {".glb", ".gltf"}) {
            const std::string file = dir.file(std::string(name) + ext);
            write_gltf(file, asset, g);
            test::check_validator_clean(file);
            tinygltf::TinyGLTF loader;
            tinygltf::Model model;
            std::string err, warn;
            REQUIRE((std::string(ext) == ".glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, file) : loader.LoadASCIIFromFile(&model, &err, &warn, file)));
            CHECK(err.empty());
            const tinygltf::Mesh& mesh = model.meshes.at(0);
            REQUIRE(mesh.primitives.size() == r.parts.size());
            REQUIRE(model.images.size() == r.texels.pages.size());
            for (std::size_t p = 0; p < r.parts.size(); ++p) {
                const tinygltf::Primitive& prim = mesh.primitives[p];
                const tinygltf::Accessor& uva = model.accessors[std::size_t(prim.attributes.at("TEXCOORD_0"))];
                REQUIRE(uva.count == r.parts[p].vertex_count());
                const tinygltf::BufferView& v = model.bufferViews[std::size_t(uva.bufferView)];
                std::vector<float> uv(2 * uva.count);
                std::memcpy(uv.data(), model.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + uva.byteOffset, 8 * uva.count);
                CHECK(uv == r.parts[p].uvs);
                CHECK(model.accessors[std::size_t(prim.attributes.at("NORMAL"))].count == uva.count);
                // The texture: the page as 8 bits.
                const tinygltf::Material& mat = model.materials[std::size_t(prim.material)];
                const tinygltf::Image& img = model.images[std::size_t(model.textures[std::size_t(mat.pbrMetallicRoughness.baseColorTexture.index)].source)];
                const Image& page = r.texels.pages[p];
                REQUIRE(img.width == page.width);
                REQUIRE(img.height == page.height);
                long differ = 0;
                for (int y = 0; y < page.height; ++y)
                    for (int x = 0; x < page.width; ++x)
                        for (int k = 0; k < 3; ++k)
                            differ += img.image[(std::size_t(y) * std::size_t(page.width) + std::size_t(x)) * std::size_t(img.component) + std::size_t(k)] !=
                                std::lround(std::clamp(page.at(x, y)[k], 0.f, 1.f) * 255);
                CHECK(differ == 0);
                CHECK(mat.pbrMetallicRoughness.metallicFactor == 0);
                CHECK(mat.pbrMetallicRoughness.roughnessFactor == 1);
                CHECK(mat.extensions.count("KHR_materials_unlit") == (g.unlit ? 1u : 0u));
            }
            CHECK(model.samplers.at(0).minFilter == TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR);
            CHECK(model.samplers.at(0).magFilter == TINYGLTF_TEXTURE_FILTER_LINEAR);
            REQUIRE(model.cameras.size() == 1);
            CHECK(model.cameras[0].perspective.yfov == Approx(40 * M_PI / 180));
            CHECK(model.asset.extras.Get("homotex").Get("pattern_size").GetNumberAsDouble() == 6);
        }
    }
    // .gltf: the JSON, its .bin and one image per page; nothing else left behind.
    for (const char* name : {"ball", "torus", "dipole"}) {
        CHECK(std::filesystem::exists(dir.file(std::string(name) + ".bin")));
        CHECK(std::filesystem::exists(dir.file(std::string(name) + "_0.png")));
    }
    CHECK(dir.count() == files);
}

TEST_CASE("a dose cloud cropped through its surface: the caps carry the pattern at its size, the rims keep the surface's", "[bake]")
{
    // models::dose: the 30 Gy surface cut obliquely by the grid's z faces. Marching Cubes closes it
    // with caps half a voxel beyond the faces; their texels are mapped with the face's plane (no
    // projection: the clamped field beyond a face is the rim extruded, and projecting onto it gave
    // a band a voxel wide constant along the radius). The smoothing is chosen as bake chooses it:
    // with clamped edges no width holds (the rim's bend), with the edges continued one does.
    const models::VolumeModel vm = models::dose();
    const Volume& v = vm.volume;
    const Field f(v, 3);
    const LevelSet ls{f, vm.iso, Inside::greater};
    const Box box = surface_box(ls, "dose").box;
    MarchingCubesOptions mo;
    mo.iso = vm.iso;
    const Mesh mesh = marching_cubes(v, mo);
    SmoothChoiceOptions so;
    so.map.box = box;
    so.map.density = 1.0 / 5;
    const SmoothChoice sc = choose_pattern_smooth(v, ls, so);
    INFO("chosen " << sc.sigma << ": " << sc.reason);
    REQUIRE(sc.holds);
    CHECK(sc.edges == SmoothEdges::continued);
    for (const SmoothCandidate& c : sc.tried)
        if (c.edges == SmoothEdges::clamped) CHECK(!so.bounds.holds(c.scale));
    REQUIRE(sc.smoothed);
    const Field sf(*sc.smoothed);
    BakeParams p;
    p.pattern_size = 5;
    p.box = box;
    p.mapping_field = &sf;
    p.texel_size = 5.0 / 64;
    const BakeResult r = bake_surface(mesh, ls, models::ramp(512), p, "dose");
    // A cap triangle: every corner beyond a z face. (The strip between the rim, on the face, and
    // the cap, half a voxel out, is mapped as the cap, continuous with it; being tilted, it carries
    // the cap's pattern stretched by up to 1 / cos of its tilt, over a voxel at most.)
    auto cap = [&](std::size_t t) {
        for (int k = 0; k < 3; ++k) {
            const double z = mesh_vertex(mesh, mesh.indices[3 * t + std::size_t(k)]).z();
            if (z >= v.lo().z() && z <= v.hi().z()) return false;
        }
        return true;
    };
    const ScaleStats caps = summarize(scale_from_texture(mesh, r, 1.0 / 5, 3, cap));
    const ScaleStats side = summarize(scale_from_texture(mesh, r, 1.0 / 5, 7, [&](std::size_t t) { return !cap(t); }));
    INFO("caps: " << caps.count << " samples, area " << caps.area_p5 << " / " << caps.area_median << " / " << caps.area_p95 << ", anisotropy p95 "
                  << caps.aniso_p95 << "; side: " << side.count << ", " << side.area_p5 << " / " << side.area_median << " / " << side.area_p95
                  << "; planar texels " << r.texels.planar_texels);
    // The caps: the pattern at one size all over, and square (with the band of radial stripes the
    // low tail fell towards 0). Measured 0.9814 at p5 and median, 1.005 at p95, anisotropy p95 1.003:
    // the 2% under 1 is the ramp's, read through its prefiltered copy (the side has it too).
    REQUIRE(caps.count > 5000);
    CHECK(std::abs(caps.area_median - 1) < 0.02);
    CHECK(caps.area_p95 / caps.area_p5 < 1.03);
    CHECK(caps.aniso_p95 < 1.02);
    // The rims, where the cap's plane meets the surface's frames (by design, as in the ray-caster):
    // counted apart from the seams, the rest of the edges the same.
    const SeamStats all = measure_seams(mesh, r.atlas, r.texels.pages);
    INFO("seams " << r.stats.seams.edges << " edges, p99 " << r.stats.seams.p99 << "; rims " << r.stats.seams.rim_edges << "; all p99 " << all.p99);
    CHECK(r.stats.seams.rim_edges > 50);   // measured 81 (p99 0.99 without them, 18.6 with)
    CHECK(all.rim_edges == 0);
    CHECK(all.edges == r.stats.seams.edges + r.stats.seams.rim_edges);
    // The rest: issue 22's bounds.
    REQUIRE(side.count > 20000);
    CHECK(side.area_p5 >= 0.85);
    CHECK(std::abs(side.area_median - 1) <= 0.03);
    CHECK(side.area_p95 <= 1.20);
}

TEST_CASE("the head with the coordinate ramp at the defaults: the size read from the texture alone", "[bake][mri][slow]")
{
    // bake's default pipeline on the MRI head (the suggested iso, the visible surface, decimation to
    // 200,000 triangles, the smoothing width chosen, the automatic texel), the ramp at 12 mm per
    // instance; docs/mapping.md §7 read from the float texels alone. Issue 22's acceptance: median within 3%
    // of 1, p5 >= 0.85, p95 <= 1.20.
    VolumeBakeOptions o;
    o.bake.pattern_size = 12;
    const VolumeBake vb = bake_volume(read_volume(std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz"), models::ramp(512), o, "head");
    REQUIRE(vb.iso == 35.0);
    REQUIRE(vb.mesh.triangle_count() == 200000);
    CHECK(vb.smoothing->choice.sigma == 24);
    const Mesh& mesh = vb.mesh;
    const BakeResult& r = vb.bake;
    const ScaleStats t = summarize(scale_from_texture(mesh, r, 1.0 / 12, 7));
    INFO("texture: " << t.count << " samples, area " << t.area_p5 << " / " << t.area_median << " / " << t.area_p95 << ", anisotropy " << t.aniso_median
                     << "; frames: area " << r.stats.scale.area_p5 << " / " << r.stats.scale.area_median << " / " << r.stats.scale.area_p95);
    // Measured on 2026-12-21: 635,714 samples, 0.882 / 0.984 / 1.102, anisotropy 1.07 (the report's
    // frame-based figures 0.858 / 1.001 / 1.124).
    REQUIRE(t.count > 100000);
    CHECK(std::abs(t.area_median - 1) <= 0.03);
    CHECK(t.area_p5 >= 0.85);
    CHECK(t.area_p95 <= 1.20);
}

TEST_CASE("bake_volume: an iso outside the data, a level set with no surface and an unreadable cavity range are one clear error naming the source", "[bake]")
{
    const models::VolumeModel ball = models::ball(41);   // a signed distance, positive inside: at most 12
    const Image ramp = models::ramp(64);
    VolumeBakeOptions o;
    o.bake.pattern_size = 5;
    o.iso = 25;
    CHECK_THROWS_WITH(bake_volume(ball.volume, ramp, o, "ball.nii"), Catch::StartsWith("ball.nii: iso 25 is outside the data range [-"));
    // A constant volume at its own value: no grid edge crosses iso.
    Volume flat = ball.volume;
    std::fill(flat.data.begin(), flat.data.end(), 3.0f);
    o.iso = 3;
    o.inside = Inside::less;
    CHECK_THROWS_WITH(bake_volume(flat, ramp, o, "flat.nii"), Catch::StartsWith("flat.nii: no surface at iso 3"));
    o = {};
    o.bake.pattern_size = 5;
    o.iso = 0;
    o.cavity.image = &ramp;
    o.cavity.spec.range = std::array<double, 2>{1, -1};   // HI on the outside of LO
    CHECK_THROWS_WITH(bake_volume(ball.volume, ramp, o, "ball.nii"), Catch::Contains("HI must lie on the object's side of LO"));
}

TEST_CASE("seam solve: a checker's seams close at level 0, every texel stays in [0, 1], only the seams' texels move, the same bytes at 1 and 2 threads",
          "[bake]")
{
    const Scene s(models::ball(61));
    const Image checker = models::checker(256);
    BakeParams p;
    p.pattern_size = 5;
    p.box = s.box;
    p.texel_size = 0.4;   // a coarse atlas: a quick test
    p.solve_seams = false;
    const BakeResult before = bake_surface(s.mesh, *s.ls, checker, p, "model");
    p.solve_seams = true;
    std::vector<BakeResult> after;
    for (const int threads : {1, 2}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        after.push_back(bake_surface(s.mesh, *s.ls, checker, p, "model"));
    }
    const BakeResult& a = after[0];
    const SeamSolveStats& st = a.stats.seam_solve;
    INFO("seams before: median " << before.stats.seams.median << ", p99 " << before.stats.seams.p99 << "; after: median " << a.stats.seams.median << ", p99 "
                                 << a.stats.seams.p99 << "; " << st.texels << " texels, " << st.held << " held, " << st.rounds << " rounds");
    REQUIRE(st.seam_edges == a.stats.seams.edges);
    CHECK(st.texels > 0);
    CHECK(before.stats.seams.p99 > 8);
    CHECK(a.stats.seams.p99 < 0.5 * before.stats.seams.p99);
    CHECK(a.stats.seams.median <= before.stats.seams.median + 0.01);
    // The same atlas; texels move only where the seams' lookups read them, and stay in range.
    REQUIRE(a.atlas.corners == before.atlas.corners);
    long moved = 0;
    for (std::size_t pg = 0; pg < a.texels.pages.size(); ++pg) {
        const std::vector<float>& x = a.texels.pages[pg].pixels;
        const std::vector<float>& y = before.texels.pages[pg].pixels;
        REQUIRE(x.size() == y.size());
        const int ch = a.texels.pages[pg].channels;
        for (std::size_t i = 0; i < x.size(); i += std::size_t(ch)) {
            bool differs = false;
            for (int c = 0; c < ch; ++c) differs |= x[i + std::size_t(c)] != y[i + std::size_t(c)];
            moved += differs;
        }
        CHECK(*std::min_element(x.begin(), x.end()) >= 0.f);
        CHECK(*std::max_element(x.begin(), x.end()) <= 1.f);
    }
    CHECK(moved > 0);
    CHECK(moved <= st.texels);
    for (std::size_t pg = 0; pg < a.texels.pages.size(); ++pg) CHECK(a.texels.pages[pg].pixels == after[1].texels.pages[pg].pixels);
    // Between the report's sample points too (a quarter and three quarters of the way through each
    // texel of edge length, where neither the report nor the solve's quadrature samples): the mean
    // largest channel difference at least halves.
    auto between = [&](const BakeResult& r) {
        double sum = 0;
        long count = 0;
        for (const SeamEdge& e : seam_edges(s.mesh, r.atlas, nullptr)) {   // the ball meets no face of its grid: no rims
            const int k = std::max(2, int(std::ceil(e.length / r.atlas.texel_size)));
            for (int j = 0; j < 2 * k; ++j) {
                const double f = (j + 0.25 + 0.5 * (j % 2)) / (2 * k);
                const Eigen::Vector2d x = e.a0 + f * (e.a1 - e.a0), y = e.b0 + f * (e.b1 - e.b0);
                const Color ca = sample_page(r.texels.pages[std::size_t(e.pa)], x.x(), x.y()),
                            cb = sample_page(r.texels.pages[std::size_t(e.pb)], y.x(), y.y());
                sum += std::max({std::abs(ca[0] - cb[0]), std::abs(ca[1] - cb[1]), std::abs(ca[2] - cb[2])});
                ++count;
            }
        }
        return sum / double(std::max(1L, count));
    };
    const double mb = between(before), ma = between(a);
    INFO("between the sample points: mean " << mb << " before, " << ma << " after");
    CHECK(ma < 0.5 * mb);
}
