#include "core/smooth.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace homotex {

namespace {
std::vector<double> kernel(double sigma_samples)
{
    const int r = std::max(1, int(std::ceil(3 * sigma_samples)));
    std::vector<double> k(std::size_t(2 * r + 1));
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += k[std::size_t(i + r)] = std::exp(-0.5 * i * i / (sigma_samples * sigma_samples));
    for (double& w : k) w /= sum;
    return k;
}
}  // namespace

Volume gaussian_smooth(const Volume& v, double sigma)
{
    Volume out = v;
    if (!(sigma > 0)) return out;
    const std::array<int, 3> n{v.nx, v.ny, v.nz};
    const std::array<std::size_t, 3> stride{1, std::size_t(v.nx), std::size_t(v.nx) * std::size_t(v.ny)};
    for (int axis = 0; axis < 3; ++axis) {
        const double s = sigma / v.spacing[axis];
        if (s < 0.1 || n[std::size_t(axis)] < 2) continue;
        const std::vector<double> k = kernel(s);
        const std::vector<float> src = out.data;
        const int a = (axis + 1) % 3, b = (axis + 2) % 3;
        const int len = n[std::size_t(axis)], na = n[std::size_t(a)];
        const std::size_t step = stride[std::size_t(axis)], sa = stride[std::size_t(a)], sb = stride[std::size_t(b)];
        float* dst = out.data.data();
        tbb::parallel_for(0, n[std::size_t(b)], [&k, &src, len, na, step, sa, sb, dst](int jb) {
            const int r = int(k.size() / 2);
            std::vector<float> line(static_cast<std::size_t>(len));
            for (int ja = 0; ja < na; ++ja) {
                const std::size_t base = std::size_t(ja) * sa + std::size_t(jb) * sb;
                for (int i = 0; i < len; ++i) line[std::size_t(i)] = src[base + std::size_t(i) * step];
                for (int i = 0; i < len; ++i) {
                    double acc = 0;
                    for (int t = -r; t <= r; ++t) acc += k[std::size_t(t + r)] * line[std::size_t(std::clamp(i + t, 0, len - 1))];
                    dst[base + std::size_t(i) * step] = float(acc);
                }
            }
        });
    }
    return out;
}

}  // namespace homotex
