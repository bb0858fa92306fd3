#include "core/smooth.h"

#include "core/error.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace homotex {

namespace {
// The slope of the least-squares line through line[0], line[s], ... line[(w - 1) s], w >= 2
// (s may be negative: a line walked backwards).
double fitted_slope(const float* line, long s, int w)
{
    const double xm = 0.5 * (w - 1);
    double sxy = 0, sxx = 0, ym = 0;
    for (int j = 0; j < w; ++j) ym += line[long(j) * s];
    ym /= w;
    for (int j = 0; j < w; ++j) sxy += (j - xm) * (line[long(j) * s] - ym), sxx += (j - xm) * (j - xm);
    return sxy / sxx;
}
}   // namespace

void continue_line(const float* line, std::size_t stride, int len, int n, int w, double* ext)
{
    const long sl = long(stride);
    const float* last = line + std::size_t(len - 1) * stride;
    const int wl = std::clamp(w, 2, std::max(2, len));
    // The trends at both ends, each fitted over wl samples inwards (the far one walking back).
    const double g0 = len >= 2 ? fitted_slope(line, sl, wl) : 0, g1 = len >= 2 ? -fitted_slope(last, -sl, wl) : 0;
    for (int i = -n; i < len + n; ++i) ext[i + n] = i < 0 ? line[0] + g0 * i : i >= len ? last[0] + g1 * (i - (len - 1)) : line[std::size_t(i) * stride];
}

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
Volume blur_axis(const Volume& src, int axis, double sigma_samples, int step, SmoothEdges edges)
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
    const int trend = int(std::ceil(sigma_samples));   // continued: the ends' trends fitted over one sigma
    tbb::parallel_for(0, n[std::size_t(b)], [&k, r, in, dst, len, outlen, na, step, trend, edges, s_ax, s_a, s_b, o_ax, o_a, o_b](int jb) {
        std::vector<double> ext(std::size_t(len + 2 * r));   // one line, continued r samples beyond both ends
        for (int ja = 0; ja < na; ++ja) {
            const float* line = in + std::size_t(ja) * s_a + std::size_t(jb) * s_b;
            float* o = dst + std::size_t(ja) * o_a + std::size_t(jb) * o_b;
            if (edges == SmoothEdges::continued)
                continue_line(line, s_ax, len, r, trend, ext.data());
            else
                for (int i = -r; i < len + r; ++i) ext[std::size_t(i + r)] = line[std::size_t(std::clamp(i, 0, len - 1)) * s_ax];
            for (int i = 0; i < outlen; ++i) {
                const double* e = ext.data() + std::size_t(i * step);   // e[t + r] is sample i * step + t
                double acc = 0;
                for (std::size_t t = 0; t < k.size(); ++t) acc += k[t] * e[t];
                o[std::size_t(i) * o_ax] = float(acc);
            }
        }
    });
    return out;
}
}   // namespace

Volume gaussian_smooth(const Volume& v, double sigma, SmoothEdges edges)
{
    if (!(sigma > 0)) return v;
    Volume out = v;
    for (int axis = 0; axis < 3; ++axis) {
        const double s = sigma / v.spacing[axis];
        if (s < 0.1 || (axis == 0 ? v.nx : axis == 1 ? v.ny : v.nz) < 2) continue;
        const int step = std::max(1, int(std::floor(s / 2)));
        out = blur_axis(out, axis, s, step, edges);
    }
    return edges == SmoothEdges::continued ? continue_beyond_faces(out, 3, 2) : pad_edges(out, 3);
}

Volume continue_beyond_faces(const Volume& v, int n, int w)
{
    HOMOTEX_CHECK(n >= 0, "continue_beyond_faces: " + std::to_string(n));
    Volume cur = v;
    for (int axis = 0; axis < 3; ++axis) {
        const std::array<int, 3> dims{cur.nx, cur.ny, cur.nz};
        const int len = dims[std::size_t(axis)];
        Volume out;
        out.nx = cur.nx, out.ny = cur.ny, out.nz = cur.nz;
        (axis == 0 ? out.nx : axis == 1 ? out.ny : out.nz) += 2 * n;
        out.origin = cur.origin;
        out.origin[axis] -= double(n) * cur.spacing[axis];
        out.spacing = cur.spacing;
        out.units = cur.units;
        out.axes = cur.axes;
        out.data.assign(out.size(), 0.f);
        const std::array<std::size_t, 3> ss{1, std::size_t(cur.nx), std::size_t(cur.nx) * std::size_t(cur.ny)};
        const std::array<std::size_t, 3> os{1, std::size_t(out.nx), std::size_t(out.nx) * std::size_t(out.ny)};
        const int a = (axis + 1) % 3, b = (axis + 2) % 3;
        tbb::parallel_for(0, dims[std::size_t(b)], [&](int jb) {
            std::vector<double> ext(std::size_t(len + 2 * n));
            for (int ja = 0; ja < dims[std::size_t(a)]; ++ja) {
                const float* line = cur.data.data() + std::size_t(ja) * ss[std::size_t(a)] + std::size_t(jb) * ss[std::size_t(b)];
                continue_line(line, ss[std::size_t(axis)], len, n, w, ext.data());
                float* o = out.data.data() + std::size_t(ja) * os[std::size_t(a)] + std::size_t(jb) * os[std::size_t(b)];
                for (int i = 0; i < len + 2 * n; ++i) o[std::size_t(i) * os[std::size_t(axis)]] = float(ext[std::size_t(i)]);
            }
        });
        cur = std::move(out);
    }
    return cur;
}

}   // namespace homotex
