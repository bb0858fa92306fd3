// Atlas layout on the MRI head's surface as `homotex bake` makes it at its defaults (bake_volume,
// 12 mm pattern; decimated to MAX_TRIANGLES), laid out again at the bake's texel size with the
// default options and with unfolding alone: charts, pages, utilization, seam edges, the worst texel
// density error and the time to build. Not a test: numbers for README.md.
//
//   build/bench/bench_atlas [MAX_TRIANGLES]     (default: 200000, as the demo)
#include "bake/atlas.h"
#include "bake/atlas_quality.h"
#include "bake/pipeline.h"
#include "core/volume_io.h"
#include "models/patterns.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

using namespace homotex;

int main(int argc, char** argv)
{
    const std::string path = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    VolumeBakeOptions vo;
    vo.bake.pattern_size = 12;
    if (argc > 1) vo.max_triangles = std::size_t(std::stoul(argv[1]));
    const VolumeBake vb = bake_volume(read_volume(path), models::skin(512), vo, path);
    const Mesh& m = vb.mesh;
    AtlasOptions ao;
    ao.texel_size = vb.bake.stats.texel_size;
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
                    radius > 0 ? "conformal + unfolded" : "unfolded only", m.triangle_count(), atlas.charts.size(), atlas.pages.size(), atlas.pages[0][0],
                    atlas.pages[0][1], surface_area(m) / (ao.texel_size * ao.texel_size) / texels, atlas.seam_edges, atlas.seam_edges + atlas.unfolded_edges,
                    *lo, *hi, s);
    }
}
