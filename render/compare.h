// Image comparison for the consistency checks (`homotex compare`): two renderings of one view,
// compared where both cover the pixel fully and away from silhouettes.
#pragma once

#include "core/image.h"

namespace homotex {

struct ImageDiff {
    long compared = 0;   // pixels compared
    long excluded = 0;   // covered in both but on or next to a silhouette
    long uncovered = 0;   // not fully covered in at least one image
    // Per pixel: the largest of the R, G, B absolute differences, 8-bit units (0..255).
    double mean = 0, median = 0, p95 = 0, p99 = 0, max = 0;
    double psnr = 0;   // dB over R, G, B of the compared pixels (infinity when identical)
};

// The silhouette band's radius unless told (pixels; `homotex compare --silhouette` too): one pixel,
// the coverage that antialiased edges of two renderings of one surface may differ by.
inline constexpr int default_silhouette_radius = 1;

// Compares a and b (same size). A pixel is covered when its alpha is 1 (images without alpha are
// covered everywhere); it is compared when it is covered in both and so is every pixel within
// `silhouette_radius` of it in both (the silhouette band, where the two renderings' coverage and
// depth order legitimately differ, is left out). diff, if given, becomes an RGB picture: compared
// pixels grey at 4x their difference (clamped), excluded ones dark blue, uncovered ones black.
// Throws InputError when the sizes differ or nothing is left to compare.
ImageDiff compare_images(const Image& a, const Image& b, Image* diff = nullptr, int silhouette_radius = default_silhouette_radius,
                         const std::string& what = "compare");

}   // namespace homotex
