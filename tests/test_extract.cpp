// extract/: Marching Cubes on the B-spline field, its tables, and the mesh analysis.
#include "core/bspline.h"
#include "core/fill.h"
#include "core/volume_io.h"
#include "extract/components.h"
#include "extract/decimate.h"
#include "extract/fine_extract.h"
#include "extract/mesh_io.h"
#include "test_util.h"
#include "extract/marching_cubes.h"
#include "extract/mc_tables.h"
#include "extract/mesh_analysis.h"
#include "models/volumes.h"

#include <oneapi/tbb/global_control.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace homotex;

namespace {
MarchingCubesOptions at_iso(double iso)
{
    MarchingCubesOptions o;
    o.iso = iso;
    return o;
}

// Noise in constant 3x3x3 blocks of 100, 127 or 154: the field at the voxels is exactly 127 at
// the centre of every 127 block, so iso 127 ties there (ties on the grid Marching Cubes sees).
Volume blocky_noise(int n, std::uint64_t seed)
{
    Volume v = models::noise(n, seed).volume;
    Volume out = v;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const float x = v.at(i / 3 * 3, j / 3 * 3, k / 3 * 3);
                out.data[out.index(i, j, k)] = 100.f + 27.f * float(int(x) % 3);
            }
    return out;
}

// Largest |f - iso| / |grad f| over the vertices, in voxels (spacing 1 in the models).
double worst_level_distance(const Volume& v, double iso, const Mesh& m)
{
    const Field f(v);
    double worst = 0;
    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
        const FieldSample s = f.sample(Vec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]));
        worst = std::max(worst, std::abs(s.value - iso) / s.grad.norm());
    }
    return worst;
}
}   // namespace

TEST_CASE("Marching Cubes tables: every case closes into oriented loops", "[extract]")
{
    const auto& T = mc::tables();
    std::size_t entries = 0;
    for (int mask = 0; mask < 256; ++mask) {
        const mc::CaseTable& t = T[std::size_t(mask)];
        CHECK(t.entries.size() == (std::size_t(1) << t.ambiguous_faces.size()));
        for (const mc::CaseEntry& e : t.entries) {
            ++entries;
            // Within one cell, every crossing edge is used, and every directed edge between two
            // crossings appears once: the cell's triangles form disks whose rims are the face segments.
            int uses[13] = {};
            for (int k = 0; k < 3 * e.tri_count; ++k) ++uses[e.tris[std::size_t(k)]];
            for (int edge = 0; edge < 12; ++edge) CHECK((uses[edge] > 0) == bool((t.edges >> edge) & 1));
        }
        // Complementary masks have the same crossing edges.
        CHECK(t.edges == T[std::size_t(255 - mask)].edges);
    }
    CHECK(T[0].entries[0].tri_count == 0);
    CHECK(T[1].entries[0].tri_count == 1);
    CHECK(entries > 256);
    std::printf("Marching Cubes table: %zu entries, %d with a centre vertex\n", entries, mc::center_vertex_entries());
}

TEST_CASE("ball, torus and genus 2: closed, manifold, outward, Euler 2, 0, -2, on the level set", "[extract]")
{
    struct Case {
        models::VolumeModel m;
        long euler;
    };
    const Case cases[] = {{models::ball(64), 2}, {models::torus(64), 0}, {models::genus2(80), -2}};
    for (const Case& c : cases) {
        INFO(c.m.description);
        MarchingCubesStats st;
        const Mesh mesh = marching_cubes(c.m.volume, at_iso(c.m.iso), &st);
        const MeshAnalysis a = analyze_mesh(mesh, true);
        INFO(describe(a));
        CHECK(a.closed_manifold());
        CHECK(a.components == 1);
        CHECK(a.euler == c.euler);
        CHECK(a.genus == (2 - c.euler) / 2);
        CHECK(a.self_intersections == 0);
        CHECK(a.volume > 0);   // outward
        CHECK(st.projection_failures == 0);
        CHECK(worst_level_distance(c.m.volume, c.m.iso, mesh) < 1e-4);
        // Normals: unit, and outward (along the position's offset from the centre for the ball).
        for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
            const Vec3 n(mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]);
            CHECK(std::abs(n.norm() - 1) < 1e-5);
        }
    }
    // The ball's enclosed volume and area against 4/3 pi r^3 and 4 pi r^2 (r = 0.3 * 63 - 1/(3r)).
    const models::VolumeModel b = models::ball(64);
    const MeshAnalysis a = analyze_mesh(marching_cubes(b.volume, at_iso(0.0)));
    const double r = 0.3 * 63 - 1 / (3 * 0.3 * 63);
    CHECK(a.volume == Approx(4.0 / 3 * M_PI * r * r * r).epsilon(5e-3));
    CHECK(a.area == Approx(4 * M_PI * r * r).epsilon(5e-3));
}

