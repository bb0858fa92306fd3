// docs/mapping.md §1; paper §4.1 (the C2 member of the Mitchell-Netravali BC family, B=1, C=0).
#include "core/bspline.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#ifdef __AVX__
#include <immintrin.h>
#endif

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

namespace homotex {

// Where the rows are read from: the volume's samples, or the field's padded copy of them (the
// edge samples repeated `pad` times beyond every face). `origin` is where sample (0, 0, 0) of the
// volume is in it, so sample (i, j, k) is at origin + k sz + j sy + i for -pad <= i < nx + pad
// (and the same for j, k).
struct FieldRows {
    const float* origin;
    std::ptrdiff_t sy, sz;
    long pad, nx, ny, nz;
    const float* at(long x, long y, long z) const { return origin + std::ptrdiff_t(z) * sz + std::ptrdiff_t(y) * sy + std::ptrdiff_t(x); }
};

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
// vectors: each weight is a cubic in tau (docs/mapping.md §1's table), evaluated for all four at once by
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

// What one evaluation yields before it is unpacked: v = {value, df/dx, df/dy, df/dz} (world
// units); with Order 2 the Hessian's diagonal and xy term in e = {xx, yy, zz, xy} and its xz, yz
// terms in o[0], o[1] (unscaled: hessian() scales them).
struct Reduced {
    V4 v, e, o;
};

// A point's place in the grid: its neighbourhood's first sample and the three axes' weights.
template <int Order>
struct Placed {
    long x0, y0, z0;
    AxisWeights bx, by, bz;
};
template <int Order>
inline void place(const Volume& v, const Vec3& inv_spacing, const Vec3& x, Placed<Order>& p)
{
    const Vec3 u = (x - v.origin).cwiseProduct(inv_spacing);
    const double fx = std::floor(u.x()), fy = std::floor(u.y()), fz = std::floor(u.z());
    p.x0 = long(fx) - 1, p.y0 = long(fy) - 1, p.z0 = long(fz) - 1;
    p.bx = weights<Order>(u.x() - fx), p.by = weights<Order>(u.y() - fy), p.bz = weights<Order>(u.z() - fz);
}

// The reduction of the 4 x 4 x 4 neighbourhoods of N points at once, row(n, c, b) giving the four
// samples along x of row b (y) of slice c (z) of point n's: along y, then z, four x positions at a
// time, the x weights last. Each point's operations are exactly those of N = 1, in the same order
// (the same bits); the N points' are interleaved, so that one's chain of dependent multiply-adds
// runs while another's waits. Two at a time: 12% faster a point than one at a time where the
// samples are in the cache; four at a time run out of registers and are slower than two.
template <int Order, int N, class Row>
inline void reduce(const Row& row, const Placed<Order>* const* p, const V4& scale, Reduced* out)
{
    const V4 zero = {0, 0, 0, 0};
    V4 r[N], ry[N], rz[N], ryy[N], ryz[N], rzz[N];   // over x, still to be weighted along x
    for (int n = 0; n < N; ++n) r[n] = ry[n] = rz[n] = ryy[n] = ryz[n] = rzz[n] = zero;
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
#pragma GCC unroll 4
        for (int n = 0; n < N; ++n) {
            const AxisWeights &wy = p[n]->by, &wz = p[n]->bz;
            const V4 q0 = row(n, c, 0), q1 = row(n, c, 1), q2 = row(n, c, 2), q3 = row(n, c, 3);
            const V4 p = fma(splat(wy.w[3]), q3, fma(splat(wy.w[2]), q2, fma(splat(wy.w[1]), q1, wy.w[0] * q0)));
            r[n] = fma(splat(wz.w[c]), p, r[n]);
            if constexpr (Order >= 1) {
                const V4 py = fma(splat(wy.d[3]), q3, fma(splat(wy.d[2]), q2, fma(splat(wy.d[1]), q1, wy.d[0] * q0)));
                ry[n] = fma(splat(wz.w[c]), py, ry[n]);
                rz[n] = fma(splat(wz.d[c]), p, rz[n]);
                if constexpr (Order >= 2) {
                    const V4 pyy = fma(splat(wy.dd[3]), q3, fma(splat(wy.dd[2]), q2, fma(splat(wy.dd[1]), q1, wy.dd[0] * q0)));
                    ryy[n] = fma(splat(wz.w[c]), pyy, ryy[n]);
                    ryz[n] = fma(splat(wz.d[c]), py, ryz[n]);
                    rzz[n] = fma(splat(wz.dd[c]), p, rzz[n]);
                }
            }
        }
    }
#pragma GCC unroll 4
    for (int n = 0; n < N; ++n) {
        const AxisWeights& wx = p[n]->bx;
        if constexpr (Order == 0) {
            out[n].v = V4{dot(r[n], wx.w), 0, 0, 0};
        } else {
            out[n].v = dots(r[n], wx.w, r[n], wx.d, ry[n], wx.w, rz[n], wx.w) * scale;
            if constexpr (Order >= 2) {
                out[n].e = dots(r[n], wx.dd, ryy[n], wx.w, rzz[n], wx.w, ry[n], wx.d);
                out[n].o = dots(rz[n], wx.d, ryz[n], wx.w, rz[n], wx.d, ryz[n], wx.w);   // (the last two repeat: four lanes for two)
            }
        }
    }
}

