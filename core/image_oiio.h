// The OpenImageIO module's interface: the formats other than PNG and JPEG (TIFF, EXR, HDR, TGA,
// BMP, WebP, ...) are read and written by libhomotex_oiio.so, which core/image.cpp loads with
// dlopen the first time such a file is read or written. Debian's OpenImageIO pulls in 260 shared
// libraries (GDAL, OpenCV, ffmpeg, HDF5 ...): linked into homotex they cost every command 0.4 s
// of start-up; loaded on demand, only the commands that need them.
#pragma once

#include "core/image.h"

#include <cstddef>
#include <functional>
#include <string>

namespace homotex {

// Called by the module's reader with the header's size (width, height, channels as stored, bytes
// a stored channel) before any pixel is allocated; it throws to refuse the image
// (check_image_size: the pixel limit and the memory).
using ImageAdmit = std::function<void(std::size_t width, std::size_t height, int channels, int stored_bytes)>;

// What the module exports under the C name "homotex_oiio_api". `abi` is the size of Image, of
// std::string and of ImageAdmit as the module was built, checked by the loader. Both functions return false and set
// *error to the problem, ready to follow "PATH: " (OpenImageIO's first line behind "cannot read
// image: " or "cannot write image: "). Colour is straight (not premultiplied) both ways.
struct OiioModule {
    std::size_t abi;
    bool (*read)(const char* path, const ImageAdmit* admit, Image* out, PixelDepth* stored_depth, std::string* error);
    // Writes `img` at `depth` into `file`, in the format named by `format_name`'s extension.
    bool (*write)(const char* format_name, const char* file, const Image* img, PixelDepth depth, std::string* error);
};

constexpr std::size_t oiio_module_abi = (sizeof(Image) * 1000 + sizeof(std::string)) * 1000 + sizeof(ImageAdmit);

// Reads and writes through the module (loading it on first use), as read_image / write_image do
// for the formats they give it. Throws InputError naming `path` on failure, including a module
// that cannot be loaded. Tests use these to compare the PNG and JPEG readers with OpenImageIO.
Image oiio_read_image(const std::string& path, PixelDepth* stored_depth = nullptr);
void oiio_write_image(const std::string& path, const Image& img, PixelDepth depth);

}   // namespace homotex