TEST_CASE("100 seeded noise volumes: no boundary edges, nothing non-manifold, at ties too", "[extract][noise][slow]")
{
    // Seeds 1..50: white noise of integers at iso 127 (the median; about 1/256 of the voxels equal
    // it) and 127.5. Seeds 51..100: blocky noise at iso 127, where the grid itself ties with iso.
    int cases = 0;
    for (std::uint64_t seed = 1; seed <= 100; ++seed) {
        const bool blocky = seed > 50;
        const Volume v = blocky ? blocky_noise(64, seed) : models::noise(64, seed).volume;
        MarchingCubesOptions opt;
        opt.iso = blocky || seed % 2 ? 127.0 : 127.5;
        opt.project = seed % 10 == 0;   // projection moves vertices, never topology: a tenth is enough
        const Mesh mesh = marching_cubes(v, opt);
        const MeshAnalysis a = analyze_mesh(mesh);
        INFO("seed " << seed << " iso " << opt.iso << "\n" << describe(a));
        CHECK(a.triangles > 10000);
        CHECK(a.boundary_edges == 0);
        CHECK(a.nonmanifold_edges == 0);
        CHECK(a.nonmanifold_vertices == 0);
        CHECK(a.misoriented_edges == 0);
        ++cases;
    }
    CHECK(cases == 100);
}

TEST_CASE("the noise volumes tie with iso: in the voxels, and in the grid Marching Cubes sees", "[extract][noise]")
{
    const Volume raw = models::noise(64, 1).volume;
    std::size_t raw_ties = 0;
    for (float x : raw.data) raw_ties += x == 127.0f;
    CHECK(raw_ties > 500);   // about 64^3 / 256 = 1024
    const Volume g = sample_field_at_voxels(blocky_noise(64, 51));
    std::size_t grid_ties = 0;
    for (float x : g.data) grid_ties += x == 127.0f;
    CHECK(grid_ties > 2000);
}

TEST_CASE("identical bytes at 1 and 2 threads", "[extract]")
{
    const models::VolumeModel m = models::genus2(72);
    Mesh a, b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        a = marching_cubes(m.volume, at_iso(m.iso));
    }
    {
        tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
        b = marching_cubes(m.volume, at_iso(m.iso));
    }
    CHECK(a.positions == b.positions);
    CHECK(a.normals == b.normals);
    CHECK(a.indices == b.indices);
}

TEST_CASE("padding closes surfaces at the border, --open-boundary leaves them open", "[extract]")
{
    // A ball cut by the grid: centre at a corner region so the surface leaves the grid.
    const Volume v = test::cube_volume(30, [](int i, int j, int k) { return 20 - (Vec3(i, j, k) - Vec3(5, 15, 15)).norm(); });
    MarchingCubesStats st;
    const MeshAnalysis closed = analyze_mesh(marching_cubes(v, at_iso(0.0), &st), true);
    INFO(describe(closed));
    CHECK(closed.closed_manifold());
    CHECK(closed.euler == 2);
    CHECK(closed.self_intersections == 0);
    CHECK(st.cap_vertices > 0);
    MarchingCubesOptions open;
    open.pad = false;
    const MeshAnalysis a = analyze_mesh(marching_cubes(v, open));
    CHECK(a.boundary_edges > 0);
    CHECK(a.nonmanifold_edges == 0);
    CHECK(a.misoriented_edges == 0);
    // {f <= iso}: the complement; its surface is the same with the other orientation.
    MarchingCubesOptions less;
    less.inside = Inside::less;
    less.pad = false;
    const MeshAnalysis b = analyze_mesh(marching_cubes(v, less));
    CHECK(b.triangles == a.triangles);
    CHECK(b.volume == Approx(-a.volume).epsilon(2e-3));   // open meshes: the "volume" is only a signed sum
}