// Every one of the point's 4 x 4 x 4 samples is in the rows (no index needs clamping).
template <int Order>
inline bool unclamped(const FieldRows& g, const Placed<Order>& p)
{
    return p.x0 >= -g.pad && p.y0 >= -g.pad && p.z0 >= -g.pad && p.x0 + 3 < g.nx + g.pad && p.y0 + 3 < g.ny + g.pad && p.z0 + 3 < g.nz + g.pad;
}

// N points wholly inside the rows, their rows read straight from memory.
template <int Order, int N>
inline void reduce_inside(const FieldRows& g, const Placed<Order>* const* p, const V4& scale, Reduced* out)
{
    const float* corner[N];
    for (int n = 0; n < N; ++n) corner[n] = g.at(p[n]->x0, p[n]->y0, p[n]->z0);
    reduce<Order, N>([&](int n, int c, int b) { return load_row(corner[n] + std::ptrdiff_t(c) * g.sz + std::ptrdiff_t(b) * g.sy); }, p, scale, out);
}

// One point anywhere: inside the rows as above, beyond them through clamped indices into the volume.
template <int Order>
inline Reduced reduce_one(const Volume& v, const FieldRows& g, const Placed<Order>& p, const V4& scale)
{
    Reduced out;
    if (unclamped(g, p)) {
        const Placed<Order>* q = &p;
        reduce_inside<Order, 1>(g, &q, scale, &out);
        return out;
    }
    const std::size_t sy = std::size_t(v.nx), sz = std::size_t(v.nx) * std::size_t(v.ny);
    std::size_t ix[4], iy[4], iz[4];
    for (int k = 0; k < 4; ++k) {
        ix[k] = std::size_t(std::clamp<long>(p.x0 + k, 0, v.nx - 1));
        iy[k] = std::size_t(std::clamp<long>(p.y0 + k, 0, v.ny - 1)) * sy;
        iz[k] = std::size_t(std::clamp<long>(p.z0 + k, 0, v.nz - 1)) * sz;
    }
    const float* d = v.data.data();
    const Placed<Order>* q = &p;
#ifdef __AVX__
    if (v.nx >= 4) {
        // Each row still one load: the four samples from where the clamped ones start (at most
        // nx - 4), put in place by one permutation.
        const long x0 = std::clamp<long>(p.x0, 0, v.nx - 4);
        const __m128i perm = _mm_setr_epi32(int(long(ix[0]) - x0), int(long(ix[1]) - x0), int(long(ix[2]) - x0), int(long(ix[3]) - x0));
        reduce<Order, 1>([&](int, int c, int b) { return (V4)_mm256_cvtps_pd(_mm_permutevar_ps(_mm_loadu_ps(d + iz[c] + iy[b] + x0), perm)); }, &q, scale,
                         &out);
        return out;
    }
#endif
    reduce<Order, 1>(
        [&](int, int c, int b) {
            const float* row = d + iz[c] + iy[b];
            return V4{row[ix[0]], row[ix[1]], row[ix[2]], row[ix[3]]};
        },
        &q, scale, &out);
    return out;
}

