// Images that cross stages (patterns in, atlases out), and their I/O: PNG and JPEG through lean
// libraries (core/png.h, core/jpeg.h), every other format through OpenImageIO, loaded only when
// such a file is read or written (core/image_oiio.h says why).
#pragma once

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace homotex {

enum class PixelDepth { u8, u16, f32 };

// Float pixels, channels interleaved, row 0 at the top (as image files store them):
// pixels[(y * width + x) * channels + c]. Values nominally in [0,1]; with alpha (2 or 4 channels)
// the colour is straight, not premultiplied by alpha, as PNG stores it.
struct Image {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;

    float* at(int x, int y) { return &pixels[(std::size_t(y) * width + x) * channels]; }
    const float* at(int x, int y) const { return &pixels[(std::size_t(y) * width + x) * channels]; }
};

// The sRGB transfer functions (IEC 61966-2-1), on [0, 1]: the 8-bit pages are sRGB, which
// viewers decode to linear light before they filter.
inline double srgb_to_linear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
inline double linear_to_srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

// The most pixels an image may have to be read (2^28: 16384 x 16384; as float RGBA, 4 GiB).
constexpr std::size_t max_image_pixels = std::size_t(1) << 28;

// The checks on an image's header before any pixel is allocated: at most max_pixels pixels, and
// the memory its decode takes (channels samples a pixel, each stored_bytes as decoded plus a
// float) no more than is available (core/memory.h). Throws InputError naming `source`.
void check_image_size(const std::string& source, std::size_t width, std::size_t height, int channels, int stored_bytes, std::size_t max_pixels);

// Reads PNG and JPEG (told by their signatures, whatever the name) and any other format
// OpenImageIO reads (TIFF, EXR, HDR, ...; 8-bit, 16-bit or float) into float [0,1] (integer
// formats) or as stored (float formats); at most 4 channels are kept. stored_depth, if given,
// receives the file's depth (u8 for 8-bit or less, u16 for other integer formats, f32 for float
// ones). Throws InputError "PATH: problem".
Image read_image(const std::string& path, PixelDepth* stored_depth = nullptr);

// The PNG or JPEG in bytes[0, size) (an image inside a glTF file, say), as read_image reads it;
// any other format is refused. `source` names it in errors; a larger image than max_pixels is
// refused before its pixels are allocated.
Image decode_image(const unsigned char* bytes, std::size_t size, const std::string& source, std::size_t max_pixels = max_image_pixels);

// Writes by extension (.png, .jpg / .jpeg, .tif, .exr, ...) at the given depth (clamped to what
// the format supports: PNG 8 or 16 bits, JPEG 8), through a temporary file renamed on success.
// png_level: zlib level 0-9 for PNG (-1: 6); every PNG row takes the Sub filter (core/png.h).
void write_image(const std::string& path, const Image& img, PixelDepth depth = PixelDepth::u8, int png_level = -1);

}   // namespace homotex