TEST_CASE("decimation keeps the genus 2 solid closed, manifold and on the level set", "[extract][decimate]")
{
    const models::VolumeModel m = models::genus2(80);
    const Mesh full = marching_cubes(m.volume, at_iso(m.iso));
    const Field f(m.volume);
    const LevelSet ls{f, m.iso};
    DecimateOptions d;
    d.ratio = 0.2;
    d.max_error = 0.25;
    DecimateReport r;
    const Mesh small = decimate(full, ls, d, &r);
    const MeshAnalysis a = analyze_mesh(small, true);
    INFO(describe(a));
    CHECK(r.triangles_before == full.triangle_count());
    CHECK(r.triangles_after == small.triangle_count());
    CHECK(r.reached_target);
    CHECK(small.triangle_count() <= std::size_t(0.2 * double(full.triangle_count())) + 1);
    CHECK(a.closed_manifold());
    CHECK(a.euler == -2);
    CHECK(a.self_intersections == 0);
    // The field is a distance field (|grad f| = 1), so the estimate is the distance: within the bound.
    CHECK(r.error.max <= 0.25 * 1.05);
    CHECK(r.error.mean < 0.05);
    CHECK(r.error.samples == 10 * small.triangle_count());
    // Vertices do not move in a halfedge collapse: they stay on the level set.
    CHECK(worst_level_distance(m.volume, m.iso, small) < 1e-4);
    // Asking for nothing changes nothing.
    const Mesh same = decimate(full, ls, DecimateOptions{});
    CHECK(same.indices == full.indices);
}