#if defined(__AVX2__) && defined(__FMA__)
// Two points inside the grid in the halves of AVX-512 registers: point 0's rows in the low four
// lanes, point 1's in the high four, so each instruction does what reduce_inside<Order, 2> does
// with two. Every lane's operations are reduce's, in its order (a fused multiply-add is the same
// operation at either width), and the last step along x is reduce's own on each half: the same
// bits as one point at a time (the batch test in tests/test_bspline.cpp compares them on machines
// that have AVX-512). Used only where the processor has it (avx512_pairs, asked once at start):
// the build stays x86-64-v3. On this project's 2-core VM: +5.5% texels/s on 1 thread, +9% on 2.
#define HOMOTEX_TARGET_512 __attribute__((target("avx512f"), always_inline)) inline
// (GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd and warn about it: its bug 105593.)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
namespace z {
HOMOTEX_TARGET_512 __m512d two(double a, double b) { return _mm512_insertf64x4(_mm512_set1_pd(a), _mm256_set1_pd(b), 1); }
HOMOTEX_TARGET_512 __m512d rows(const float* a, const float* b)
{
    return _mm512_cvtps_pd(_mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(a)), _mm_loadu_ps(b), 1));
}
HOMOTEX_TARGET_512 __m512d fma(__m512d a, __m512d b, __m512d c) { return _mm512_fmadd_pd(a, b, c); }
HOMOTEX_TARGET_512 V4 half(__m512d x, int h) { return (V4)(h == 0 ? _mm512_castpd512_pd256(x) : _mm512_extractf64x4_pd(x, 1)); }
}   // namespace z

