#include "core/png.h"

#include "core/error.h"

#include <oneapi/tbb/parallel_for.h>
#include <spng.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>

namespace homotex {

namespace {
void put32(std::vector<unsigned char>& out, std::uint32_t v)
{
    for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(v >> s));
}

// A chunk: length, type, data, CRC-32 of type and data.
void put_chunk(std::vector<unsigned char>& out, const char type[4], const unsigned char* data, std::size_t n)
{
    HOMOTEX_CHECK(n < (std::size_t(1) << 31), "PNG chunk of " + std::to_string(n) + " bytes");
    put32(out, std::uint32_t(n));
    const std::size_t at = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), data, data + n);
    put32(out, std::uint32_t(crc32_z(0, out.data() + at, n + 4)));
}

struct Band {
    std::vector<unsigned char> deflated;
    uLong adler = 1;   // of the band's filtered rows alone
    std::size_t raw = 0;
};
}   // namespace

namespace {
struct SpngFree {
    void operator()(spng_ctx* c) const { spng_ctx_free(c); }
};
}   // namespace

Image decode_png(const unsigned char* bytes, std::size_t size, const std::string& source, PixelDepth* stored_depth, std::size_t max_pixels)
{
    // Phases: the header (sizes checked before any pixel is allocated), the channels the file
    // stores, the decode to 8- or 16-bit RGBA, the channels kept as floats.
    std::unique_ptr<spng_ctx, SpngFree> ctx(spng_ctx_new(0));
    if (!ctx) throw std::bad_alloc();
    auto fail = [&](int rc) { return InputError(source, std::string("cannot read image: PNG: ") + spng_strerror(rc)); };
    const std::uint32_t side_most = std::uint32_t(1) << 24;   // spng's own limit is 2^31 - 1
    spng_set_image_limits(ctx.get(), side_most, side_most);
    spng_set_chunk_limits(ctx.get(), std::size_t(64) << 20, std::size_t(256) << 20);   // text and ancillary chunks
    if (const int rc = spng_set_png_buffer(ctx.get(), bytes, size)) throw fail(rc);
    spng_ihdr ihdr{};
    if (const int rc = spng_get_ihdr(ctx.get(), &ihdr)) throw fail(rc);
    const std::size_t pixels = std::size_t(ihdr.width) * std::size_t(ihdr.height);
    check_image_size(source, ihdr.width, ihdr.height, 4, ihdr.bit_depth == 16 ? 2 : 1, max_pixels);   // (decoded as RGBA, kept as float)

    spng_trns trns{};
    const bool has_trns = spng_get_trns(ctx.get(), &trns) == 0;
    int channels = 0;
    switch (ihdr.color_type) {
    case SPNG_COLOR_TYPE_GRAYSCALE: channels = has_trns ? 2 : 1; break;
    case SPNG_COLOR_TYPE_GRAYSCALE_ALPHA: channels = 2; break;
    case SPNG_COLOR_TYPE_TRUECOLOR:
    case SPNG_COLOR_TYPE_INDEXED: channels = has_trns ? 4 : 3; break;
    case SPNG_COLOR_TYPE_TRUECOLOR_ALPHA: channels = 4; break;
    default: throw InputError(source, "cannot read image: PNG: colour type " + std::to_string(int(ihdr.color_type)));
    }
    const bool wide = ihdr.bit_depth == 16;

    const int fmt = wide ? SPNG_FMT_RGBA16 : SPNG_FMT_RGBA8;
    std::size_t len = 0;
    if (const int rc = spng_decoded_image_size(ctx.get(), fmt, &len)) throw fail(rc);
    std::vector<unsigned char> rgba(len);
    if (const int rc = spng_decode_image(ctx.get(), rgba.data(), len, fmt, SPNG_DECODE_TRNS)) throw fail(rc);

    Image img;
    img.width = int(ihdr.width);
    img.height = int(ihdr.height);
    img.channels = channels;
    img.pixels.resize(pixels * std::size_t(channels));
    // Which of R, G, B, A each kept channel is: grey is R (= G = B), its alpha A.
    const int from[4] = {0, channels == 2 ? 3 : 1, 2, 3};
    auto keep = [&](const auto* src, float unit) {   // samples of 8 or 16 bits, host order (spng's contract)
        tbb::parallel_for(std::size_t(0), std::size_t(ihdr.height), [&](std::size_t y) {
            for (std::size_t i = y * ihdr.width; i < (y + 1) * ihdr.width; ++i)
                for (int c = 0; c < channels; ++c) img.pixels[i * std::size_t(channels) + std::size_t(c)] = float(src[4 * i + std::size_t(from[c])]) * unit;
        });
    };
    if (wide)
        keep(reinterpret_cast<const std::uint16_t*>(rgba.data()), 1.f / 65535.f);
    else
        keep(rgba.data(), 1.f / 255.f);
    if (stored_depth) *stored_depth = wide ? PixelDepth::u16 : PixelDepth::u8;
    return img;
}