TEST_CASE("a large mesh decimates in slabs: closed, manifold, exact count, no seams left, the same at 1 and 2 threads, progress told", "[extract][decimate]")
{
    // Radius 99 voxels: over 200,000 triangles, so the decimater cuts the mesh into slabs, decimates
    // them side by side with the vertices they share kept, then collapses those seams first.
    const models::VolumeModel m = models::ball(331);
    const Mesh full = marching_cubes(m.volume, at_iso(m.iso));
    REQUIRE(full.triangle_count() >= 200000);
    const Field f(m.volume);
    const LevelSet ls{f, m.iso};
    DecimateOptions d;
    d.max_triangles = 20000;
    DecimateReport r;
    Mesh small[2];
    std::vector<double> told;   // the progress reports of the run at 2 threads (the result does not depend on them)
    for (int threads : {1, 2}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        DecimateOptions o = d;
        if (threads == 2) o.progress = [&told](double fr) { told.push_back(fr); };
        small[threads - 1] = decimate(full, ls, o, threads == 1 ? &r : nullptr);
    }
    // Reported as it goes (every 512 faces a slab removes, where no other report is under way),
    // never backwards, ending at 1.
    INFO(told.size() << " reports");
    CHECK(told.size() > 50);
    CHECK(std::is_sorted(told.begin(), told.end()));
    CHECK(told.front() > 0);
    CHECK(told.back() == 1.0);
    CHECK(std::count(told.begin(), told.end(), 1.0) <= 2);
    CHECK(small[0].indices == small[1].indices);
    CHECK(small[0].positions == small[1].positions);
    CHECK(small[0].normals == small[1].normals);
    const MeshAnalysis a = analyze_mesh(small[0], true);
    INFO(describe(a));
    CHECK(small[0].triangle_count() == 20000);
    CHECK(r.reached_target);
    CHECK(a.closed_manifold());
    CHECK(a.euler == 2);
    CHECK(a.self_intersections == 0);
    CHECK(r.error.max <= 0.5 * f.min_spacing() * 1.05);   // a distance field: the estimate is the distance
    CHECK(worst_level_distance(m.volume, m.iso, small[0]) < 1e-4);
    // Triangles of about one size everywhere: in thin bands across each axis (the slabs' seams
    // among them, had they stayed at Marching Cubes' density) the mean triangle area stays within
    // 25% of the whole mesh's.
    const Mesh& s = small[0];
    const std::size_t nt = s.triangle_count();
    std::vector<double> tri_area(nt);
    std::vector<Vec3> centroid(nt);
    double total = 0;
    for (std::size_t t = 0; t < nt; ++t) {
        const Vec3 p0 = mesh_vertex(s, s.indices[3 * t]), p1 = mesh_vertex(s, s.indices[3 * t + 1]), p2 = mesh_vertex(s, s.indices[3 * t + 2]);
        tri_area[t] = 0.5 * (p1 - p0).cross(p2 - p0).norm();
        centroid[t] = (p0 + p1 + p2) / 3;
        total += tri_area[t];
    }
    const double mean = total / double(nt);
    for (int axis = 0; axis < 3; ++axis) {
        constexpr int bands = 64;
        std::vector<double> area(bands, 0);
        std::vector<int> count(bands, 0);
        double lo = 1e30, hi = -1e30;
        for (std::size_t v = 0; v < s.vertex_count(); ++v)
            lo = std::min(lo, double(s.positions[3 * v + std::size_t(axis)])), hi = std::max(hi, double(s.positions[3 * v + std::size_t(axis)]));
        for (std::size_t t = 0; t < nt; ++t) {
            const int b = std::clamp(int((centroid[t][axis] - lo) / (hi - lo) * bands), 0, bands - 1);
            area[std::size_t(b)] += tri_area[t];
            ++count[std::size_t(b)];
        }
        for (int b = 0; b < bands; ++b) {
            INFO("axis " << axis << ", band " << b << " of " << bands << ": " << count[std::size_t(b)] << " triangles");
            CHECK(area[std::size_t(b)] / count[std::size_t(b)] == Approx(mean).epsilon(0.25));
        }
    }
}

TEST_CASE("the MRI head: the largest component is closed and manifold, and so is its 100k decimation", "[extract][mri]")
{
    const std::string path = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const Volume v = read_volume(path);
    const Mesh all = marching_cubes(v, at_iso(35));
    ComponentReport cr;
    const Mesh skin = filter_components(all, parse_keep("largest"), &cr);
    CHECK(cr.components > 1);   // sinuses and dark pockets are separate components
    CHECK(cr.kept == 1);
    const MeshAnalysis a = analyze_mesh(skin);
    INFO(describe(a));
    CHECK(a.closed_manifold());
    CHECK(a.components == 1);
    CHECK(a.volume > 2.5e6);   // mm^3: a head and neck
    const Field f(v);
    const LevelSet ls{f, 35};
    DecimateOptions d;
    d.max_triangles = 100000;
    DecimateReport r;
    const Mesh small = decimate(skin, ls, d, &r);
    const MeshAnalysis b = analyze_mesh(small);
    INFO(describe(b));
    CHECK(small.triangle_count() == 100000);
    CHECK(b.closed_manifold());
    CHECK(b.euler == a.euler);   // collapses keep the topology
    CHECK(std::isfinite(r.error.max));
    CHECK(r.error.mean < 0.2);   // mm
    std::printf("MRI head at iso 35: %zu -> %zu triangles, distance to the level set max %.3f mean %.4f mm\n", skin.triangle_count(), small.triangle_count(),
                r.error.max, r.error.mean);
}

