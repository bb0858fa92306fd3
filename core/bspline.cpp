// MATH.md §1; paper §4.1 (the C2 member of the Mitchell-Netravali BC family, B=1, C=0).
#include "core/bspline.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#ifdef __AVX__
#include <immintrin.h>
#endif

#include <oneapi/tbb/parallel_for.h>

namespace homotex {

namespace {
using V4 = double __attribute__((vector_size(32)));
using F4 = float __attribute__((vector_size(16)));

// a * b + c, fused (one rounding) where the build has FMA: half the instructions of the axis
// weights' Horner steps and of the rows' weighting.
inline V4 fma(const V4& a, const V4& b, const V4& c)
{
#ifdef __FMA__
    return (V4)_mm256_fmadd_pd((__m256d)a, (__m256d)b, (__m256d)c);
#else
    return a * b + c;
#endif
}
inline V4 splat(double x) { return V4{x, x, x, x}; }

// The four weights of one axis, and their first and second derivatives with respect to tau, as
// vectors: each weight is a cubic in tau (MATH.md §1's table), evaluated for all four at once by
// Horner's rule with these coefficients (highest power first).
struct AxisWeights {
    V4 w, d, dd;
};
constexpr double sixth = 1.0 / 6.0;
constexpr V4 w3 = {-sixth, 3 * sixth, -3 * sixth, sixth}, w2 = {3 * sixth, -6 * sixth, 3 * sixth, 0}, w1 = {-3 * sixth, 0, 3 * sixth, 0},
             w0 = {sixth, 4 * sixth, sixth, 0};
constexpr V4 d2 = {-0.5, 1.5, -1.5, 0.5}, d1 = {1, -2, 1, 0}, d0 = {-0.5, 0, 0.5, 0};
constexpr V4 dd1 = {-1, 3, -3, 1}, dd0 = {1, -2, 1, 0};

// The weights up to derivative order Order (the rest left unset): what evaluate<Order> reads.
template <int Order>
inline AxisWeights weights(double t)
{
    AxisWeights a;
    const V4 T = splat(t);
    a.w = fma(fma(fma(w3, T, w2), T, w1), T, w0);
    if constexpr (Order >= 1) a.d = fma(fma(d2, T, d1), T, d0);
    if constexpr (Order >= 2) a.dd = fma(dd1, T, dd0);
    return a;
}

// Four floats from memory as four doubles (one instruction with AVX).
inline V4 load_row(const float* p)
{
#ifdef __AVX__
    return _mm256_cvtps_pd(_mm_loadu_ps(p));
#else
    F4 f;
    std::memcpy(&f, p, sizeof f);
    return __builtin_convertvector(f, V4);
#endif
}

inline double dot(const V4& a, const V4& w)
{
    const V4 m = a * w;
    return (m[0] + m[1]) + (m[2] + m[3]);
}

// Four dots at once, {dot(a, wa), dot(b, wb), dot(c, wc), dot(d, wd)}, each summed in dot's order
// ((m0 + m1) + (m2 + m3)): two horizontal adds and one add across the halves instead of four
// shuffles and adds per dot.
inline V4 dots(const V4& a, const V4& wa, const V4& b, const V4& wb, const V4& c, const V4& wc, const V4& d, const V4& wd)
{
#ifdef __AVX__
    const __m256d ab = _mm256_hadd_pd((__m256d)(a * wa), (__m256d)(b * wb));   // a01 b01 a23 b23
    const __m256d cd = _mm256_hadd_pd((__m256d)(c * wc), (__m256d)(d * wd));   // c01 d01 c23 d23
    const __m256d lo = _mm256_permute2f128_pd(ab, cd, 0x20), hi = _mm256_permute2f128_pd(ab, cd, 0x31);
    return (V4)lo + (V4)hi;
#else
    return V4{dot(a, wa), dot(b, wb), dot(c, wc), dot(d, wd)};
#endif
}

// The reduction of the 4 x 4 x 4 neighbourhood, row(c, b) giving the four samples along x of
// row b (y) of slice c (z): along y, then z, four x positions at a time, the x weights last.
template <int Order, class Row>
inline FieldSample reduce(const Row& row, const AxisWeights& bx, const AxisWeights& by, const AxisWeights& bz, const Vec3& is)
{
    const V4 zero = {0, 0, 0, 0};
    V4 r = zero, ry = zero, rz = zero, ryy = zero, ryz = zero, rzz = zero;   // over x, still to be weighted along x
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
        const V4 q0 = row(c, 0), q1 = row(c, 1), q2 = row(c, 2), q3 = row(c, 3);
        const V4 p = fma(splat(by.w[3]), q3, fma(splat(by.w[2]), q2, fma(splat(by.w[1]), q1, by.w[0] * q0)));
        r = fma(splat(bz.w[c]), p, r);
        if constexpr (Order >= 1) {
            const V4 py = fma(splat(by.d[3]), q3, fma(splat(by.d[2]), q2, fma(splat(by.d[1]), q1, by.d[0] * q0)));
            ry = fma(splat(bz.w[c]), py, ry);
            rz = fma(splat(bz.d[c]), p, rz);
            if constexpr (Order >= 2) {
                const V4 pyy = fma(splat(by.dd[3]), q3, fma(splat(by.dd[2]), q2, fma(splat(by.dd[1]), q1, by.dd[0] * q0)));
                ryy = fma(splat(bz.w[c]), pyy, ryy);
                ryz = fma(splat(bz.d[c]), py, ryz);
                rzz = fma(splat(bz.dd[c]), p, rzz);
            }
        }
    }
    FieldSample s;
    if constexpr (Order == 0) {
        s.value = dot(r, bx.w);
    } else {
        const V4 v = dots(r, bx.w, r, bx.d, ry, bx.w, rz, bx.w);
        s.value = v[0];
        s.grad = Vec3(v[1] * is.x(), v[2] * is.y(), v[3] * is.z());
        if constexpr (Order >= 2) {
            const V4 e = dots(r, bx.dd, ryy, bx.w, rzz, bx.w, ry, bx.d);
            const V4 o = dots(rz, bx.d, ryz, bx.w, rz, bx.d, ryz, bx.w);   // (the last two repeat: four lanes for two)
            s.hess(0, 0) = e[0] * is.x() * is.x();
            s.hess(1, 1) = e[1] * is.y() * is.y();
            s.hess(2, 2) = e[2] * is.z() * is.z();
            s.hess(0, 1) = s.hess(1, 0) = e[3] * is.x() * is.y();
            s.hess(0, 2) = s.hess(2, 0) = o[0] * is.x() * is.z();
            s.hess(1, 2) = s.hess(2, 1) = o[1] * is.y() * is.z();
        }
    }
    return s;
}
}  // namespace