std::vector<unsigned char> encode_png(const Image& img, int level, int band_rows, int bits)
{
    HOMOTEX_CHECK(img.width > 0 && img.height > 0 && img.channels >= 1 && img.channels <= 4, "encode_png: empty image or channels");
    HOMOTEX_CHECK(band_rows > 0 && level >= 0 && level <= 9 && (bits == 8 || bits == 16), "encode_png: band_rows / level / bits");
    const int w = img.width, h = img.height, c = img.channels;
    const std::size_t bpp = std::size_t(c) * std::size_t(bits / 8);   // bytes a pixel
    const std::size_t stride = std::size_t(w) * bpp + 1;   // the filter byte, then the samples
    const int bands = (h + band_rows - 1) / band_rows;
    std::vector<Band> out(static_cast<std::size_t>(bands));
    tbb::parallel_for(0, bands, [&](int b) {
        const int y0 = b * band_rows, y1 = std::min(h, y0 + band_rows);
        // Quantized (16-bit samples big-endian) and filtered: Sub, each byte minus the one a pixel
        // to its left (mod 256).
        std::vector<unsigned char> raw(stride * std::size_t(y1 - y0));
        std::vector<unsigned char> row(std::size_t(w) * bpp);
        const std::size_t samples = std::size_t(w) * std::size_t(c);
        for (int y = y0; y < y1; ++y) {
            const float* src = img.pixels.data() + std::size_t(y) * samples;
            if (bits == 8) {
                for (std::size_t i = 0; i < samples; ++i) row[i] = static_cast<unsigned char>(std::lround(std::clamp(src[i], 0.f, 1.f) * 255.f));
            } else {
                for (std::size_t i = 0; i < samples; ++i) {
                    const long v = std::lround(std::clamp(src[i], 0.f, 1.f) * 65535.f);
                    row[2 * i] = static_cast<unsigned char>(v >> 8);
                    row[2 * i + 1] = static_cast<unsigned char>(v & 0xff);
                }
            }
            unsigned char* dst = raw.data() + stride * std::size_t(y - y0);
            dst[0] = 1;
            for (std::size_t i = 0; i < row.size(); ++i) dst[1 + i] = static_cast<unsigned char>(row[i] - (i >= bpp ? row[i - bpp] : 0));
        }
        Band& band = out[std::size_t(b)];
        band.raw = raw.size();
        band.adler = adler32_z(1, raw.data(), raw.size());
        z_stream z{};
        HOMOTEX_CHECK(deflateInit2(&z, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) == Z_OK, "encode_png: deflateInit2");
        band.deflated.resize(deflateBound(&z, uLong(raw.size())) + 16);
        z.next_in = raw.data();
        z.avail_in = uInt(raw.size());
        z.next_out = band.deflated.data();
        z.avail_out = uInt(band.deflated.size());
        const bool last = b == bands - 1;
        const int rc = deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH);
        HOMOTEX_CHECK(last ? rc == Z_STREAM_END : (rc == Z_OK && z.avail_in == 0), "encode_png: deflate " + std::to_string(rc));
        band.deflated.resize(band.deflated.size() - z.avail_out);
        deflateEnd(&z);
    });

    std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    std::array<unsigned char, 13> ihdr{};
    for (int k = 0; k < 4; ++k)
        ihdr[std::size_t(k)] = static_cast<unsigned char>(std::uint32_t(w) >> (24 - 8 * k)),
        ihdr[std::size_t(4 + k)] = static_cast<unsigned char>(std::uint32_t(h) >> (24 - 8 * k));
    static constexpr unsigned char colour_type[5] = {0, 0, 4, 2, 6};   // by channel count
    ihdr[8] = static_cast<unsigned char>(bits);   // bits per sample
    ihdr[9] = colour_type[c];
    ihdr[10] = ihdr[11] = ihdr[12] = 0;   // deflate, adaptive filtering (method 0), no interlace
    put_chunk(png, "IHDR", ihdr.data(), ihdr.size());
    // The zlib stream: a header (deflate, 32K window, the fastest level's flag), the bands' blocks,
    // the Adler-32 of all the filtered rows.
    uLong adler = 1;
    for (const Band& b : out) adler = adler32_combine(adler, b.adler, z_off_t(b.raw));
    for (int b = 0; b < bands; ++b) {
        std::vector<unsigned char> data;
        if (b == 0) data = {0x78, 0x01};
        data.insert(data.end(), out[std::size_t(b)].deflated.begin(), out[std::size_t(b)].deflated.end());
        if (b == bands - 1) put32(data, std::uint32_t(adler));
        put_chunk(png, "IDAT", data.data(), data.size());
    }
    put_chunk(png, "IEND", nullptr, 0);
    return png;
}

}   // namespace homotex
