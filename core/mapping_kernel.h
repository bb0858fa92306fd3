// The arithmetic of docs/mapping.md §2-5 once, as templates over the number type T (double, or the four
// lanes of lanes::D4): the frame from a field sample (§2), the exit wall (§3), the instance counts
// (§4) and the homotopy (§5). frame_from_sample, wall_hit, wall_ratios and homotopy (core/)
// instantiate them with double; map_lanes (core/mapping_lanes.h) with D4, for the baker's
// batches of texels. Branches are selections (both sides computed, one kept), so the lanes can
// take different branches; results are the same bits either way.
//
// Internal to core/: callers use the functions named above.
#pragma once

#include "core/lanes.h"

#include <limits>

namespace homotex::kernel {

using lanes::select;

// §2: N, the shape operator W, an orthonormal tangent pair (T1 from the gradient, T2 = N x T1) and
// dN along each, from the gradient g and the symmetric Hessian H (row-major 3x3) of a field
// sample. sign: +1 for Inside::greater, -1 for less. |g| > 0 (the caller checks).
template <class T>
struct FrameOut {
    T N[3], W[3][3], T1[3], T2[3], dN1[3], dN2[3];
};

template <class T>
inline T squared_norm(const T v[3])
{
    return (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2];
}

// T1 for a normal along v (any length, not zero): e - N (N . e) normalised, e the axis least
// aligned with v (the first of equals), written as (|v|^2 e - v_e v) / sqrt(|v|^2 (|v|^2 - v_e^2)),
// so it needs neither N nor |v| first.
template <class T>
inline void first_tangent(const T v[3], T T1[3])
{
    const T v2 = squared_norm(v);
    const T ax = lanes::abs(v[0]), ay = lanes::abs(v[1]), az = lanes::abs(v[2]);
    const auto least_y = ay < ax, z_of_y = az < ay, z_of_x = az < ax;
    const auto is_z = lanes::either(lanes::both(least_y, z_of_y), lanes::both(lanes::invert(least_y), z_of_x));
    const auto is_y = lanes::both(least_y, lanes::invert(is_z));
    const auto is_x = lanes::both(lanes::invert(least_y), lanes::invert(is_z));
    const T vl = select(is_z, v[2], select(is_y, v[1], v[0]));
    const T s = lanes::splat<T>(1.0) / lanes::sqrt(v2 * (v2 - vl * vl));
    const T t[3] = {select(is_x, v2 - vl * v[0], -vl * v[0]), select(is_y, v2 - vl * v[1], -vl * v[1]), select(is_z, v2 - vl * v[2], -vl * v[2])};
    for (int c = 0; c < 3; ++c) T1[c] = t[c] * s;
}

template <class T>
inline void frame(const T g[3], const T H[3][3], double sign, FrameOut<T>& o)
{
    const T g2 = squared_norm(g);
    const T k = lanes::splat<T>(-sign) / lanes::sqrt(g2);
    for (int c = 0; c < 3; ++c) o.N[c] = k * g[c];
    // (I - N N^T) H as H - N (N^T H).
    T NtH[3];
    for (int j = 0; j < 3; ++j) NtH[j] = (o.N[0] * H[0][j] + o.N[1] * H[1][j]) + o.N[2] * H[2][j];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) o.W[i][j] = k * (H[i][j] - o.N[i] * NtH[j]);
    first_tangent(g, o.T1);
    o.T2[0] = o.N[1] * o.T1[2] - o.N[2] * o.T1[1];
    o.T2[1] = o.N[2] * o.T1[0] - o.N[0] * o.T1[2];
    o.T2[2] = o.N[0] * o.T1[1] - o.N[1] * o.T1[0];
    for (int i = 0; i < 3; ++i) {
        o.dN1[i] = (o.W[i][0] * o.T1[0] + o.W[i][1] * o.T1[1]) + o.W[i][2] * o.T1[2];
        o.dN2[i] = (o.W[i][0] * o.T2[0] + o.W[i][1] * o.T2[1]) + o.W[i][2] * o.T2[2];
    }
}