template <int Order>
__attribute__((target("avx512f"))) void reduce_pair_512(const FieldRows& g, const Placed<Order>* const* p, const V4& scale, Reduced* out)
{
    const std::ptrdiff_t sy = g.sy, sz = g.sz;
    const float* corner[2];
    for (int n = 0; n < 2; ++n) corner[n] = g.at(p[n]->x0, p[n]->y0, p[n]->z0);
    const AxisWeights &y0 = p[0]->by, &y1 = p[1]->by, &z0 = p[0]->bz, &z1 = p[1]->bz;
    __m512d wy[4], dy[4], ddy[4];
    for (int k = 0; k < 4; ++k) {
        wy[k] = z::two(y0.w[k], y1.w[k]);
        if constexpr (Order >= 1) dy[k] = z::two(y0.d[k], y1.d[k]);
        if constexpr (Order >= 2) ddy[k] = z::two(y0.dd[k], y1.dd[k]);
    }
    const __m512d zero = _mm512_setzero_pd();
    __m512d r = zero, ry = zero, rz = zero, ryy = zero, ryz = zero, rzz = zero;
#pragma GCC unroll 4
    for (int c = 0; c < 4; ++c) {
        const std::ptrdiff_t o = std::ptrdiff_t(c) * sz;
        const __m512d q0 = z::rows(corner[0] + o, corner[1] + o), q1 = z::rows(corner[0] + o + sy, corner[1] + o + sy),
                      q2 = z::rows(corner[0] + o + 2 * sy, corner[1] + o + 2 * sy), q3 = z::rows(corner[0] + o + 3 * sy, corner[1] + o + 3 * sy);
        const __m512d wz = z::two(z0.w[c], z1.w[c]);
        const __m512d pw = z::fma(wy[3], q3, z::fma(wy[2], q2, z::fma(wy[1], q1, _mm512_mul_pd(wy[0], q0))));
        r = z::fma(wz, pw, r);
        if constexpr (Order >= 1) {
            const __m512d dz = z::two(z0.d[c], z1.d[c]);
            const __m512d py = z::fma(dy[3], q3, z::fma(dy[2], q2, z::fma(dy[1], q1, _mm512_mul_pd(dy[0], q0))));
            ry = z::fma(wz, py, ry);
            rz = z::fma(dz, pw, rz);
            if constexpr (Order >= 2) {
                const __m512d ddz = z::two(z0.dd[c], z1.dd[c]);
                const __m512d pyy = z::fma(ddy[3], q3, z::fma(ddy[2], q2, z::fma(ddy[1], q1, _mm512_mul_pd(ddy[0], q0))));
                ryy = z::fma(wz, pyy, ryy);
                ryz = z::fma(dz, py, ryz);
                rzz = z::fma(ddz, pw, rzz);
            }
        }
    }
    for (int n = 0; n < 2; ++n) {
        const AxisWeights& wx = p[n]->bx;
        const V4 a = z::half(r, n), ay = z::half(ry, n), az = z::half(rz, n);
        if constexpr (Order == 0) {
            out[n].v = V4{dot(a, wx.w), 0, 0, 0};
        } else {
            out[n].v = dots(a, wx.w, a, wx.d, ay, wx.w, az, wx.w) * scale;
            if constexpr (Order >= 2) {
                const V4 ayy = z::half(ryy, n), ayz = z::half(ryz, n), azz = z::half(rzz, n);
                out[n].e = dots(a, wx.dd, ayy, wx.w, azz, wx.w, ay, wx.d);
                out[n].o = dots(az, wx.d, ayz, wx.w, az, wx.d, ayz, wx.w);
            }
        }
    }
}
#pragma GCC diagnostic pop
#undef HOMOTEX_TARGET_512
const bool avx512_pairs = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") != 0;
}();
#endif

// The evaluations of n <= 16 points, in pairs where both are inside the grid: out[i] is what
// reduce_one(place(x[i])) gives, bit for bit.
template <int Order>
inline void reduce_many(const Volume& v, const FieldRows& g, const Vec3& inv_spacing, const Vec3* x, std::size_t n, Reduced* out)
{
    const V4 scale = {1, inv_spacing.x(), inv_spacing.y(), inv_spacing.z()};
    Placed<Order> p[16];
    const Placed<Order>* inside[16];
    std::size_t at[16], m = 0;
    for (std::size_t i = 0; i < n; ++i) {
        place<Order>(v, inv_spacing, x[i], p[i]);
        if (unclamped(g, p[i]))
            inside[m] = &p[i], at[m++] = i;
        else
            out[i] = reduce_one<Order>(v, g, p[i], scale);
    }
    std::size_t k = 0;
    for (; k + 2 <= m; k += 2) {
        Reduced r[2];
#if defined(__AVX2__) && defined(__FMA__)
        if (avx512_pairs)
            reduce_pair_512<Order>(g, inside + k, scale, r);
        else
#endif
            reduce_inside<Order, 2>(g, inside + k, scale, r);
        out[at[k]] = r[0];
        out[at[k + 1]] = r[1];
    }
    if (k < m) reduce_inside<Order, 1>(g, inside + k, scale, out + at[k]);
}

inline Mat3 hessian(const Reduced& r, const Vec3& is)
{
    Mat3 h;
    h(0, 0) = r.e[0] * is.x() * is.x();
    h(1, 1) = r.e[1] * is.y() * is.y();
    h(2, 2) = r.e[2] * is.z() * is.z();
    h(0, 1) = h(1, 0) = r.e[3] * is.x() * is.y();
    h(0, 2) = h(2, 0) = r.o[0] * is.x() * is.z();
    h(1, 2) = h(2, 1) = r.o[1] * is.y() * is.z();
    return h;
}
}   // namespace

