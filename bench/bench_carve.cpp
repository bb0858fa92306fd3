// Carving the MRI head (docs/mapping.md §8): the skin pattern's intensity carves the outer skin
// (--outer, largest component) DEPTH mm deep in depth mode at supersample K, 12 mm per instance,
// mapping variables from the 16 mm smoothed volume. Reports the carve's time and counts, whether
// the result is closed and manifold, and how well the carved depth follows the pattern: at every
// vertex, |d(x) - DEPTH p(x)| (d: the walk onto the level set), against half a fine voxel.
// Not a test: numbers for README.md and docs/cavity.md.
//
//   build/bench/bench_carve [DEPTH] [K]     (default 1.5 mm, K = 1)
#include "core/cavity.h"
#include "core/fill.h"
#include "core/smooth.h"
#include "core/surface_box.h"
#include "core/volume_io.h"
#include "extract/carve.h"
#include "extract/components.h"
#include "extract/mesh_analysis.h"
#include "models/patterns.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

using namespace homotex;

int main(int argc, char** argv)
{
    const double depth = argc > 1 ? std::stod(argv[1]) : 1.5;
    const int K = argc > 2 ? std::stoi(argv[2]) : 1;
    const std::string path = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const double iso = 35;
    const Volume v = fill_cavities(read_volume(path), iso, Inside::greater);
    const Field f(v);
    const LevelSet ls{f, iso};
    const Volume smooth = gaussian_smooth(v, 16);
    const Field sf(smooth);
    const Image skin = models::skin(512);
    CavityParams cp;
    cp.mode = CavityMode::depth;
    cp.depth = depth;
    cp.map.box = surface_box(ls, path).box;
    cp.map.density = 1.0 / 12;
    cp.mapping_field = &sf;
    const CarvedField g(ls, skin, cp);
    CarveOptions co;
    co.supersample = K;
    CarveStats st;
    const auto t0 = std::chrono::steady_clock::now();
    const Mesh raw = extract_carved(g, co, &st);
    const double carve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ComponentReport cr;
    const Mesh m = filter_components(raw, parse_keep("largest"), &cr);
    const MeshAnalysis an = analyze_mesh(m, false);
    std::printf("%s: carve %.1f mm deep at K = %d: fine grid %dx%dx%d, %ld field samples, %ld undecided by the field alone, %.2f s\n", path.c_str(), depth, K,
                st.dims[0], st.dims[1], st.dims[2], st.samples, st.undecided_samples, carve_s);
    std::printf("%zu triangles in %zu components; the largest %zu triangles, closed and manifold: %s, genus %ld\n", raw.triangle_count(), cr.components,
                m.triangle_count(), an.closed_manifold() ? "yes" : "no", an.genus);
    // The depth at every vertex against the pattern's: d(x) by the walk, p(x) as carved.
    std::vector<double> err(m.vertex_count(), -1);
    const Vec3 lo = v.lo(), hi = v.hi();
    tbb::parallel_for(std::size_t(0), m.vertex_count(), [&](std::size_t i) {
        const Vec3 x(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
        if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) return;   // caps
        ProjectOptions po;
        po.max_distance = depth + 2 * f.min_spacing();
        po.max_steps = 40;
        const auto P = project_to_level(f, iso, x, po);
        if (!P) return;
        const FieldSample s = f.sample(x);
        const double d = (s.value >= iso ? 1.0 : -1.0) * (*P - x).norm();
        err[i] = std::abs(d - depth * g.intensity(x, s));
    });
    std::vector<double> e;
    for (double x : err)
        if (x >= 0) e.push_back(x);
    std::sort(e.begin(), e.end());
    const double half = 0.5 * f.min_spacing() / K;
    const auto within = std::count_if(e.begin(), e.end(), [&](double x) { return x <= half; });
    std::printf("depth - %.1f p at %zu vertices: median %.3f, p99 %.3f, max %.3f mm; within half a fine voxel (%.3f mm): %zu, all but %zu\n", depth, e.size(),
                e[e.size() / 2], e[e.size() * 99 / 100], e.back(), half, std::size_t(within), e.size() - std::size_t(within));
}
