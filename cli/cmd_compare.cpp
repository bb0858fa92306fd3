// homotex compare A.png B.png [-o DIFF.png]: how far two renderings of one view differ, over the
// pixels both cover, silhouettes excluded.
#include "cli/commands.h"
#include "core/error.h"
#include "core/file_util.h"
#include "render/compare.h"

#include <cstdio>

namespace homotex::cli {

namespace {
struct CompareArgs {
    std::string a, b, out;
    int radius = default_silhouette_radius;
};
}   // namespace

void add_compare(CLI::App& app)
{
    auto a = std::make_shared<CompareArgs>();
    CLI::App* sub = app.add_subcommand("compare", "Compare two images of one view: mean, median, 95th percentile absolute difference (8-bit) and PSNR");
    sub->add_option("A", a->a, "First image (alpha 1 where covered)")->required();
    sub->add_option("B", a->b, "Second image")->required();
    sub->add_option("-o,--output", a->out, "Write the difference image here (grey: 4x the difference; blue: silhouette band; black: uncovered)");
    sub->add_option("--silhouette", a->radius, "Pixels next to an uncovered pixel within this radius are left out")->capture_default_str();
    sub->callback([a] {
        if (!a->out.empty()) check_output_folder(a->out);
        if (a->radius < 0 || a->radius > 64) throw InputError("--silhouette", "must be in 0 .. 64");
        const Image A = read_image(a->a), B = read_image(a->b);
        Image diff;
        const ImageDiff d = compare_images(A, B, a->out.empty() ? nullptr : &diff, a->radius, a->a + " vs " + a->b);
        std::printf("compared %ld pixels (%ld in the silhouette band, %ld not covered in both)\n", d.compared, d.excluded, d.uncovered);
        std::printf("absolute difference (8-bit, largest of R,G,B): mean %.3f, median %.3f, p95 %.3f, p99 %.3f, max %.0f; PSNR %.2f dB\n", d.mean, d.median,
                    d.p95, d.p99, d.max, d.psnr);
        if (!a->out.empty()) write_image(a->out, diff);
    });
}

}   // namespace homotex::cli
