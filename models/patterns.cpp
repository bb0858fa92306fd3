#include "models/patterns.h"

#include "core/pattern.h"
#include "models/volumes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace homotex::models {

Image checker(int n, int cells)
{
    Image img{n, n, 3, std::vector<float>(std::size_t(n) * n * 3)};
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const int cx = x * cells / n, cy = (n - 1 - y) * cells / n;   // cy counts from the bottom
            const float v = (cx + cy) % 2 == 0 ? 1.f : 0.f;
            float* p = img.at(x, y);
            p[0] = p[1] = p[2] = v;
        }
    return img;
}

Image waves(int n)
{
    Image img{n, n, 3, std::vector<float>(std::size_t(n) * n * 3)};
    const double two_pi = 2 * std::numbers::pi;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double px = double(x) / (n - 1), py = double(n - 1 - y) / (n - 1);
            const double a = 0.5 + 0.5 * std::cos(two_pi * 3 * px) * std::cos(two_pi * 3 * py);
            float* p = img.at(x, y);
            p[0] = float(a);
            p[1] = float(1 - a);
            p[2] = float(0.5 + 0.5 * std::sin(two_pi * 2 * (px + py)));
        }
    return img;
}

Image ramp(int n)
{
    Image img{n, n, 3, std::vector<float>(std::size_t(n) * n * 3)};
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            float* p = img.at(x, y);
            p[0] = float(x) / float(n - 1);
            p[1] = 1.f - float(y) / float(n - 1);
            p[2] = 0.f;
        }
    return img;
}

namespace {
// Smooth periodic value noise on a lattice of `cells` per side (bicubic-smoothstep interpolation).
struct ValueNoise {
    int cells;
    std::vector<double> v;
    ValueNoise(int c, SplitMix64& rng) : cells(c), v(std::size_t(c) * c)
    {
        for (double& x : v) x = rng.uniform();
    }
    double at(double x, double y) const   // x, y in [0,1)
    {
        const double gx = x * cells, gy = y * cells;
        const int i = int(std::floor(gx)), j = int(std::floor(gy));
        const double fx = gx - i, fy = gy - j;
        auto s = [](double t) { return t * t * (3 - 2 * t); };
        auto g = [&](int a, int b) { return v[std::size_t(((b % cells) + cells) % cells) * cells + ((a % cells) + cells) % cells]; };
        const double sx = s(fx), sy = s(fy);
        return (g(i, j) * (1 - sx) + g(i + 1, j) * sx) * (1 - sy) + (g(i, j + 1) * (1 - sx) + g(i + 1, j + 1) * sx) * sy;
    }
};
}   // namespace

Image skin(int n, std::uint64_t seed)
{
    SplitMix64 rng(seed);
    // Voronoi sites for the crease network (jittered grid, periodic), pores at random points.
    const int g = 14;
    std::vector<double> sx(g * g), sy(g * g);
    for (int j = 0; j < g; ++j)
        for (int i = 0; i < g; ++i) {
            sx[j * g + i] = (i + 0.15 + 0.7 * rng.uniform()) / g;
            sy[j * g + i] = (j + 0.15 + 0.7 * rng.uniform()) / g;
        }
    const int pores = 220;
    std::vector<double> px(pores), py(pores), pr(pores);
    for (int k = 0; k < pores; ++k) px[k] = rng.uniform(), py[k] = rng.uniform(), pr[k] = (0.5 + rng.uniform()) * 0.0045;
    ValueNoise mottle(5, rng), fine(40, rng);

    Image img{n, n, 3, std::vector<float>(std::size_t(n) * n * 3)};
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const double u = (x + 0.5) / n, v = (y + 0.5) / n;
            // Distance to the nearest Voronoi border: second-nearest minus nearest site distance.
            double d1 = 1e9, d2 = 1e9;
            const int ci = int(u * g), cj = int(v * g);
            for (int dj = -2; dj <= 2; ++dj)
                for (int di = -2; di <= 2; ++di) {
                    const int ii = ci + di, jj = cj + dj;
                    const int wi = ((ii % g) + g) % g, wj = ((jj % g) + g) % g;
                    const double ox = sx[wj * g + wi] + std::floor(double(ii) / g), oy = sy[wj * g + wi] + std::floor(double(jj) / g);
                    const double d = std::hypot(u - ox, v - oy);
                    if (d < d1)
                        d2 = d1, d1 = d;
                    else if (d < d2)
                        d2 = d;
                }
            const double crease = std::exp(-std::pow((d2 - d1) * g / 0.12, 2));
            double pore = 0;
            for (int k = 0; k < pores; ++k) {
                double dx = std::abs(u - px[k]), dy = std::abs(v - py[k]);
                dx = std::min(dx, 1 - dx), dy = std::min(dy, 1 - dy);
                if (dx > 4 * pr[k] || dy > 4 * pr[k]) continue;
                pore = std::max(pore, std::exp(-(dx * dx + dy * dy) / (pr[k] * pr[k])));
            }
            const double m = mottle.at(u, v) - 0.5, f = fine.at(u, v) - 0.5;
            const double shade = 1.0 + 0.10 * m + 0.05 * f - 0.22 * crease - 0.35 * pore;
            float* p = img.at(x, y);
            p[0] = float(std::clamp(0.88 * shade + 0.03 * m, 0.0, 1.0));
            p[1] = float(std::clamp(0.68 * shade, 0.0, 1.0));
            p[2] = float(std::clamp(0.57 * shade - 0.02 * m, 0.0, 1.0));
        }
    return reconcile_edges(img);
}

}   // namespace homotex::models
