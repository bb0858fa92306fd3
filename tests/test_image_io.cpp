// Image I/O (core/image.h): PNG through libspng and our encoder, JPEG through libjpeg-turbo, both
// compared with OpenImageIO's readers (libpng, libjpeg) on every kind of file; the other formats
// through the OpenImageIO module, loaded only when one is read.
#include "core/error.h"
#include "core/image.h"
#include "core/image_oiio.h"
#include "core/jpeg.h"
#include "core/png.h"
#include "models/patterns.h"
#include "models/volumes.h"
#include "test_util.h"

#include <catch2/catch.hpp>
#include <oneapi/tbb/global_control.h>
#include <spng.h>
#include <zlib.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

using namespace homotex;

namespace {
void save(const std::string& path, const std::vector<unsigned char>& bytes)
{
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// A PNG of the given colour type and bit depth written by libspng's encoder, its samples (in the
// file's own format) from a fixed generator; a palette of `palette` entries and a tRNS chunk
// when asked; Adam7-interlaced when asked.
std::vector<unsigned char> spng_file(int colour_type, int bits, bool trns, bool interlace, int w = 37, int h = 23)
{
    std::unique_ptr<spng_ctx, void (*)(spng_ctx*)> ctx(spng_ctx_new(SPNG_CTX_ENCODER), spng_ctx_free);
    spng_set_option(ctx.get(), SPNG_ENCODE_TO_BUFFER, 1);
    spng_ihdr ihdr{};
    ihdr.width = std::uint32_t(w);
    ihdr.height = std::uint32_t(h);
    ihdr.bit_depth = std::uint8_t(bits);
    ihdr.color_type = std::uint8_t(colour_type);
    ihdr.interlace_method = interlace ? 1 : 0;
    REQUIRE(spng_set_ihdr(ctx.get(), &ihdr) == 0);
    const int samples = colour_type == 0 || colour_type == 3 ? 1 : colour_type == 4 ? 2 : colour_type == 2 ? 3 : 4;
    models::SplitMix64 rng{std::uint64_t(colour_type * 100 + bits)};
    const int levels = colour_type == 3 ? std::min(1 << bits, 200) : 1 << bits;
    if (colour_type == 3) {
        spng_plte plte{};
        plte.n_entries = std::uint32_t(levels);
        for (int i = 0; i < levels; ++i)
            plte.entries[i] = {std::uint8_t(rng.uniform() * 256), std::uint8_t(rng.uniform() * 256), std::uint8_t(rng.uniform() * 256), 0};
        REQUIRE(spng_set_plte(ctx.get(), &plte) == 0);
    }
    if (trns) {
        spng_trns t{};
        if (colour_type == 0) t.gray = std::uint16_t(levels / 3);
        if (colour_type == 2) t.red = t.green = t.blue = std::uint16_t(levels / 3);
        if (colour_type == 3) {
            t.n_type3_entries = std::uint32_t(levels / 2);
            for (std::uint32_t i = 0; i < t.n_type3_entries; ++i) t.type3_alpha[i] = std::uint8_t(rng.uniform() * 256);
        }
        REQUIRE(spng_set_trns(ctx.get(), &t) == 0);
    }
    const std::size_t row_bits = std::size_t(w) * std::size_t(samples) * std::size_t(bits);
    const std::size_t stride = (row_bits + 7) / 8;
    std::vector<unsigned char> raw(stride * std::size_t(h), 0);
    for (int y = 0; y < h; ++y)
        for (std::size_t s = 0; s < std::size_t(w) * std::size_t(samples); ++s) {
            // Every level appears (and the tRNS key), then noise.
            const std::uint32_t v = (y * w * samples + int(s)) < levels ? std::uint32_t(y * w * samples + int(s)) : std::uint32_t(rng.uniform() * levels);
            unsigned char* row = raw.data() + std::size_t(y) * stride;
            if (bits == 16) {
                row[2 * s] = std::uint8_t(v >> 8);
                row[2 * s + 1] = std::uint8_t(v);
            } else if (bits == 8) {
                row[s] = std::uint8_t(v);
            } else {
                const std::size_t bit = s * std::size_t(bits);
                row[bit / 8] |= std::uint8_t(v << (8 - bits - bit % 8));
            }
        }
    REQUIRE(spng_encode_image(ctx.get(), raw.data(), raw.size(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE) == 0);
    std::size_t n = 0;
    int rc = 0;
    unsigned char* out = static_cast<unsigned char*>(spng_get_png_buffer(ctx.get(), &n, &rc));
    REQUIRE(rc == 0);
    std::vector<unsigned char> bytes(out, out + n);
    std::free(out);
    return bytes;
}

bool oiio_loaded() { return test::library_loaded("libOpenImageIO.so"); }
}   // namespace

TEST_CASE("PNG: libspng reads every colour type and bit depth as OpenImageIO (libpng) does", "[io]")
{
    test::TempDir dir("png_kinds");
    const struct {
        int type, bits;
        bool trns, interlace;
        int channels;
    } kinds[] = {{0, 1, false, false, 1}, {0, 2, false, false, 1}, {0, 4, false, false, 1},  {0, 8, false, false, 1}, {0, 16, false, false, 1},
                 {0, 8, true, false, 2},  {4, 8, false, false, 2}, {4, 16, false, false, 2}, {2, 8, false, false, 3}, {2, 16, false, false, 3},
                 {2, 8, true, false, 4},  {3, 1, false, false, 3}, {3, 2, false, false, 3},  {3, 4, false, false, 3}, {3, 8, false, false, 3},
                 {3, 8, true, false, 4},  {6, 8, false, false, 4}, {6, 16, false, false, 4}, {2, 8, false, true, 3},  {6, 16, false, true, 4}};
    for (const auto& k : kinds) {
        std::ostringstream name_s;   // (not "t" + std::to_string(...): GCC 12 warns falsely, -Wrestrict)
        name_s << "t" << k.type << "_" << k.bits << (k.trns ? "_trns" : "") << (k.interlace ? "_adam7" : "") << ".png";
        const std::string name = name_s.str();
        INFO(name);
        save(dir.file(name), spng_file(k.type, k.bits, k.trns, k.interlace));
        PixelDepth mine_depth = PixelDepth::f32, their_depth = PixelDepth::f32;
        const Image mine = read_image(dir.file(name), &mine_depth);
        const Image theirs = oiio_read_image(dir.file(name), &their_depth);
        CHECK(mine.channels == k.channels);
        CHECK(theirs.channels == k.channels);
        CHECK(mine_depth == (k.bits == 16 ? PixelDepth::u16 : PixelDepth::u8));
        CHECK(mine_depth == their_depth);
        REQUIRE((mine.width == 37 && mine.height == 23));
        CHECK(mine.pixels == theirs.pixels);
    }
}

TEST_CASE("encode_png: 8 and 16 bits, 1 to 4 channels, read back by OpenImageIO as the rounded levels, the same bytes at 1 and 2 threads", "[io]")
{
    test::TempDir dir("png_encode");
    for (const int bits : {8, 16})
        for (int channels = 1; channels <= 4; ++channels) {
            INFO(bits << " bits, " << channels << " channels");
            // 301 x 203: bands of 64 rows and a short last one; values on and between the levels'
            // rounding boundaries, out of range too, and noise (what Sub filters badly).
            Image img;
            img.width = 301;
            img.height = 203;
            img.channels = channels;
            img.pixels.resize(std::size_t(img.width) * img.height * channels);
            const double top = bits == 8 ? 255 : 65535;
            models::SplitMix64 rng{std::uint64_t(channels + bits)};
            for (std::size_t i = 0; i < img.pixels.size(); ++i) {
                const double u = rng.uniform();
                img.pixels[i] = i % 3 == 0 ? float((std::floor(u * (top + 1)) + 0.5) / top) : i % 7 == 0 ? float(2.5 * u - 0.75) : float(u);
            }
            std::vector<unsigned char> one, two;
            {
                tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
                one = encode_png(img, 1, 64, bits);
            }
            {
                tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
                two = encode_png(img, 1, 64, bits);
            }
            CHECK(one == two);
            const std::string file = dir.file("mine" + std::to_string(bits) + "_" + std::to_string(channels) + ".png");
            save(file, one);
            PixelDepth depth = PixelDepth::f32;
            const Image back = oiio_read_image(file, &depth);
            CHECK(depth == (bits == 8 ? PixelDepth::u8 : PixelDepth::u16));
            REQUIRE((back.width == 301 && back.height == 203 && back.channels == channels));
            long off = 0;
            for (std::size_t i = 0; i < img.pixels.size(); ++i)
                off += std::lround(back.pixels[i] * float(top)) !=
                    std::lround(std::clamp(img.pixels[i], 0.f, 1.f) * float(top));   // in float, as encode_png rounds
            CHECK(off == 0);
        }
}

TEST_CASE("JPEG: libjpeg-turbo reads grey and colour files as OpenImageIO (libjpeg) does", "[io]")
{
    test::TempDir dir("jpeg");
    Image colour = models::skin(96);
    Image grey{colour.width, colour.height, 1, {}};
    for (std::size_t i = 0; i < std::size_t(grey.width) * std::size_t(grey.height); ++i) grey.pixels.push_back(colour.pixels[3 * i + 1]);
    for (const Image* img : {&grey, &colour}) {
        INFO(img->channels << " channels");
        const std::string file = dir.file(img->channels == 1 ? "grey.jpg" : "colour.jpg");
        save(file, encode_jpeg(*img, 90));
        PixelDepth d = PixelDepth::f32;
        const Image mine = read_image(file, &d), theirs = oiio_read_image(file);
        CHECK(d == PixelDepth::u8);
        CHECK(mine.channels == img->channels);
        CHECK(theirs.channels == img->channels);
        CHECK(mine.pixels == theirs.pixels);
        double sum = 0;   // and near what was written (lossy: a few levels on average)
        for (std::size_t i = 0; i < mine.pixels.size(); ++i) sum += std::abs(mine.pixels[i] - img->pixels[i]);
        CHECK(sum / double(mine.pixels.size()) < 0.02);
    }
}

TEST_CASE("bad PNG and JPEG files: one line naming the file, no allocation from a header's sizes", "[io]")
{
    test::TempDir dir("bad_png");
    const std::vector<unsigned char> good = encode_png(models::skin(64), 6);
    auto refuses = [&](const std::string& name, std::vector<unsigned char> bytes, const std::string& says) {
        save(dir.file(name), bytes);
        INFO(name);
        CHECK_THROWS_WITH(read_image(dir.file(name)), Catch::StartsWith(dir.file(name) + says));
        try {
            read_image(dir.file(name));
        } catch (const InputError& e) {
            CHECK(std::string(e.what()).find('\n') == std::string::npos);
        }
    };
    std::vector<unsigned char> crc = good;
    crc[good.size() / 2] ^= 0x40;   // inside the data: its chunk's CRC fails
    refuses("crc.png", crc, ": cannot read image: PNG: ");
    refuses("cut.png", {good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2)}, ": cannot read image: PNG: ");
    // An IHDR claiming side x side pixels (its CRC made right): refused before decoding, by the
    // pixel limit, or (the limit lifted) by the memory its decode would take.
    auto claiming = [&](std::uint32_t side) {
        std::vector<unsigned char> huge = good;
        for (int k = 0; k < 2; ++k)
            for (int b = 0; b < 4; ++b) huge[std::size_t(16 + 4 * k + b)] = std::uint8_t(side >> (24 - 8 * b));
        const std::uint32_t c = std::uint32_t(crc32(0, huge.data() + 12, 17));
        for (int b = 0; b < 4; ++b) huge[std::size_t(29 + b)] = std::uint8_t(c >> (24 - 8 * b));
        return huge;
    };
    refuses("huge.png", claiming(20000), ": image of 20000 x 20000 pixels, more than the 268435456 homotex reads");
    CHECK_THROWS_WITH(decode_image(good.data(), good.size(), "image 1", 4000), "image 1: image of 64 x 64 pixels, more than the 4000 homotex reads");
    const std::vector<unsigned char> vast = claiming(std::uint32_t(1) << 24);   // 2.8e14 pixels, decoded as RGBA8 and kept as float: 5.6 PB
    CHECK_THROWS_WITH(decode_image(vast.data(), vast.size(), "image 2", std::size_t(-1)),
                      Catch::StartsWith("image 2: needs 5.6 PB for the image's pixels, ") && Catch::EndsWith(" available"));
    const std::vector<unsigned char> jpeg = encode_jpeg(models::skin(64));
    refuses("cut.jpg", {jpeg.begin(), jpeg.begin() + 200}, ": cannot read image: JPEG: ");
    // Cut after its header: libjpeg would fill the rest in grey with a warning.
    refuses("half.jpg", {jpeg.begin(), jpeg.begin() + std::ptrdiff_t(jpeg.size() / 2)}, ": cannot read image: JPEG: truncated (Premature end of JPEG file)");
    CHECK_THROWS_WITH(decode_image(good.data() + 1, good.size() - 1, "image 3"), "image 3: cannot read image: neither PNG nor JPEG");
}

namespace {
// A TGA header (uncompressed RGBA, 8 bits a channel, top-left origin) claiming w x h pixels,
// followed by one row of them.
std::string tga_claiming(const test::TempDir& dir, const std::string& name, std::uint16_t w, std::uint16_t h)
{
    std::vector<unsigned char> b(18 + 4 * std::size_t(w), 0x80);
    std::fill(b.begin(), b.begin() + 18, 0);
    b[2] = 2;
    b[12] = std::uint8_t(w & 0xff), b[13] = std::uint8_t(w >> 8), b[14] = std::uint8_t(h & 0xff), b[15] = std::uint8_t(h >> 8);
    b[16] = 32, b[17] = 0x28;
    save(dir.file(name), b);
    return dir.file(name);
}
}   // namespace

TEST_CASE("an image read through OpenImageIO: its header's size checked against the pixel limit before any pixel is allocated", "[io]")
{
    test::TempDir dir("oiio_huge");
    CHECK(read_image(tga_claiming(dir, "small.tga", 8, 1)).width == 8);
    const std::string vast = tga_claiming(dir, "vast.tga", 65535, 65535);
    CHECK_THROWS_WITH(read_image(vast), vast + ": image of 65535 x 65535 pixels, more than the 268435456 homotex reads");
}

TEST_CASE("an image read through OpenImageIO: its header's size checked against the memory before any pixel is allocated", "[io][ulimit]")
{
    // Within the pixel limit, past the memory of a process held to 2 GB of address space:
    // 16,000^2 RGBA8 pixels kept as float need 5.1 GB.
    test::TempDir dir("oiio_big");
    const std::string big = tga_claiming(dir, "big.tga", 16000, 16000), err = dir.file("err.txt");
    const std::string cmd = "ulimit -v 2000000; '" + std::string(HOMOTEX_EXE) + "' pattern check '" + big + "' 2>'" + err + "' >/dev/null";
    const int status = std::system(("/bin/sh -c \"" + cmd + "\"").c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
    std::ifstream in(err);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    CHECK_THAT(text, Catch::StartsWith("homotex: " + big + ": needs 5.1 GB for the image's pixels, ") && Catch::EndsWith(" available\n"));
}

TEST_CASE("OpenImageIO: not loaded by PNG and JPEG or by the executable, loaded for TIFF", "[io]")
{
    // The executable does not link it (its start-up does not pay for its 260 libraries).
    CHECK(test::homotex_libraries().find("OpenImageIO") == std::string::npos);
    // In this process: a PNG and a JPEG leave it unloaded (unless an earlier test case in this
    // process loaded it), a TIFF loads it and reads.
    test::TempDir dir("oiio_module");
    const Image r = models::ramp(17);
    const bool before = oiio_loaded();
    write_image(dir.file("r.png"), r);
    write_image(dir.file("r.jpg"), r);
    read_image(dir.file("r.png"));
    read_image(dir.file("r.jpg"));
    CHECK(oiio_loaded() == before);
    write_image(dir.file("r.tif"), r, PixelDepth::u16);
    const Image t = read_image(dir.file("r.tif"));
    CHECK(oiio_loaded());
    CHECK(t.width == 17);
    CHECK(dir.count() == 3);
}