BSplineWeights bspline_weights(double t)
{
    const AxisWeights a = weights<2>(t);
    BSplineWeights b;
    for (int k = 0; k < 4; ++k) b.w[k] = a.w[k], b.d[k] = a.d[k], b.dd[k] = a.dd[k];
    return b;
}

Field::Field(const Volume& v) : v_(v), inv_spacing_(v.spacing.cwiseInverse()) {}

Field::Field(const Volume& v, int pad) : v_(v), inv_spacing_(v.spacing.cwiseInverse()), pad_(pad)
{
    HOMOTEX_CHECK(pad >= 0, "Field: pad " + std::to_string(pad));
    if (pad > 0) padded_ = pad_edges(v, pad).data;   // (read with v's coordinates: rows())
}

namespace {
template <int Order>
inline FieldSample unpack(const Reduced& r, const Vec3& is)
{
    FieldSample s;
    s.value = r.v[0];
    if constexpr (Order >= 1) s.grad = Vec3(r.v[1], r.v[2], r.v[3]);
    if constexpr (Order >= 2) s.hess = hessian(r, is);
    return s;
}

// The separable evaluation shared by every query, carrying the derivatives up to Order (0: value,
// 1: and gradient, 2: and Hessian; fewer orders skip their multiply-adds). The four samples of a
// row along x are one vector (GCC's vector extension: one AVX register where the build allows,
// SSE2 pairs otherwise). The rows are weighted by fused multiply-adds where the build has them
// (x86-64-v3), plain multiplies and adds otherwise, in a fixed order either way (no
// reassociation): the same results on every machine of an instruction set (the two instruction
// sets' results differ in the last bits), and the same for a point alone or in a batch. Inside the
// grid (every one of the 4 x 4 x 4 samples unclamped, nearly every call) the rows are read straight
// from memory; at the border through clamped indices.
template <int Order>
inline FieldSample evaluate(const Volume& v, const FieldRows& g, const Vec3& is, const Vec3& x)
{
    Placed<Order> p;
    place<Order>(v, is, x, p);
    return unpack<Order>(reduce_one<Order>(v, g, p, V4{1, is.x(), is.y(), is.z()}), is);
}

// A batch in chunks of up to 16 points (the reductions' results on the stack).
template <int Order, class Emit>
inline void evaluate_many(const Volume& v, const FieldRows& g, const Vec3& is, std::span<const Vec3> x, const Emit& emit)
{
    constexpr std::size_t chunk = 16;
    Reduced r[chunk];
    for (std::size_t at = 0; at < x.size(); at += chunk) {
        const std::size_t n = std::min(chunk, x.size() - at);
        reduce_many<Order>(v, g, is, x.data() + at, n, r);
        for (std::size_t i = 0; i < n; ++i) emit(at + i, r[i]);
    }
}
}   // namespace

FieldRows Field::rows() const
{
    const std::ptrdiff_t p = pad_, sy = std::ptrdiff_t(v_.nx) + 2 * p, sz = sy * (std::ptrdiff_t(v_.ny) + 2 * p);
    const float* origin = pad_ > 0 ? padded_.data() + p * sz + p * sy + p : v_.data.data();
    return FieldRows{origin, pad_ > 0 ? sy : v_.nx, pad_ > 0 ? sz : std::ptrdiff_t(v_.nx) * v_.ny, pad_, v_.nx, v_.ny, v_.nz};
}

FieldSample Field::sample(const Vec3& x) const { return evaluate<2>(v_, rows(), inv_spacing_, x); }
FieldSample Field::value_gradient(const Vec3& x) const { return evaluate<1>(v_, rows(), inv_spacing_, x); }
double Field::value(const Vec3& x) const { return evaluate<0>(v_, rows(), inv_spacing_, x).value; }