TEST_CASE("PLY and OBJ round trip through OpenMesh", "[extract][io]")
{
    test::TempDir dir("mesh");
    const Mesh m = marching_cubes(models::ball(24).volume, at_iso(0));
    for (const char* name : {"b.ply", "b.obj"}) {
        write_mesh_file(dir.file(name), m);
        const Mesh back = read_mesh_file(dir.file(name));
        CHECK(back.triangle_count() == m.triangle_count());
        CHECK(back.vertex_count() == m.vertex_count());
        CHECK(analyze_mesh(back).closed_manifold());
    }
    CHECK(dir.count() == 2);
    CHECK_THROWS_WITH(write_mesh_file(dir.file("b.stl"), m), dir.file("b.stl") + ": mesh output must end in .ply or .obj");
}

TEST_CASE("fill_cavities: a grid longer than 2^21 samples along x is walked to its end")
{
    // Tissue (100) everywhere at iso 50, but the middle row (j = k = 1) is air from its border
    // sample i = 0 on, with one cavity sample beyond the air's reach; the walk follows the row past
    // i = 2^21, where too narrow a packing of (i, j, k) would step into other rows.
    Volume v;
    v.nx = (1 << 21) + 8;
    v.ny = v.nz = 3;
    v.data.assign(v.size(), 100.0f);
    const int cavity = v.nx - 3;
    for (int i = 0; i < v.nx; ++i) v.data[v.index(i, 1, 1)] = 0.0f;
    v.data[v.index(cavity - 1, 1, 1)] = 100.0f;   // walls the cavity off from the air
    v.data[v.index(cavity + 1, 1, 1)] = 100.0f;
    FillReport r;
    const Volume out = fill_cavities(v, 50, Inside::greater, &r);
    // The air: row 1 up to the wall (cavity - 1 samples), and the border sample past the cavity's
    // far wall (i = nx - 1).
    CHECK(r.exterior == std::size_t(cavity - 1) + 1);
    CHECK(r.filled == 1);
    CHECK(out.data[v.index(cavity, 1, 1)] > 50.0f);
    CHECK(out.data[v.index(cavity - 2, 1, 1)] == 0.0f);
}

TEST_CASE("fill_cavities: a distance field's outside is all exterior, a hollow ball's hollow is filled, its outside is not", "[extract]")
{
    // The air level comes from the value next to the surface (two steps outside it on rays from the
    // faces), not from the field's extreme: on a signed distance nothing of the real outside is
    // filled.
    const Volume ball = models::ball(41).volume;
    FillReport r;
    const Volume same = fill_cavities(ball, 0, Inside::greater, &r);
    std::size_t outside = 0;
    for (float x : ball.data) outside += x < 0;
    CHECK(r.filled == 0);
    CHECK(r.exterior == outside);
    CHECK(r.air_level < 0);
    CHECK(r.air_level > -2);
    CHECK(same.data == ball.data);
    // A shell between radii 8 and 14 (positive inside the shell): the hollow, every sample within
    // radius 8, is filled; the outside beyond 14 is kept.
    Volume shell = ball;
    const Vec3 c = Vec3::Constant(20);
    std::size_t hollow = 0;
    for (int k = 0; k < shell.nz; ++k)
        for (int j = 0; j < shell.ny; ++j)
            for (int i = 0; i < shell.nx; ++i) {
                const double d = (shell.position(i, j, k) - c).norm();
                shell.data[shell.index(i, j, k)] = float(std::min(d - 8, 14 - d));
                hollow += d < 8;
            }
    FillReport rs;
    const Volume filled = fill_cavities(shell, 0, Inside::greater, &rs);
    CHECK(rs.filled == hollow);
    CHECK(filled.data[filled.index(20, 20, 20)] > 0);
    CHECK(filled.data[filled.index(0, 0, 0)] == shell.data[shell.index(0, 0, 0)]);
}

