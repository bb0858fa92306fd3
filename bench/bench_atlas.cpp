// Atlas layout on the MRI head's outer skin, as the demo extracts it (--outer, largest component,
// 12 mm pattern: texel 12/64 mm): charts, pages, utilization, seam edges, the worst texel density
// error and the time to build, at the default options. Not a test: numbers for README.md.
//
//   build/bench/bench_atlas [MAX_TRIANGLES]     (default: undecimated, as the demo)
#include "bake/atlas.h"
#include "bake/atlas_quality.h"
#include "core/fill.h"
#include "core/volume_io.h"
#include "extract/components.h"
#include "extract/decimate.h"
#include "extract/marching_cubes.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

using namespace homotex;

int main(int argc, char** argv)
{
    const std::string path = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const double iso = 35.0;
    const Volume v = fill_cavities(read_volume(path), iso, Inside::greater);
    MarchingCubesOptions mo;
    mo.iso = iso;
    Mesh m = filter_components(marching_cubes(v, mo), parse_keep("largest"));
    if (argc > 1) {
        const Field f(v);
        DecimateOptions dop;
        dop.max_triangles = std::size_t(std::stoul(argv[1]));
        m = decimate(m, LevelSet{f, iso}, dop);
    }
    AtlasOptions ao;
    ao.texel_size = 12.0 / 64;
    for (const double radius : {ao.disk_radius, 0.0}) {
        AtlasOptions o = ao;
        o.disk_radius = radius;
        const auto t0 = std::chrono::steady_clock::now();
        const Atlas atlas = build_atlas(m, o, path);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        double texels = 0;
        for (const auto& [w, h] : atlas.pages) texels += double(w) * h;
        const std::vector<double> d = texel_density_ratios(m, atlas);
        const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
        std::printf("%s: %zu triangles, %zu charts, %zu page(s) (first %dx%d), utilization %.3f, seam edges %ld of %ld, density %.4f..%.4f, %.2f s\n",
                    radius > 0 ? "conformal + unfolded" : "unfolded only", m.triangle_count(), atlas.charts.size(), atlas.pages.size(),
                    atlas.pages[0][0], atlas.pages[0][1], surface_area(m) / (ao.texel_size * ao.texel_size) / texels, atlas.seam_edges,
                    atlas.seam_edges + atlas.unfolded_edges, *lo, *hi, s);
    }
}