void Field::sample(std::span<const Vec3> x, std::span<FieldSample> out) const
{
    HOMOTEX_CHECK(out.size() == x.size(), "Field::sample: " + std::to_string(x.size()) + " points, " + std::to_string(out.size()) + " results");
    evaluate_many<2>(v_, rows(), inv_spacing_, x, [&](std::size_t i, const Reduced& r) { out[i] = unpack<2>(r, inv_spacing_); });
}

void Field::value_gradient(std::span<const Vec3> x, std::span<double> value, std::span<Vec3> grad) const
{
    HOMOTEX_CHECK(value.size() == x.size() && grad.size() == x.size(), "Field::value_gradient: " + std::to_string(x.size()) + " points");
    evaluate_many<1>(v_, rows(), inv_spacing_, x, [&](std::size_t i, const Reduced& r) {
        value[i] = r.v[0];
        grad[i] = Vec3(r.v[1], r.v[2], r.v[3]);
    });
}

void for_field_slices_at_voxels(const Volume& v, int k0, int k1, const std::function<void(int, const float*)>& f)
{
    const std::size_t nx = std::size_t(v.nx), ny = std::size_t(v.ny), slice = nx * ny;
    if (k0 >= k1 || slice == 0) return;
    auto filter3 = [](const float* a, const float* b, const float* c, float* dst, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) dst[i] = float((double(a[i]) + 4.0 * double(b[i]) + double(c[i])) / 6.0);
    };
    std::vector<float> xrows(slice), xy[3], g(slice);
    int key[3] = {-1, -1, -1};
    // Slice s filtered along x (within rows), then y (rows j-1, j, j+1), in slot s % 3.
    auto filtered = [&](int s) -> const float* {
        std::vector<float>& out = xy[s % 3];
        if (key[s % 3] == s) return out.data();
        key[s % 3] = s;
        out.resize(slice);
        for (std::size_t j = 0; j < ny; ++j) {
            const float* r = &v.data[std::size_t(s) * slice + j * nx];
            float* d = &xrows[j * nx];
            if (nx == 1) {
                d[0] = r[0];
                continue;
            }
            d[0] = float((5.0 * double(r[0]) + double(r[1])) / 6.0);
            filter3(r, r + 1, r + 2, d + 1, nx - 2);
            d[nx - 1] = float((double(r[nx - 2]) + 5.0 * double(r[nx - 1])) / 6.0);
        }
        for (std::size_t j = 0; j < ny; ++j) {
            const std::size_t jm = j > 0 ? j - 1 : 0, jp = j + 1 < ny ? j + 1 : ny - 1;
            filter3(&xrows[jm * nx], &xrows[j * nx], &xrows[jp * nx], &out[j * nx], nx);
        }
        return out.data();
    };
    for (int k = k0; k < k1; ++k) {
        // (In this order: the slots the three hold are distinct, so none is overwritten in use.)
        const float* a = filtered(std::max(k - 1, 0));
        const float* b = filtered(k);
        const float* c = filtered(std::min(k + 1, v.nz - 1));
        filter3(a, b, c, g.data(), slice);
        f(k, g.data());
    }
}

Volume sample_field_at_voxels(const Volume& v)
{
    Volume out;   // (v's description, not a copy of its samples)
    out.nx = v.nx, out.ny = v.ny, out.nz = v.nz;
    out.origin = v.origin;
    out.spacing = v.spacing;
    out.units = v.units;
    out.axes = v.axes;
    out.data.resize(v.data.size());
    const std::size_t slice = std::size_t(v.nx) * std::size_t(v.ny);
    tbb::parallel_for(tbb::blocked_range<int>(0, v.nz, 8), [&](const tbb::blocked_range<int>& r) {
        for_field_slices_at_voxels(v, r.begin(), r.end(), [&](int k, const float* G) { std::copy(G, G + slice, &out.data[std::size_t(k) * slice]); });
    });
    return out;
}

}   // namespace homotex
