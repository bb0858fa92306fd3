// Texel evaluation throughput: the MRI head's outer skin (as the demo bakes it: --outer, largest
// component, undecimated, 12 mm pattern, 16 mm pattern smoothing), its atlas built once, then
// the texels evaluated at 1 thread and at all threads, the best of three runs each. Not a test: numbers for README.md.
//
//   build/bench/bench_bake [VOLUME] [ISO]     (default: ch2.nii.gz at iso 35)
#include "bake/bake.h"
#include "core/fill.h"
#include "core/pattern.h"
#include "core/smooth.h"
#include "core/surface_box.h"
#include "core/volume_io.h"
#include "extract/components.h"
#include "extract/marching_cubes.h"
#include "models/patterns.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

using namespace homotex;

int main(int argc, char** argv)
{
    const std::string path = argc > 1 ? argv[1] : std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const double iso = argc > 2 ? std::stod(argv[2]) : 35.0;
    const Volume v = fill_cavities(read_volume(path), iso, Inside::greater);
    const Field f(v, 3);   // (as homotex bake makes it)
    const LevelSet ls{f, iso};
    MarchingCubesOptions mo;
    mo.iso = iso;
    const Mesh m = filter_components(marching_cubes(v, mo), parse_keep("largest"));
    const Volume smooth = gaussian_smooth(v, 16);
    const Field sf(smooth);
    AtlasOptions ao;
    ao.texel_size = 12.0 / 64;
    const Atlas atlas = build_atlas(m, ao, path);
    const Image pattern = prefilter_pattern(models::skin(512), ao.texel_size / 12 * 511, 2.5);   // as bake_surface
    TexelBakeOptions to;
    to.map.box = surface_box(ls, path).box;
    to.map.density = 1.0 / 12;
    to.mapping_field = &sf;
    to.scale_every = 0;   // the texels alone
    std::printf("%s: %zu triangles, %zu charts, pages", path.c_str(), m.triangle_count(), atlas.charts.size());
    for (const auto& [w, h] : atlas.pages) std::printf(" %dx%d", w, h);
    std::printf("\n");
    for (const int threads : {1, tbb::info::default_concurrency()}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        // The best of three runs: the first touch of the pages and the machine's other work only slow a run down.
        double s = 1e300;
        TexelBakeResult r;
        for (int run = 0; run < 3; ++run) {
            const auto t0 = std::chrono::steady_clock::now();
            r = bake_texels(m, atlas, ls, pattern, to);
            s = std::min(s, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        const double n = double(r.inside_texels + r.gutter_texels);
        std::printf("%d thread%s: %.0f texels in %.2f s: %.2f M texels/s (%.2f M per thread)\n", threads, threads > 1 ? "s" : "", n, s, n / s * 1e-6,
                    n / s * 1e-6 / threads);
    }
}
