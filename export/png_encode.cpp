#include "export/png_encode.h"

#include "core/error.h"

#include <oneapi/tbb/parallel_for.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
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
}  // namespace

std::vector<unsigned char> encode_png(const Image& img, int level, int band_rows)
{
    HOMOTEX_CHECK(img.width > 0 && img.height > 0 && img.channels >= 1 && img.channels <= 4, "encode_png: empty image or channels");
    HOMOTEX_CHECK(band_rows > 0 && level >= 0 && level <= 9, "encode_png: band_rows / level");
    const int w = img.width, h = img.height, c = img.channels;
    const std::size_t stride = std::size_t(w) * std::size_t(c) + 1;   // the filter byte, then the samples
    const int bands = (h + band_rows - 1) / band_rows;
    std::vector<Band> out(static_cast<std::size_t>(bands));
    tbb::parallel_for(0, bands, [&](int b) {
        const int y0 = b * band_rows, y1 = std::min(h, y0 + band_rows);
        // Quantized and filtered: Sub, each byte minus the one a pixel to its left (mod 256).
        std::vector<unsigned char> raw(stride * std::size_t(y1 - y0));
        std::vector<unsigned char> row(std::size_t(w) * std::size_t(c));
        for (int y = y0; y < y1; ++y) {
            const float* src = img.pixels.data() + std::size_t(y) * std::size_t(w) * std::size_t(c);
            for (std::size_t i = 0; i < row.size(); ++i) row[i] = static_cast<unsigned char>(std::lround(std::clamp(src[i], 0.f, 1.f) * 255.f));
            unsigned char* dst = raw.data() + stride * std::size_t(y - y0);
            dst[0] = 1;
            for (std::size_t i = 0; i < row.size(); ++i) dst[1 + i] = static_cast<unsigned char>(row[i] - (i >= std::size_t(c) ? row[i - std::size_t(c)] : 0));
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
    for (int k = 0; k < 4; ++k) ihdr[std::size_t(k)] = static_cast<unsigned char>(std::uint32_t(w) >> (24 - 8 * k)), ihdr[std::size_t(4 + k)] = static_cast<unsigned char>(std::uint32_t(h) >> (24 - 8 * k));
    static constexpr unsigned char colour_type[5] = {0, 0, 4, 2, 6};   // by channel count
    ihdr[8] = 8;                     // bits per sample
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

}  // namespace homotex
