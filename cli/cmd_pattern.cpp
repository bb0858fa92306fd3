// homotex pattern check IMG | pattern fix IMG -o OUT
#include "cli/commands.h"
#include "core/error.h"
#include "core/pattern.h"

#include <cstdio>

namespace homotex::cli {

namespace {
struct PatternArgs {
    std::string in, out;
    int band = 0;
    double tolerance = 1.0;   // 8-bit levels
};

void print_mismatch(const std::string& path, const Image& img, const EdgeMismatch& m)
{
    std::printf("%s: %dx%d, %d channel%s; bottom row vs left column (docs/mapping.md §6): max %.4f (%.1f/255), mean %.4f, p99 %.4f over %d points\n",
                path.c_str(), img.width, img.height, img.channels, img.channels > 1 ? "s" : "", m.max, m.max * 255, m.mean, m.p99, m.samples);
}
}   // namespace

void add_pattern(CLI::App& app)
{
    CLI::App* sub = app.add_subcommand("pattern", "Check or fix a pattern image's edge condition I(h,0) = I(0,h)");
    sub->require_subcommand(1);
    auto a = std::make_shared<PatternArgs>();

    CLI::App* check = sub->add_subcommand("check", "Measure how far the bottom row is from the left column; exit 3 when above --tolerance");
    check->add_option("image", a->in, "Pattern image")->required();
    check->add_option("--tolerance", a->tolerance, "Largest accepted difference, in 8-bit levels")->capture_default_str();
    check->callback([a] {
        const Image img = read_image(a->in);
        const EdgeMismatch m = edge_mismatch(img);
        print_mismatch(a->in, img, m);
        if (m.max * 255 > a->tolerance) {
            std::printf("%s: the box edges will show a seam; reconcile with: homotex pattern fix %s -o FIXED\n", a->in.c_str(), a->in.c_str());
            std::fflush(stdout);
            std::exit(3);
        }
        std::printf("%s: seamless on the box edges\n", a->in.c_str());
    });

    CLI::App* fix = sub->add_subcommand("fix", "Blend a narrow band along the bottom and left edges toward their mean");
    fix->add_option("image", a->in, "Pattern image")->required();
    fix->add_option("-o,--output", a->out, "Output image (same depth as the input)")->required();
    fix->add_option("--band", a->band, "Band width in pixels (0: 3% of the smaller side)")->capture_default_str();
    fix->callback([a] {
        if (a->band < 0) throw InputError("--band", "must be >= 0");
        PixelDepth depth;
        const Image img = read_image(a->in, &depth);
        const EdgeMismatch before = edge_mismatch(img);
        const Image out = reconcile_edges(img, a->band);
        write_image(a->out, out, depth);
        const EdgeMismatch after = edge_mismatch(read_image(a->out));
        std::printf("%s: edge mismatch max %.4f -> %.4f (%.1f/255 after writing)\n", a->out.c_str(), before.max, after.max, after.max * 255);
    });
}

}   // namespace homotex::cli
