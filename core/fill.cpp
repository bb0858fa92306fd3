#include "core/fill.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace homotex {

namespace {

// The rim: outside samples up to this many 6-connected steps from the air are kept as exterior.
constexpr int rim_steps = 2;
// The air level lies this fraction of the way from the outside medium's value to iso.
constexpr double air_fraction = 0.25;

}   // namespace

double outside_medium(const Volume& v, double iso, Inside inside)
{
    const bool greater = inside == Inside::greater;
    const FaceRays rays(v);
    std::vector<std::vector<float>> found(rays.lines());
    auto reaches = [&](float x) { return greater ? x >= iso : x <= iso; };
    rays.for_each_walk(reaches, [&](std::size_t l, const FaceRays::Walk& walk) {
        for (int r = 0; r < rays.rays(l); ++r) {
            float back[rim_steps + 1] = {};
            for (int t = 0; t < walk.count[std::size_t(r)]; ++t) {
                const float x = walk.at(r, t);
                if (reaches(x)) {
                    if (t >= rim_steps) found[l].push_back(back[(t - rim_steps) % (rim_steps + 1)]);
                    break;
                }
                back[t % (rim_steps + 1)] = x;
            }
        }
    });
    std::vector<float> all;
    for (const auto& f : found) all.insert(all.end(), f.begin(), f.end());
    if (all.empty()) {
        const auto [lo, hi] = std::minmax_element(v.data.begin(), v.data.end());
        return greater ? double(*lo) : double(*hi);
    }
    auto mid = all.begin() + std::ptrdiff_t(all.size() / 2);
    std::nth_element(all.begin(), mid, all.end());
    return double(*mid);
}

Volume fill_cavities(const Volume& v, double iso, Inside inside, FillReport* report)
{
    Volume out = v;
    const bool greater = inside == Inside::greater;
    const auto [lo, hi] = std::minmax_element(v.data.begin(), v.data.end());
    const double next_to_surface = outside_medium(v, iso, inside);
    const double air = next_to_surface + air_fraction * (iso - next_to_surface);
    auto outside = [&](float x) { return greater ? x < iso : x > iso; };
    auto is_air = [&](float x) { return greater ? x < air : x > air; };
    const double span = greater ? double(*hi) - iso : iso - double(*lo);
    const float raised = float(greater ? iso + 0.01 * span : iso - 0.01 * span);

    // 0: not reached, 1: air reached from the border, 2..: rim steps from it. The walks carry each
    // sample's (i, j, k), packed in as many bits as each axis needs (at most 64 in all for a grid
    // that fits in memory), so finding its neighbours takes no division.
    std::vector<std::uint8_t> ext(v.size(), 0);
    using Packed = std::uint64_t;
    const int jshift = std::bit_width(unsigned(v.nx)), kshift = jshift + std::bit_width(unsigned(v.ny));
    const Packed imask = (Packed(1) << jshift) - 1, jmask = (Packed(1) << (kshift - jshift)) - 1;
    const Packed jstep = Packed(1) << jshift, kstep = Packed(1) << kshift;
    auto pack = [&](int i, int j, int k) { return Packed(i) | Packed(j) << jshift | Packed(k) << kshift; };
    std::vector<Packed> front;
    for (int k = 0; k < v.nz; ++k)
        for (int j = 0; j < v.ny; ++j)
            for (int i = 0; i < v.nx; ++i)
                if (i == 0 || j == 0 || k == 0 || i == v.nx - 1 || j == v.ny - 1 || k == v.nz - 1) {
                    const std::size_t n = v.index(i, j, k);
                    if (is_air(v.data[n])) ext[n] = 1, front.push_back(pack(i, j, k));
                }
    // f(index, packed) for each of the sample's 6 neighbours in the grid.
    const std::size_t sy = std::size_t(v.nx), sz = std::size_t(v.nx) * std::size_t(v.ny);
    auto neighbours = [&](Packed c, auto&& f) {
        const int i = int(c & imask), j = int(c >> jshift & jmask), k = int(c >> kshift);
        const std::size_t n = v.index(i, j, k);
        if (i > 0) f(n - 1, c - 1);
        if (i < v.nx - 1) f(n + 1, c + 1);
        if (j > 0) f(n - sy, c - jstep);
        if (j < v.ny - 1) f(n + sy, c + jstep);
        if (k > 0) f(n - sz, c - kstep);
        if (k < v.nz - 1) f(n + sz, c + kstep);
    };
    // The air, depth first, and the rim's first step on the way: the outside samples next to it
    // that are not air (so not samples the walk would take; no list of the air is kept for this).
    std::vector<Packed> stack = std::move(front);
    front.clear();
    while (!stack.empty()) {
        const Packed c = stack.back();
        stack.pop_back();
        neighbours(c, [&](std::size_t m, Packed cm) {
            if (ext[m]) return;
            if (is_air(v.data[m]))
                ext[m] = 1, stack.push_back(cm);
            else if (outside(v.data[m]))
                ext[m] = 2, front.push_back(cm);
        });
    }
    // The rim's second step.
    for (const Packed c : front)
        neighbours(c, [&](std::size_t m, Packed) {
            if (!ext[m] && outside(v.data[m])) ext[m] = 3;
        });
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

std::string outer_fill_caution(const FillReport& r)
{
    const std::size_t outside = r.filled + r.exterior;
    if (!(outside > 0 && double(r.filled) > 0.5 * double(outside))) return {};
    char s[320];
    std::snprintf(s, sizeof s,
                  "the outer surface filled %.0f%% of the samples outside the object as cavities the outside does not reach (air level %g); if the object "
                  "has no single outside, --surfaces all keeps every surface",
                  100.0 * double(r.filled) / double(outside), r.air_level);
    return s;
}

}   // namespace homotex
