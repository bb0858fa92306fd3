// docs/mapping.md §5: every listed property of h(w, S), and the paper's worked example.
#include "core/homotopy.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace homotex;

namespace {
const std::vector<double> kS = {0, 0.3, 1, 1.7, 2, 2.5, 4, 5.99, 6, 6.01, 8.5, 12, 17.9, 18, 18.1, 40, 54, 100, 161.9, 162, 500};
}

TEST_CASE("the paper's worked example: h(0.75, 8.5) = 0.7083 in level 2", "[homotopy]")
{
    double K = 0;
    CHECK(homotopy_level(8.5, &K) == 2);
    CHECK(K == 6);   // unit index floor(0.75 * 6) = 4, u = 0.5, Su = 8.5 / 6
    CHECK(homotopy(0.75, 8.5) == Approx(0.5 * 8.5 / 6).epsilon(1e-12));
    CHECK(homotopy(0.75, 8.5) == Approx(0.7083).margin(5e-5));
}

TEST_CASE("levels: 0 up to 2, then n for 2*3^(n-1) <= S <= 2*3^n", "[homotopy]")
{
    double K = 0;
    CHECK(homotopy_level(0) == 0);
    CHECK(homotopy_level(2) == 0);
    CHECK(homotopy_level(2.0001, &K) == 1);
    CHECK(K == 2);
    CHECK(homotopy_level(6) == 1);
    CHECK(homotopy_level(6.0001, &K) == 2);
    CHECK(K == 6);
    CHECK(homotopy_level(18) == 2);
    CHECK(homotopy_level(54.5, &K) == 4);
    CHECK(K == 54);
}

TEST_CASE("h is 0 at both ends of the wall, symmetric, and in [0,1]", "[homotopy]")
{
    for (double S : kS) {
        CHECK(homotopy(0, S) == 0);
        CHECK(homotopy(1, S) == Approx(0).margin(1e-12));
        for (double w = 0; w <= 1; w += 1.0 / 997) {
            const double h = homotopy(w, S);
            CHECK(h >= 0);
            CHECK(h <= 1);
            CHECK(h == Approx(homotopy(1 - w, S)).margin(1e-9));
        }
    }
}

TEST_CASE("|dh/dw| = S everywhere but at the turning points", "[homotopy]")
{
    for (double S : kS) {
        if (S == 0) continue;
        const double dw = 1e-7;
        int checked = 0, folds = 0;
        for (double w = 0.0005; w < 1 - dw; w += 1.0 / 4999) {
            const double d1 = (homotopy(w + dw, S) - homotopy(w, S)) / dw;
            const double d0 = (homotopy(w, S) - homotopy(w - dw, S)) / dw;
            if (std::abs(std::abs(d1) - std::abs(d0)) > 1e-3 * S || d1 * d0 < 0) {
                ++folds;   // a turning point lies within dw
                continue;
            }
            CHECK(std::abs(d1) == Approx(S).epsilon(1e-5));
            ++checked;
        }
        CHECK(checked > 4900);
        CHECK(folds < 12);
    }
}

TEST_CASE("h is continuous in w and jointly continuous in S, across level boundaries", "[homotopy]")
{
    // Continuity in w: no jump larger than the slope allows.
    for (double S : kS) {
        const double dw = 1e-6;
        double worst = 0;
        for (double w = 0; w + dw <= 1; w += 1.0 / 3001) worst = std::max(worst, std::abs(homotopy(w + dw, S) - homotopy(w, S)));
        CHECK(worst <= S * dw * (1 + 1e-6) + 1e-12);
    }
    // Continuity in S at and around each level boundary 2*3^n, and at generic S.
    for (double S0 : {2.0, 6.0, 18.0, 54.0, 162.0, 3.3, 9.7, 27.1}) {
        double worst = 0;
        for (double w = 0; w <= 1; w += 1.0 / 1009) worst = std::max(worst, std::abs(homotopy(w, S0 * (1 + 1e-9)) - homotopy(w, S0 * (1 - 1e-9))));
        CHECK(worst < 1e-6);
    }
    // At S = 2*3^n both levels give the same mirrored tiling of 2*3^n instances: h = frac-mirror(w S).
    for (double S : {2.0, 6.0, 18.0, 54.0}) {
        for (double w = 0; w <= 1; w += 1.0 / 997) {
            const double x = std::fmod(w * S, 2.0);
            const double mirror = x <= 1 ? x : 2 - x;
            CHECK(homotopy(w, S) == Approx(mirror).margin(1e-9));
        }
    }
}

TEST_CASE("S = 0 paints the pattern's zero point, level 0 is S min(w, 1-w)", "[homotopy]")
{
    for (double w = 0; w <= 1; w += 0.1) {
        CHECK(homotopy(w, 0) == 0);
        CHECK(homotopy(w, 1.5) == Approx(1.5 * std::min(w, 1 - w)).margin(1e-15));
    }
}
