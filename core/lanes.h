// Arithmetic written once for one double and for four at a time (D4, GCC's vector extension: one
// AVX register where the build allows, two SSE2 ones otherwise).
// The mapping's kernels (core/mapping_kernel.h) are templates over the number type; the scalar
// functions instantiate them with double, the baker with D4, and since every operation here is
// the same IEEE operation lane by lane, the two give the same bits.
#pragma once

#include <cmath>
#include <cstdint>

#ifdef __AVX__
#include <immintrin.h>
#endif

namespace homotex::lanes {

constexpr int width = 4;
using D4 = double __attribute__((vector_size(32)));
using M4 = std::int64_t __attribute__((vector_size(32)));   // a comparison's result: all ones or zero per lane

// m ? a : b, lane by lane.
inline double select(bool m, double a, double b) { return m ? a : b; }
inline D4 select(M4 m, D4 a, D4 b) { return m ? a : b; }

inline bool both(bool a, bool b) { return a && b; }
inline M4 both(M4 a, M4 b) { return a & b; }
inline bool either(bool a, bool b) { return a || b; }
inline M4 either(M4 a, M4 b) { return a | b; }

inline bool invert(bool m) { return !m; }
inline M4 invert(M4 m) { return ~m; }

inline bool any(bool m) { return m; }
inline bool any(M4 m)
{
    std::int64_t r = 0;
    for (int l = 0; l < width; ++l) r |= m[l];
    return r != 0;
}

// std::abs: the sign bit cleared (so -0 gives +0, as std::abs does).
inline double abs(double x) { return std::abs(x); }
inline D4 abs(D4 x)
{
    constexpr std::int64_t mask = 0x7fffffffffffffff;
    return (D4)((M4)x & mask);
}

// std::min, std::max and std::clamp as the standard writes them ((b < a) ? b : a, ...), so ties
// and signed zeros come out as they do there.
template <class T>
inline T min(T a, T b)
{
    return select(b < a, b, a);
}
template <class T>
inline T max(T a, T b)
{
    return select(a < b, b, a);
}
template <class T>
inline T clamp(T v, T lo, T hi)
{
    return select(v < lo, lo, select(hi < v, hi, v));
}

inline double sqrt(double x) { return std::sqrt(x); }
inline D4 sqrt(D4 x)
{
#ifdef __AVX__
    return (D4)_mm256_sqrt_pd((__m256d)x);
#else
    D4 r;
    for (int l = 0; l < width; ++l) r[l] = std::sqrt(x[l]);
    return r;
#endif
}

inline double floor(double x) { return std::floor(x); }
inline D4 floor(D4 x)
{
#ifdef __AVX__
    return (D4)_mm256_floor_pd((__m256d)x);
#else
    D4 r;
    for (int l = 0; l < width; ++l) r[l] = std::floor(x[l]);
    return r;
#endif
}

// A constant of the number type: the double itself, or it in every lane.
template <class T>
inline T splat(double x)
{
    if constexpr (sizeof(T) == sizeof(double))
        return x;
    else
        return T{} + x;
}

}   // namespace homotex::lanes