BSplineWeights bspline_weights(double t)
{
    const AxisWeights a = weights<2>(t);
    BSplineWeights b;
    for (int k = 0; k < 4; ++k) b.w[k] = a.w[k], b.d[k] = a.d[k], b.dd[k] = a.dd[k];
    return b;
}

Field::Field(const Volume& v) : v_(v), inv_spacing_(v.spacing.cwiseInverse()) {}

// The separable evaluation shared by sample(), value_gradient() and value(), carrying the
// derivatives up to Order (0: value, 1: and gradient, 2: and Hessian; fewer orders skip their
// multiply-adds). The four samples of a row along x are one vector (GCC's vector extension: one
// AVX register where the build allows, SSE2 pairs otherwise). The rows are weighted by fused
// multiply-adds where the build has them (x86-64-v3), plain multiplies and adds otherwise, in a
// fixed order either way (no reassociation): the same results on every machine of an instruction
// set (the two instruction sets' results differ in the last bits). Inside the grid (every one of
// the 4 x 4 x 4 samples unclamped, nearly every call) the rows are read straight from memory; at
// the border through clamped indices.
template <int Order>
FieldSample Field::evaluate(const Vec3& x) const
{
    const Vec3 u = (x - v_.origin).cwiseProduct(inv_spacing_);
    const double fx = std::floor(u.x()), fy = std::floor(u.y()), fz = std::floor(u.z());
    const AxisWeights bx = weights<Order>(u.x() - fx), by = weights<Order>(u.y() - fy), bz = weights<Order>(u.z() - fz);
    const long x0 = long(fx) - 1, y0 = long(fy) - 1, z0 = long(fz) - 1;
    const float* d = v_.data.data();
    const std::size_t sy = std::size_t(v_.nx), sz = std::size_t(v_.nx) * std::size_t(v_.ny);
    if (x0 >= 0 && y0 >= 0 && z0 >= 0 && x0 + 3 < v_.nx && y0 + 3 < v_.ny && z0 + 3 < v_.nz) {
        const float* corner = d + std::size_t(z0) * sz + std::size_t(y0) * sy + std::size_t(x0);
        return reduce<Order>(
            [&](int c, int b) { return load_row(corner + std::size_t(c) * sz + std::size_t(b) * sy); },
            bx, by, bz, inv_spacing_);
    }
    std::size_t ix[4], iy[4], iz[4];
    for (int k = 0; k < 4; ++k) {
        ix[k] = std::size_t(std::clamp<long>(x0 + k, 0, v_.nx - 1));
        iy[k] = std::size_t(std::clamp<long>(y0 + k, 0, v_.ny - 1)) * sy;
        iz[k] = std::size_t(std::clamp<long>(z0 + k, 0, v_.nz - 1)) * sz;
    }
    return reduce<Order>(
        [&](int c, int b) {
            const float* row = d + iz[c] + iy[b];
            return V4{row[ix[0]], row[ix[1]], row[ix[2]], row[ix[3]]};
        },
        bx, by, bz, inv_spacing_);
}

