// PNG through libspng (decoding) and a parallel encoder of our own (the rows Sub-filtered and
// deflated by zlib in bands of rows on all threads, one zlib stream whose bands do not refer back
// across their borders). PNG is the format of patterns, baked pages and renders: it never goes
// through OpenImageIO (core/image.h says why).
#pragma once

#include "core/image.h"

#include <cstddef>
#include <string>
#include <vector>

namespace homotex {

// The PNG in bytes[0, size) as float pixels in [0,1]: v * (1 / 255.f) (8-bit samples and palettes;
// 1-, 2- and 4-bit grey scaled to 8 bits) or v * (1 / 65535.f) (16-bit), the floats OpenImageIO gives. Channels as stored: grey 1, grey + alpha
// 2, RGB and palettes 3, RGBA 4; a tRNS chunk adds the alpha channel. Colour is straight (not
// premultiplied by alpha), gamma and colour chunks are not applied. stored_depth receives u8 or u16.
// Refuses (InputError naming `source`) a truncated or corrupt file (CRC, zlib, sizes) and an image
// of more than max_pixels pixels or more than the memory available (check_image_size), before
// its pixels are allocated.
Image decode_png(const unsigned char* bytes, std::size_t size, const std::string& source, PixelDepth* stored_depth = nullptr,
                 std::size_t max_pixels = max_image_pixels);

// The image as a PNG of 8 or 16 bits a sample (1 to 4 channels: grey, grey + alpha, RGB, RGBA),
// every sample round(clamp(v, 0, 1) * 255) (or * 65535), stored as given (straight alpha). Every row
// takes the Sub filter; the rows go in bands of `band_rows`, each band deflated by zlib at `level`
// on its own (a raw deflate stream ended by a sync flush, the last by finish: their concatenation
// is one deflate stream), the Adler-32 of the whole combined from the bands'. The bytes depend on
// the image, bits, level and band_rows alone, not on the thread count. Chunks: IHDR, one IDAT per
// band, IEND.
std::vector<unsigned char> encode_png(const Image& img, int level = 1, int band_rows = 64, int bits = 8);

}   // namespace homotex