// §3: the exit wall of the ray P + lambda N from the box [lo, hi]: the smallest lambda over the
// axes with N_j != 0 (ties to the lower axis), its axis (0, 1, 2) and sign, the hit, and the wall
// coordinates (w_a, w_b) in [0, 1]. Where N is zero, lambda is infinite (the caller checks).
template <class T>
struct WallOut {
    T axis, sign, best, lambda, hit[3], w[2];
};

template <class T>
inline void wall(const double lo[3], const double hi[3], const T P[3], const T N[3], WallOut<T>& o)
{
    const T inf = lanes::splat<T>(std::numeric_limits<double>::infinity());
    o.best = inf;
    o.axis = lanes::splat<T>(2);
    o.sign = lanes::splat<T>(1);
    const T zero = lanes::splat<T>(0);
    for (int j = 0; j < 3; ++j) {
        const auto up = N[j] > zero;
        const T lam = select(N[j] != zero, (select(up, lanes::splat<T>(hi[j]), lanes::splat<T>(lo[j])) - P[j]) / N[j], inf);
        const auto better = lam < o.best;
        o.best = select(better, lam, o.best);
        o.axis = select(better, lanes::splat<T>(j), o.axis);
        o.sign = select(better, select(up, lanes::splat<T>(1), lanes::splat<T>(-1)), o.sign);
    }
    o.lambda = lanes::max(zero, o.best);
    for (int c = 0; c < 3; ++c) {
        const auto on = o.axis == lanes::splat<T>(c);
        o.hit[c] = select(on, select(o.sign > zero, lanes::splat<T>(hi[c]), lanes::splat<T>(lo[c])), P[c] + o.lambda * N[c]);
    }
    // Wall axes: X -> (y, z), Y -> (x, z), Z -> (x, y).
    const auto ax = o.axis == zero, az = o.axis == lanes::splat<T>(2);
    const T ha = select(ax, o.hit[1], o.hit[0]), hb = select(az, o.hit[1], o.hit[2]);
    const T loa = select(ax, lanes::splat<T>(lo[1]), lanes::splat<T>(lo[0])), lob = select(az, lanes::splat<T>(lo[1]), lanes::splat<T>(lo[2]));
    const T Fa = select(ax, lanes::splat<T>(hi[1] - lo[1]), lanes::splat<T>(hi[0] - lo[0])),
            Fb = select(az, lanes::splat<T>(hi[1] - lo[1]), lanes::splat<T>(hi[2] - lo[2]));
    o.w[0] = lanes::clamp((ha - loa) / Fa, zero, lanes::splat<T>(1));
    o.w[1] = lanes::clamp((hb - lob) / Fb, zero, lanes::splat<T>(1));
}

// §4: the Jacobian J of the hit over an orthonormal tangent pair T1, T2 (with dN1, dN2 along
// them), and from it R and S with the clamp. J is row-major: J[0] = (dHit_a / dT1, dHit_a / dT2).
template <class T>
struct RatiosOut {
    T J[2][2], R[2], S[2];
    decltype(T{} < T{}) clamped;
};