FieldSample Field::sample(const Vec3& x) const { return evaluate<2>(x); }
FieldSample Field::value_gradient(const Vec3& x) const { return evaluate<1>(x); }
double Field::value(const Vec3& x) const { return evaluate<0>(x).value; }

Volume sample_field_at_voxels(const Volume& v)
{
    // Three separable passes of the [1 4 1] / 6 filter, clamped at the edges, each parallel over
    // z slices and written row by row so the inner loops vectorise. Same arithmetic at any thread
    // count.
    Volume out = v;
    std::vector<float> tmp(v.data.size());
    const std::size_t nx = std::size_t(v.nx), ny = std::size_t(v.ny), nz = std::size_t(v.nz), slice = nx * ny;
    auto filter3 = [](const float* a, const float* b, const float* c, float* dst, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) dst[i] = float((double(a[i]) + 4.0 * double(b[i]) + double(c[i])) / 6.0);
    };
    // x: within rows.
    tbb::parallel_for(std::size_t(0), nz, [&](std::size_t k) {
        for (std::size_t j = 0; j < ny; ++j) {
            const float* r = &out.data[k * slice + j * nx];
            float* d = &tmp[k * slice + j * nx];
            if (nx == 1) {
                d[0] = r[0];
                continue;
            }
            d[0] = float((5.0 * double(r[0]) + double(r[1])) / 6.0);
            filter3(r, r + 1, r + 2, d + 1, nx - 2);
            d[nx - 1] = float((double(r[nx - 2]) + 5.0 * double(r[nx - 1])) / 6.0);
        }
    });
    // y: rows j-1, j, j+1 of a slice.
    tbb::parallel_for(std::size_t(0), nz, [&](std::size_t k) {
        for (std::size_t j = 0; j < ny; ++j) {
            const std::size_t jm = j > 0 ? j - 1 : 0, jp = j + 1 < ny ? j + 1 : ny - 1;
            filter3(&tmp[k * slice + jm * nx], &tmp[k * slice + j * nx], &tmp[k * slice + jp * nx], &out.data[k * slice + j * nx], nx);
        }
    });
    // z: slices k-1, k, k+1.
    tbb::parallel_for(std::size_t(0), nz, [&](std::size_t k) {
        const std::size_t km = k > 0 ? k - 1 : 0, kp = k + 1 < nz ? k + 1 : nz - 1;
        filter3(&out.data[km * slice], &out.data[k * slice], &out.data[kp * slice], &tmp[k * slice], slice);
    });
    out.data.swap(tmp);
    return out;
}

}  // namespace homotex
