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

// One axis: blur src along `axis` and keep every `step`-th sample there.
Volume blur_axis(const Volume& src, int axis, double sigma_samples, int step)
{
    const std::array<int, 3> n{src.nx, src.ny, src.nz};
    std::array<int, 3> m = n;
    m[std::size_t(axis)] = (n[std::size_t(axis)] - 1) / step + 1;
    Volume out = src;
    out.nx = m[0];
    out.ny = m[1];
    out.nz = m[2];
    out.spacing[axis] *= step;
    out.data.assign(out.size(), 0.f);
    const std::vector<double> k = kernel(sigma_samples);
    const int r = int(k.size() / 2);
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const std::array<std::size_t, 3> ss{1, std::size_t(n[0]), std::size_t(n[0]) * std::size_t(n[1])};
    const std::array<std::size_t, 3> os{1, std::size_t(m[0]), std::size_t(m[0]) * std::size_t(m[1])};
    const int len = n[std::size_t(axis)], outlen = m[std::size_t(axis)], na = n[std::size_t(a)];
    const std::size_t s_ax = ss[std::size_t(axis)], s_a = ss[std::size_t(a)], s_b = ss[std::size_t(b)];
    const std::size_t o_ax = os[std::size_t(axis)], o_a = os[std::size_t(a)], o_b = os[std::size_t(b)];
    const float* in = src.data.data();
    float* dst = out.data.data();
    tbb::parallel_for(0, n[std::size_t(b)], [&k, r, in, dst, len, outlen, na, step, s_ax, s_a, s_b, o_ax, o_a, o_b](int jb) {
        for (int ja = 0; ja < na; ++ja) {
            const float* line = in + std::size_t(ja) * s_a + std::size_t(jb) * s_b;
            float* o = dst + std::size_t(ja) * o_a + std::size_t(jb) * o_b;
            for (int i = 0; i < outlen; ++i) {
                const int c = i * step;
                double acc = 0;
                for (int t = -r; t <= r; ++t) acc += k[std::size_t(t + r)] * line[std::size_t(std::clamp(c + t, 0, len - 1)) * s_ax];
                o[std::size_t(i) * o_ax] = float(acc);
            }
        }
    });
    return out;
}
}  // namespace

Volume gaussian_smooth(const Volume& v, double sigma)
{
    if (!(sigma > 0)) return v;
    Volume out = v;
    for (int axis = 0; axis < 3; ++axis) {
        const double s = sigma / v.spacing[axis];
        if (s < 0.1 || (axis == 0 ? v.nx : axis == 1 ? v.ny : v.nz) < 2) continue;
        const int step = std::max(1, int(std::floor(s / 2)));
        out = blur_axis(out, axis, s, step);
    }
    return pad_edges(out, 3);
}

}  // namespace homotex
