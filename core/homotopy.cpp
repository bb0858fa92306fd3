// docs/mapping.md §5. The 1:3 homotopy is written in closed form over the unit's own coordinate u, with the
// turning points at a = 1/Su and b = a(1+t); this is the paper's Equation 4, S = 3/(3-2t), without
// inverting it. The arithmetic is kernel::homotopy (core/mapping_kernel.h), shared with the
// baker's lanes.
#include "core/homotopy.h"

#include "core/error.h"
#include "core/mapping_kernel.h"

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
    return kernel::homotopy(w, S);
}

}   // namespace homotex
