// MATH.md §5. The 1:3 homotopy is written in closed form over the unit's own coordinate u, with the
// turning points at a = 1/Su and b = a(1+t); this is the paper's Equation 4, S = 3/(3-2t), without
// inverting it.
#include "core/homotopy.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace homotex {

int homotopy_level(double S, double* units)
{
    if (S <= 2.0) {
        if (units) *units = 1;
        return 0;
    }
    int n = 1;
    double top = 6.0, K = 2.0;   // level n spans [2*3^(n-1), 2*3^n] with K = 2*3^(n-1)
    while (S > top) {
        ++n;
        K = top;
        top *= 3.0;
    }
    if (units) *units = K;
    return n;
}

double homotopy(double w, double S)
{
    HOMOTEX_CHECK(std::isfinite(S) && S >= 0, "S = " + std::to_string(S));
    w = std::clamp(w, 0.0, 1.0);
    double K = 1;
    if (homotopy_level(S, &K) == 0) return S * std::min(w, 1.0 - w);

    const double x = w * K;
    double k = std::floor(x);
    if (k >= K) k = K - 1;   // w = 1 belongs to the last unit
    double u = x - k;
    if (k - 2.0 * std::floor(0.5 * k) == 1.0) u = 1.0 - u;   // odd unit (exact for integral k; fmod is a library call)
    const double Su = S / K;          // in [1, 3]
    const double t = (Su - 1.0) / 2.0;
    // With us = u Su the turning points a = 1/Su and b = a (1 + t) are us = 1 and us = 1 + t, and
    // the three legs u Su, 1 - (u - a) Su, (1 - t) + (u - b) Su are us, 2 - us, us - 2t: the same
    // mapping without waiting for 1/Su.
    const double us = u * Su;
    const double h = us <= 1.0 ? us : us <= 1.0 + t ? 2.0 - us : us - 2.0 * t;
    return std::clamp(h, 0.0, 1.0);   // rounding only: the exact value is in [0,1]
}

}  // namespace homotex
