// PNG encoding of a baked page, in parallel: the rows Sub-filtered and deflated in bands of rows
// on all threads, one zlib stream (RFC 1950) whose bands do not refer back across their borders.
#pragma once

#include "core/image.h"

#include <vector>

namespace homotex {

// The image as an 8-bit PNG (1 to 4 channels: grey, grey + alpha, RGB, RGBA), every sample
// round(clamp(v, 0, 1) * 255) as OpenImageIO writes it, so the pixels are the same as through
// write_image. Every row takes the Sub filter; the rows go in bands of `band_rows`, each band
// deflated by zlib at `level` on its own (a raw deflate stream ended by a sync flush, the last by
// finish: their concatenation is one deflate stream), the Adler-32 of the whole combined from the
// bands'. The bytes depend on the image, level and band_rows alone, not on the thread count.
// Chunks: IHDR, one IDAT per band, IEND.
std::vector<unsigned char> encode_png(const Image& img, int level = 1, int band_rows = 64);

}  // namespace homotex
