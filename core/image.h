// Images that cross stages (patterns in, atlases out), and their I/O through OpenImageIO.
#pragma once

#include <string>
#include <vector>

namespace homotex {

enum class PixelDepth { u8, u16, f32 };

// Float pixels, channels interleaved, row 0 at the top (as image files store them):
// pixels[(y * width + x) * channels + c]. Values nominally in [0,1].
struct Image {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;

    float* at(int x, int y) { return &pixels[(std::size_t(y) * width + x) * channels]; }
    const float* at(int x, int y) const { return &pixels[(std::size_t(y) * width + x) * channels]; }
};


// Reads any format OpenImageIO reads (PNG, JPEG, TIFF, EXR, ...; 8-bit, 16-bit or float) into
// float [0,1] (integer formats) or as stored (float formats); at most 4 channels are kept.
// stored_depth, if given, receives the file's depth (u8 for 8-bit or less, u16 for other integer
// formats, f32 for float ones). Throws InputError "PATH: problem".
Image read_image(const std::string& path, PixelDepth* stored_depth = nullptr);

// Writes by extension (.png, .jpg, .tif, .exr, ...) at the given depth (clamped to what the format
// supports), through a temporary file renamed on success. png_level: zlib level 0-9 for PNG
// (-1: OpenImageIO's default, 6, and libpng's adaptive filters; given: that level and the Sub filter on every row).
void write_image(const std::string& path, const Image& img, PixelDepth depth = PixelDepth::u8, int png_level = -1);

}  // namespace homotex
