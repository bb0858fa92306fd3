// JPEG through libjpeg-turbo's TurboJPEG API: what glTF's JPEG textures and JPEG patterns need,
// without OpenImageIO (core/image.h says why).
#pragma once

#include "core/image.h"

#include <cstddef>
#include <string>
#include <vector>

namespace homotex {

// The JPEG in bytes[0, size) as float pixels v * (1 / 255.f) (as OpenImageIO converts): grey files as 1 channel, colour ones as RGB
// (3 channels), decoded with the accurate integer DCT and smooth chroma upsampling (libjpeg's
// defaults). CMYK files are refused. Refuses (InputError naming `source`) a corrupt
// or truncated file and an image of more than max_pixels pixels or more than the memory available
// (check_image_size), before its pixels are allocated.
Image decode_jpeg(const unsigned char* bytes, std::size_t size, const std::string& source, std::size_t max_pixels = max_image_pixels);

// The image (1 or 3 channels; a 4th, alpha, is dropped, 2 become 1) as a baseline JPEG at
// `quality` (1-100), chroma subsampled 4:2:0, each sample round(clamp(v, 0, 1) * 255).
std::vector<unsigned char> encode_jpeg(const Image& img, int quality = 98);

}   // namespace homotex
