// docs/mapping.md §6: the sampling convention and the edge condition; image round trips and bad images
// (tests/test_image_io.cpp compares the readers with OpenImageIO).
#include "core/error.h"
#include "core/pattern.h"
#include "models/patterns.h"
#include "models/volumes.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace homotex;

namespace {
// A 3x2 image whose pixels are all different, row 0 at the top.
Image tiny()
{
    Image img{3,
              2,
              1,
              {0.0f, 0.1f, 0.2f,   // top row
               0.5f, 0.6f, 0.7f}};   // bottom row
    return img;
}
}   // namespace

TEST_CASE("sampling: px runs left to right, py bottom to top, corners hit pixel centres", "[pattern]")
{
    const Image img = tiny();
    CHECK(sample_pattern(img, 0, 0)[0] == Approx(0.5f));   // bottom-left
    CHECK(sample_pattern(img, 1, 0)[0] == Approx(0.7f));   // bottom-right
    CHECK(sample_pattern(img, 0, 1)[0] == Approx(0.0f));   // top-left
    CHECK(sample_pattern(img, 1, 1)[0] == Approx(0.2f));   // top-right
    CHECK(sample_pattern(img, 0.5, 0)[0] == Approx(0.6f));   // bottom edge, middle pixel
    CHECK(sample_pattern(img, 0.25, 0)[0] == Approx(0.55f));   // halfway between two bottom pixels
    CHECK(sample_pattern(img, 0, 0.5)[0] == Approx(0.25f));   // left edge, between rows
    CHECK(sample_pattern(img, 0.75, 0.5)[0] == Approx(0.4f));   // bilinear inside
    CHECK(sample_pattern(img, -1, 2)[0] == Approx(0.0f));   // clamped
    const Color c = sample_pattern(img, 0, 0);
    CHECK(c[1] == c[0]);
    CHECK(c[3] == 1.0f);   // grey images: r = g = b, alpha 1
}

TEST_CASE("the coordinate ramp returns (px, py) exactly", "[pattern]")
{
    const Image r = models::ramp(64);
    for (double px = 0; px <= 1; px += 0.0371)
        for (double py = 0; py <= 1; py += 0.0417) {
            const Color c = sample_pattern(r, px, py);
            CHECK(c[0] == Approx(px).margin(1e-6));
            CHECK(c[1] == Approx(py).margin(1e-6));
        }
}

TEST_CASE("edge mismatch: zero for the checker, measured for the ramp, removed by reconcile", "[pattern]")
{
    CHECK(edge_mismatch(models::checker(64)).max < 1e-9);
    const EdgeMismatch m = edge_mismatch(models::ramp(64));
    CHECK(m.max == Approx(1.0).margin(1e-6));   // bottom row is (h, 0), left column (0, h)
    CHECK(m.mean == Approx(1.0 / 3).margin(0.01));   // |h - 0| and |0 - h| on r, g; 0 on b

    // Random RGB image: reconcile brings the edges together and leaves the interior alone.
    models::SplitMix64 rng(3);
    Image img{40, 40, 3, std::vector<float>(40 * 40 * 3)};
    for (float& x : img.pixels) x = float(rng.uniform());
    CHECK(edge_mismatch(img).max > 0.5);
    const Image fixed = reconcile_edges(img, 4);
    CHECK(edge_mismatch(fixed).max < 1e-6);
    for (int y = 0; y < 36; ++y)
        for (int x = 4; x < 40; ++x)
            for (int c = 0; c < 3; ++c) CHECK(fixed.at(x, y)[c] == img.at(x, y)[c]);
    // Non-square images: the edges agree to the resampling between the two pixel grids.
    Image wide{60, 30, 3, std::vector<float>(60 * 30 * 3)};
    for (float& x : wide.pixels) x = float(rng.uniform());
    CHECK(edge_mismatch(reconcile_edges(wide)).max < edge_mismatch(wide).max * 0.8);
    // The skin pattern ships reconciled.
    CHECK(edge_mismatch(models::skin(128)).max < 1e-6);
}

