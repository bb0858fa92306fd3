// The bake as `homotex bake` makes it at its defaults (bake_volume: the suggested iso, the outer
// surface, decimation to 200,000 triangles, the smoothing width chosen, the automatic texel, the
// seam solve), the skin pattern at 12 mm, at 1 thread and at all threads, the best of three runs
// of each stage: the stages' seconds and the texel rate. Not a test: numbers for README.md.
//
//   build/bench/bench_bake [VOLUME] [PATTERN_SIZE]     (default: ch2.nii.gz at 12 mm)
#include "bake/pipeline.h"
#include "core/volume_io.h"
#include "models/patterns.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

using namespace homotex;

int main(int argc, char** argv)
{
    const std::string path = argc > 1 ? argv[1] : std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const Volume input = read_volume(path);
    const Image pattern = models::skin(512);
    VolumeBakeOptions opt;
    opt.bake.pattern_size = argc > 2 ? std::stod(argv[2]) : 12.0;
    for (const int threads : {1, tbb::info::default_concurrency()}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        // The best of three runs per stage: the first touch of the pages and the machine's other work only slow a run down.
        std::map<std::string, double> best;
        VolumeBake vb;
        for (int run = 0; run < 3; ++run) {
            vb = bake_volume(input, pattern, opt, path);
            for (const auto& [stage, s] : vb.seconds) best[stage] = run ? std::min(best[stage], s) : s;
        }
        if (threads == 1)
            std::printf("%s: iso %g, %zu triangles, %zu charts, %zu page(s), texel %.4g\n", path.c_str(), vb.iso, vb.mesh.triangle_count(),
                        vb.bake.atlas.charts.size(), vb.bake.atlas.pages.size(), vb.bake.stats.texel_size);
        const double n = double(vb.bake.texels.inside_texels + vb.bake.texels.gutter_texels);
        std::printf("%d thread%s:", threads, threads > 1 ? "s" : "");
        for (const auto& [stage, s] : best) std::printf(" %s %.2f", stage.c_str(), s);
        std::printf(" s; texels %.0f at %.2f M/s (%.2f M per thread)\n", n, n / best["bake"] * 1e-6, n / best["bake"] * 1e-6 / threads);
    }
}