template <class T>
inline void ratios(const double lo[3], const double hi[3], const WallOut<T>& h, const T N[3], const T T1[3], const T T2[3], const T dN1[3], const T dN2[3],
                   double density, double eps, RatiosOut<T>& o)
{
    const T zero = lanes::splat<T>(0);
    const auto ax = h.axis == zero, ay = h.axis == lanes::splat<T>(1), az = h.axis == lanes::splat<T>(2);
    // Component i (the exit axis), a and b of a vector.
    auto at_i = [&](const T v[3]) { return select(ax, v[0], select(ay, v[1], v[2])); };
    auto at_a = [&](const T v[3]) { return select(ax, v[1], v[0]); };
    auto at_b = [&](const T v[3]) { return select(az, v[1], v[2]); };
    const T inv_Ni = lanes::splat<T>(1.0) / at_i(N);
    const T Na = at_a(N), Nb = at_b(N);
    auto dhit = [&](const T t[3], const T dn[3], T& Ha, T& Hb) {
        const T dlam = (-at_i(t) - h.lambda * at_i(dn)) * inv_Ni;
        Ha = (at_a(t) + dlam * Na) + h.lambda * at_a(dn);
        Hb = (at_b(t) + dlam * Nb) + h.lambda * at_b(dn);
    };
    dhit(T1, dN1, o.J[0][0], o.J[1][0]);
    dhit(T2, dN2, o.J[0][1], o.J[1][1]);
    const T det = o.J[0][0] * o.J[1][1] - o.J[1][0] * o.J[0][1];
    const T adet = lanes::abs(det);
    // |adj(J) e_k|: adj(J) = (J11, -J01; -J10, J00).
    const T na[2] = {lanes::sqrt(o.J[1][1] * o.J[1][1] + (-o.J[1][0]) * (-o.J[1][0])), lanes::sqrt((-o.J[0][1]) * (-o.J[0][1]) + o.J[0][0] * o.J[0][0])};
    const T F[2] = {select(ax, lanes::splat<T>(hi[1] - lo[1]), lanes::splat<T>(hi[0] - lo[0])),
                    select(az, lanes::splat<T>(hi[1] - lo[1]), lanes::splat<T>(hi[2] - lo[2]))};
    const T lim[2] = {lanes::splat<T>(eps) * na[0], lanes::splat<T>(eps) * na[1]};
    o.clamped = lanes::either(adet <= lim[0], adet <= lim[1]);
    for (int k = 0; k < 2; ++k) {
        const T den = lanes::max(adet, lim[k]);
        const auto pos = den > zero;
        const T Dlen = select(pos, na[k] / den, lanes::splat<T>(1.0 / eps));   // |D_k| = |J^-1 e_k|
        o.R[k] = select(pos, den / na[k], lanes::splat<T>(eps));   // 1 / Dlen, not waiting for it
        o.S[k] = (F[k] * lanes::splat<T>(density)) * Dlen;
    }
}

// §5: h(w, S) for S >= 0 (the caller checks), w clamped into [0, 1].
template <class T>
inline T homotopy(T w, T S)
{
    const T zero = lanes::splat<T>(0), one = lanes::splat<T>(1);
    w = lanes::clamp(w, zero, one);
    const auto level0 = S <= lanes::splat<T>(2);
    const T h0 = S * lanes::min(w, one - w);
    // Level n >= 1 spans [2*3^(n-1), 2*3^n] with K = 2*3^(n-1) units.
    T top = lanes::splat<T>(6), K = lanes::splat<T>(2);
    for (auto more = S > top; lanes::any(more); more = S > top) {
        K = select(more, top, K);
        top = select(more, top * lanes::splat<T>(3), top);
    }
    const T x = w * K;
    T k = lanes::floor(x);
    k = select(k >= K, K - one, k);   // w = 1 belongs to the last unit
    T u = x - k;
    u = select(k - lanes::splat<T>(2) * lanes::floor(lanes::splat<T>(0.5) * k) == one, one - u, u);   // odd unit
    const T Su = S / K;   // in [1, 3]
    const T t = (Su - one) / lanes::splat<T>(2);
    // With us = u Su the turning points a = 1/Su and b = a (1 + t) are us = 1 and us = 1 + t, and
    // the three legs u Su, 1 - (u - a) Su, (1 - t) + (u - b) Su are us, 2 - us, us - 2t.
    const T us = u * Su;
    const T h = select(us <= one, us, select(us <= one + t, lanes::splat<T>(2) - us, us - lanes::splat<T>(2) * t));
    return select(level0, h0, lanes::clamp(h, zero, one));   // the clamp: rounding only
}

}   // namespace homotex::kernel