TEST_CASE("image round trips: 8-bit PNG, 16-bit PNG and TIFF, float EXR, and JPEG", "[pattern][io]")
{
    test::TempDir dir("img");
    const Image r = models::ramp(33);
    write_image(dir.file("r8.png"), r, PixelDepth::u8);
    write_image(dir.file("r16.png"), r, PixelDepth::u16);
    write_image(dir.file("r16.tif"), r, PixelDepth::u16);
    write_image(dir.file("rf.exr"), r, PixelDepth::f32);
    write_image(dir.file("r.jpg"), r, PixelDepth::u8);
    const struct {
        const char* name;
        double tol;
        PixelDepth depth;
    } cases[] = {{"r8.png", 0.5 / 255 + 1e-6, PixelDepth::u8},
                 {"r16.png", 0.5 / 65535 + 1e-7, PixelDepth::u16},
                 {"r16.tif", 0.5 / 65535 + 1e-7, PixelDepth::u16},
                 {"rf.exr", 1e-3, PixelDepth::f32},   // EXR defaults to half
                 {"r.jpg", 0.05, PixelDepth::u8}};
    for (const auto& c : cases) {
        PixelDepth d;
        const Image back = read_image(dir.file(c.name), &d);
        CHECK(d == c.depth);
        REQUIRE(back.width == 33);
        REQUIRE(back.height == 33);
        double worst = 0;
        for (std::size_t i = 0; i < r.pixels.size(); ++i) worst = std::max(worst, double(std::abs(back.pixels[i] - r.pixels[i])));
        INFO(c.name);
        CHECK(worst <= c.tol);
    }
    // No temporary files are left beside the outputs.
    CHECK(dir.count() == 5);
}

TEST_CASE("bad images: one line naming the file", "[pattern][io]")
{
    test::TempDir dir("badimg");
    CHECK_THROWS_WITH(read_image(dir.file("missing.png")), dir.file("missing.png") + ": no such file");
    {
        std::ofstream f(dir.file("junk.png"), std::ios::binary);
        f << "this is not a PNG file at all";
    }
    CHECK_THROWS_WITH(read_image(dir.file("junk.png")), Catch::StartsWith(dir.file("junk.png") + ": cannot read image"));
    // A truncated PNG.
    write_image(dir.file("full.png"), models::skin(64), PixelDepth::u8);
    {
        std::ifstream in(dir.file("full.png"), std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream out(dir.file("cut.png"), std::ios::binary);
        out << bytes.substr(0, bytes.size() / 2);
    }
    CHECK_THROWS_WITH(read_image(dir.file("cut.png")), Catch::StartsWith(dir.file("cut.png") + ": cannot read image"));
    try {
        read_image(dir.file("cut.png"));
    } catch (const InputError& e) {
        CHECK(std::string(e.what()).find('\n') == std::string::npos);
    }
}

TEST_CASE("prefilter: a box of two texels keeps linear gradients and removes detail at the texel Nyquist frequency", "[pattern]")
{
    // 257 pixels, 4 per texel: 65 output pixels, one every 4 pixels. Vertical stripes 4 pixels
    // wide, their edges halfway between output pixels: a period of exactly 2 texels.
    Image stripes{257, 33, 1, {}};
    stripes.pixels.resize(std::size_t(257 * 33));
    for (int y = 0; y < 33; ++y)
        for (int x = 0; x < 257; ++x) stripes.at(x, y)[0] = float(((x + 2) / 4) % 2);
    const Image one = prefilter_pattern(stripes, 4, 1), two = prefilter_pattern(stripes, 4, 2);
    REQUIRE(one.width == 65);
    REQUIRE(two.width == 65);
    for (int i = 8; i < 56; ++i) {
        CHECK(std::abs(one.at(i + 1, 4)[0] - one.at(i, 4)[0]) > 0.7f);   // a one-texel box passes the stripes
        CHECK(two.at(i, 4)[0] == Approx(0.5f).margin(0.07));   // a two-texel box averages them out
    }
    // A linear ramp comes through unchanged away from the mirrored edges.
    const Image ramp = prefilter_pattern(models::ramp(257), 4, 2);
    for (int i = 2; i < ramp.width - 2; ++i)
        CHECK(sample_pattern(ramp, double(i) / (ramp.width - 1), 0.5)[0] == Approx(double(i) / (ramp.width - 1)).margin(1e-4));
}