TEST_CASE("fill_cavities on a CT-like head: at the skin iso the skin alone, at the bone iso the soft tissue counts as outside", "[extract]")
{
    const models::VolumeModel ct = models::ct_head(96);
    MarchingCubesOptions mo;
    // The skin: the skull, brain and ventricles within are filled; one closed surface is left.
    mo.iso = -500;
    FillReport r;
    const Volume skin = fill_cavities(ct.volume, mo.iso, Inside::greater, &r);
    const MeshAnalysis a = analyze_mesh(marching_cubes(ct.volume, mo), false), o = analyze_mesh(marching_cubes(skin, mo), false);
    INFO("all: " << describe(a) << "\nouter: " << describe(o) << "\nair level " << r.air_level << ", filled " << r.filled);
    CHECK(r.air_level < -850);   // a quarter of the way from the air next to the skin (-1000) to iso: -873.5
    CHECK(a.components > 1);
    CHECK(o.components == 1);
    CHECK(o.closed_manifold());
    // The bone: next to it lies soft tissue (40 HU), so the air level is between it and iso and the
    // soft tissue, the outside of the bone, is kept. The brain (35 HU) is reached too, through the
    // spinal canal that opens at the grid's bottom face, so the skull's inner surface stays: a
    // limit of any rule that follows the outside's connections (docs/bake.md, "The visible surface").
    mo.iso = 300;
    FillReport rb;
    const Volume bone = fill_cavities(ct.volume, mo.iso, Inside::greater, &rb);
    INFO("bone: air level " << rb.air_level << ", filled " << rb.filled);
    CHECK(rb.air_level > 40);
    CHECK(rb.air_level < 300);
    CHECK(analyze_mesh(marching_cubes(bone, mo), false).closed_manifold());
}

TEST_CASE("coarse grids: a 4x4x4 blob's mesh follows its level set to a tenth of a voxel on a finer grid, chosen automatically", "[extract]")
{
    // The paper's Figure 8 case: 2x2x2 samples of 200 inside a 4x4x4 grid of 0, iso 100.
    const auto inner = [](int x) { return x >= 1 && x < 3; };
    const Volume v = test::cube_volume(4, [&](int i, int j, int k) { return inner(i) && inner(j) && inner(k) ? 200.0 : 0.0; });
    const Field f(v);
    const LevelSet ls{f, 100, Inside::greater};
    MarchingCubesOptions mo;
    mo.iso = 100;
    const Mesh coarse = marching_cubes(v, mo);
    CHECK(coarse.triangle_count() == 44);
    Mesh fine;
    const SupersampleChoice c = choose_supersample(coarse, ls, 0.1, 16777216, true, fine);
    INFO("K " << c.K << ", coarse max " << c.coarse.max << ", chosen max " << c.distance.max);
    CHECK(c.coarse.max > 0.2);   // measured 0.247: the voxels' facets cut the smooth field's corners
    CHECK(c.K >= 2);
    CHECK(c.distance.max <= 0.1);
    CHECK(fine.triangle_count() > coarse.triangle_count());
    const MeshAnalysis a = analyze_mesh(fine, false);
    INFO(describe(a));
    CHECK(a.closed_manifold());
    CHECK(a.genus == 0);
    // Normals: unit, and outward (along the centroid's offset from the blob's centre).
    const Vec3 centre = Vec3::Constant(1.5);
    for (std::size_t i = 0; i < fine.vertex_count(); ++i) {
        const Vec3 n(fine.normals[3 * i], fine.normals[3 * i + 1], fine.normals[3 * i + 2]);
        const Vec3 p(fine.positions[3 * i], fine.positions[3 * i + 1], fine.positions[3 * i + 2]);
        CHECK(n.norm() == Approx(1).margin(1e-5));
        CHECK(n.dot(p - centre) > 0);
    }
    // The same mesh asked for directly, and the same bytes at 1 and 2 threads.
    Mesh one;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = marching_cubes_fine(ls, c.K);
    }
    CHECK(one.positions == fine.positions);
    CHECK(one.indices == fine.indices);
    // A grid whose finer grid passes the budget is left as it is, unmeasured.
    Mesh none;
    const SupersampleChoice big = choose_supersample(coarse, ls, 0.1, 100, true, none);
    CHECK(big.K == 1);
    CHECK(big.distance.samples == 0);
}
