#include "render/compare.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace homotex {

ImageDiff compare_images(const Image& a, const Image& b, Image* diff, int radius, const std::string& what)
{
    if (a.width != b.width || a.height != b.height)
        throw InputError(what,
                         "the images differ in size (" + std::to_string(a.width) + "x" + std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                             std::to_string(b.height) + ")");
    const int W = a.width, H = a.height;
    auto covered = [](const Image& im, int x, int y) { return im.channels < 4 || im.at(x, y)[3] >= 1.0f; };
    std::vector<unsigned char> cov(std::size_t(W) * std::size_t(H));
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) cov[std::size_t(y) * std::size_t(W) + std::size_t(x)] = covered(a, x, y) && covered(b, x, y);
    auto rgb = [](const Image& im, int x, int y, int c) { return double(im.at(x, y)[im.channels >= 3 ? c : 0]); };
    ImageDiff r;
    std::vector<double> d;
    d.reserve(std::size_t(W) * std::size_t(H));
    double sq = 0;
    if (diff) {
        diff->width = W, diff->height = H, diff->channels = 3;
        diff->pixels.assign(std::size_t(W) * std::size_t(H) * 3, 0.0f);
    }
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            if (!cov[std::size_t(y) * std::size_t(W) + std::size_t(x)]) {
                ++r.uncovered;
                continue;
            }
            bool interior = true;
            for (int j = -radius; j <= radius && interior; ++j)
                for (int i = -radius; i <= radius && interior; ++i) {
                    const int xx = x + i, yy = y + j;
                    interior = xx >= 0 && yy >= 0 && xx < W && yy < H && cov[std::size_t(yy) * std::size_t(W) + std::size_t(xx)];
                }
            if (!interior) {
                ++r.excluded;
                if (diff) diff->at(x, y)[2] = 0.25f;
                continue;
            }
            double m = 0;
            for (int c = 0; c < 3; ++c) {
                const double e = rgb(a, x, y, c) - rgb(b, x, y, c);
                sq += e * e;
                m = std::max(m, std::abs(e));
            }
            d.push_back(255 * m);
            if (diff)
                for (int c = 0; c < 3; ++c) diff->at(x, y)[c] = float(std::min(1.0, 4 * m));
        }
    r.compared = long(d.size());
    if (d.empty()) throw InputError(what, "no pixel is covered in both images away from the silhouettes");
    double sum = 0;
    for (double v : d) sum += v;
    r.mean = sum / double(d.size());
    auto pct = [&](double p) {
        const std::size_t k = std::min(d.size() - 1, std::size_t(p / 100 * double(d.size() - 1) + 0.5));
        std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(k), d.end());
        return d[k];
    };
    r.median = pct(50);
    r.p95 = pct(95);
    r.p99 = pct(99);
    r.max = *std::max_element(d.begin(), d.end());
    const double mse = sq / (3.0 * double(d.size()));
    r.psnr = mse > 0 ? 10 * std::log10(1 / mse) : std::numeric_limits<double>::infinity();
    return r;
}

}   // namespace homotex
