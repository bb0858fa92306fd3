// Pattern images under the mapping's conventions (docs/mapping.md §6): sampling, and the edge condition
// I(h, 0) = I(0, h) that makes the box's edges seamless.
#pragma once

#include "core/image.h"

#include <algorithm>
#include <array>

namespace homotex {

using Color = std::array<float, 4>;   // RGBA; images with fewer channels are expanded on sampling

namespace detail {
// The end of a program that samples an empty image or one of more than 4 channels (a bug).
[[noreturn]] void bad_pattern(const Image& img);

// Bilinear sample of channel data at continuous pixel coordinates (x from the left, y from the top,
// pixel centres at integers), into out (img.channels values).
inline void bilinear(const Image& img, double x, double y, float* out)
{
    x = std::clamp(x, 0.0, double(img.width - 1));
    y = std::clamp(y, 0.0, double(img.height - 1));
    const int x0 = std::min(int(x), img.width - 1), y0 = std::min(int(y), img.height - 1);
    const int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
    const float fx = float(x - x0), fy = float(y - y0);
    const float *a = img.at(x0, y0), *b = img.at(x1, y0), *c = img.at(x0, y1), *d = img.at(x1, y1);
    for (int k = 0; k < img.channels; ++k) out[k] = (a[k] * (1 - fx) + b[k] * fx) * (1 - fy) + (c[k] * (1 - fx) + d[k] * fx) * fy;
}
}   // namespace detail

// Bilinear sample at pattern coordinates (px, py) in [0,1]^2 (clamped). px = 0 is the centre of the
// left pixel column and 1 the right one; py = 0 the centre of the bottom row and 1 the top row, so
// image pixel (x, y_from_top) sits at px = x / (W-1), py = 1 - y / (H-1). Grey images give r=g=b,
// missing alpha is 1.
// (Inline: the baker looks up every texel, and a call and its return cost about as much as the
// lookup.)
inline Color sample_pattern(const Image& img, double px, double py)
{
    if (!(img.width > 0 && img.height > 0 && img.channels >= 1 && img.channels <= 4)) detail::bad_pattern(img);
    float v[4];
    detail::bilinear(img, std::clamp(px, 0.0, 1.0) * (img.width - 1), (1.0 - std::clamp(py, 0.0, 1.0)) * (img.height - 1), v);
    switch (img.channels) {
    case 1: return {v[0], v[0], v[0], 1.f};
    case 2: return {v[0], v[0], v[0], v[1]};
    case 3: return {v[0], v[1], v[2], 1.f};
    default: return {v[0], v[1], v[2], v[3]};
    }
}

// How far an image is from I(h,0) = I(0,h), compared at max(W, H) points h along both edges.
struct EdgeMismatch {
    double max = 0;   // largest channel difference, in image units (1 = full range)
    double mean = 0;   // mean over points and channels
    double p99 = 0;
    int samples = 0;
};
EdgeMismatch edge_mismatch(const Image& img);

// Makes the bottom row and left column agree: both are moved to their mean m(h), and the change is
// faded linearly to zero over `band` pixels into the image (default: 3% of the smaller side, at
// least 2), so the interior is untouched. Afterwards edge_mismatch is zero for square images and at
// the level of resampling between the two edges' pixel grids otherwise.
Image reconcile_edges(const Image& img, int band = 0);

// The pattern averaged over a texel's footprint, for baking at a texel size that covers more than
// one pattern pixel: output pixels one texel apart in pattern coordinates (corner-aligned like the
// input), each the mean of the image over a box `footprint` texels wide around it (mirrored
// beyond the edges as the mapping's 0..1..0 path is). pixels_per_texel: image pixels one texel
// spans along x (the same factor is used along y); at most 1 returns the image unchanged. The
// output keeps the aspect ratio and is at least 2x2.
Image prefilter_pattern(const Image& img, double pixels_per_texel, double footprint = 1);

}   // namespace homotex
