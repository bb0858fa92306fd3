#include "core/fill.h"

#include <algorithm>
#include <vector>

namespace homotex {

Volume fill_cavities(const Volume& v, double iso, Inside inside, FillReport* report)
{
    Volume out = v;
    const bool greater = inside == Inside::greater;
    const auto [lo, hi] = std::minmax_element(v.data.begin(), v.data.end());
    const double extreme = greater ? double(*lo) : double(*hi);
    const double air = extreme + 0.25 * (iso - extreme);
    auto outside = [&](float x) { return greater ? x < iso : x > iso; };
    auto is_air = [&](float x) { return greater ? x < air : x > air; };
    const double span = greater ? double(*hi) - iso : iso - double(*lo);
    const float raised = float(greater ? iso + 0.01 * span : iso - 0.01 * span);

    // 0: not reached, 1: air reached from the border, 2..: rim steps from it.
    std::vector<std::uint8_t> ext(v.size(), 0);
    std::vector<std::size_t> front, next;
    for (int k = 0; k < v.nz; ++k)
        for (int j = 0; j < v.ny; ++j)
            for (int i = 0; i < v.nx; ++i)
                if (i == 0 || j == 0 || k == 0 || i == v.nx - 1 || j == v.ny - 1 || k == v.nz - 1) {
                    const std::size_t n = v.index(i, j, k);
                    if (is_air(v.data[n])) ext[n] = 1, front.push_back(n);
                }
    const std::size_t sy = std::size_t(v.nx), sz = std::size_t(v.nx) * std::size_t(v.ny);
    auto neighbours = [&](std::size_t n, auto&& f) {
        const int i = int(n % sy), j = int((n / sy) % std::size_t(v.ny)), k = int(n / sz);
        if (i > 0) f(n - 1);
        if (i < v.nx - 1) f(n + 1);
        if (j > 0) f(n - sy);
        if (j < v.ny - 1) f(n + sy);
        if (k > 0) f(n - sz);
        if (k < v.nz - 1) f(n + sz);
    };
    // The air, depth first.
    std::vector<std::size_t> stack = front;
    std::vector<std::size_t> all_air;
    while (!stack.empty()) {
        const std::size_t n = stack.back();
        stack.pop_back();
        all_air.push_back(n);
        neighbours(n, [&](std::size_t m) {
            if (!ext[m] && is_air(v.data[m])) ext[m] = 1, stack.push_back(m);
        });
    }
    // The rim: two breadth-first steps into the remaining outside samples.
    front = std::move(all_air);
    for (std::uint8_t step = 2; step <= 3; ++step) {
        next.clear();
        for (const std::size_t n : front)
            neighbours(n, [&](std::size_t m) {
                if (!ext[m] && outside(v.data[m])) ext[m] = step, next.push_back(m);
            });
        std::swap(front, next);
    }
    FillReport r;
    r.air_level = air;
    for (std::size_t n = 0; n < v.size(); ++n) {
        if (!outside(v.data[n])) continue;
        if (ext[n]) {
            ++r.exterior;
        } else {
            out.data[n] = raised;
            ++r.filled;
        }
    }
    if (report) *report = r;
    return out;
}

}  // namespace homotex
