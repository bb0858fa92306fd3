// docs/mapping.md §6: the pattern image's orientation (py up) and its edge-compatibility condition.
#include "core/pattern.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace homotex {

void detail::bad_pattern(const Image& img)
{
    HOMOTEX_CHECK(img.width > 0 && img.height > 0, "empty pattern");
    HOMOTEX_CHECK(img.channels >= 1 && img.channels <= 4, "pattern channels " + std::to_string(img.channels));
    std::abort();   // (not reached: one of the two holds false)
}

namespace {
// The image at pattern coordinates (h, 0) (bottom row) and (0, h) (left column).
void bottom_at(const Image& img, double h, float* out) { detail::bilinear(img, h * (img.width - 1), img.height - 1, out); }
void left_at(const Image& img, double h, float* out) { detail::bilinear(img, 0, (1 - h) * (img.height - 1), out); }
}   // namespace

EdgeMismatch edge_mismatch(const Image& img)
{
    EdgeMismatch m;
    const int n = std::max(img.width, img.height);
    m.samples = n;
    std::vector<double> diffs;
    diffs.reserve(std::size_t(n) * img.channels);
    std::vector<float> a(img.channels), b(img.channels);
    for (int s = 0; s < n; ++s) {
        const double h = n > 1 ? double(s) / (n - 1) : 0.0;
        bottom_at(img, h, a.data());
        left_at(img, h, b.data());
        for (int k = 0; k < img.channels; ++k) diffs.push_back(std::abs(double(a[k]) - double(b[k])));
    }
    if (diffs.empty()) return m;
    double sum = 0;
    for (double d : diffs) sum += d, m.max = std::max(m.max, d);
    m.mean = sum / double(diffs.size());
    std::size_t k = std::size_t(std::floor(0.99 * double(diffs.size() - 1)));
    std::nth_element(diffs.begin(), diffs.begin() + std::ptrdiff_t(k), diffs.end());
    m.p99 = diffs[k];
    return m;
}

Image reconcile_edges(const Image& src, int band)
{
    if (band <= 0) band = std::max(2, int(std::lround(0.03 * std::min(src.width, src.height))));
    const int C = src.channels, W = src.width, H = src.height;
    Image out = src;
    std::vector<float> a(C), b(C);

    // Pass 1: the bottom band. Row r pixels from the bottom get (1 - r/band) of (m(h) - bottom(h)).
    for (int x = 0; x < W; ++x) {
        const double h = W > 1 ? double(x) / (W - 1) : 0.0;
        bottom_at(src, h, a.data());
        left_at(src, h, b.data());
        for (int r = 0; r < std::min(band, H); ++r) {
            const float f = 1.f - float(r) / float(band);
            float* p = out.at(x, H - 1 - r);
            for (int k = 0; k < C; ++k) p[k] += f * (0.5f * (a[k] + b[k]) - a[k]);
        }
    }
    // Pass 2: the left band, against the image after pass 1, so both edges end at m(h) exactly
    // (the corner pixel, shared by both edges, is m(0) after pass 1 and needs no change).
    const Image mid = out;
    for (int y = 0; y < H; ++y) {
        const double h = H > 1 ? 1.0 - double(y) / (H - 1) : 0.0;
        bottom_at(src, h, a.data());
        left_at(src, h, b.data());
        const float* cur = mid.at(0, y);
        for (int c = 0; c < std::min(band, W); ++c) {
            const float f = 1.f - float(c) / float(band);
            float* p = out.at(c, y);
            for (int k = 0; k < C; ++k) p[k] += f * (0.5f * (a[k] + b[k]) - cur[k]);
        }
    }
    return out;
}

Image prefilter_pattern(const Image& img, double pixels_per_texel, double footprint)
{
    if (!(pixels_per_texel > 1)) return img;
    const int W = std::max(2, int(std::ceil((img.width - 1) / pixels_per_texel)) + 1);
    const int H = std::max(2, int(std::ceil((img.height - 1) / pixels_per_texel)) + 1);
    Image out;
    out.width = W;
    out.height = H;
    out.channels = img.channels;
    out.pixels.assign(std::size_t(W) * std::size_t(H) * std::size_t(img.channels), 0.f);
    // Cell half-widths in source pixels, and supersamples per axis (at least one per source pixel).
    const double hx = 0.5 * footprint * (img.width - 1) / double(W - 1), hy = 0.5 * footprint * (img.height - 1) / double(H - 1);
    const int nx = int(std::ceil(2 * hx)) + 1, ny = int(std::ceil(2 * hy)) + 1;
    auto mirror = [](double v, double n) { return v < 0 ? -v : (v > n ? 2 * n - v : v); };
    std::vector<float> v(std::size_t(img.channels));
    std::vector<double> acc(std::size_t(img.channels));
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const double cx = double(i) / (W - 1) * (img.width - 1), cy = double(j) / (H - 1) * (img.height - 1);
            std::fill(acc.begin(), acc.end(), 0.0);
            for (int b = 0; b < ny; ++b)
                for (int a = 0; a < nx; ++a) {
                    const double x = mirror(cx - hx + (a + 0.5) * 2 * hx / nx, img.width - 1);
                    const double y = mirror(cy - hy + (b + 0.5) * 2 * hy / ny, img.height - 1);
                    detail::bilinear(img, x, y, v.data());
                    for (int k = 0; k < img.channels; ++k) acc[std::size_t(k)] += v[std::size_t(k)];
                }
            float* p = out.at(i, j);
            for (int k = 0; k < img.channels; ++k) p[k] = float(acc[std::size_t(k)] / (nx * ny));
        }
    return out;
}

}   // namespace homotex
