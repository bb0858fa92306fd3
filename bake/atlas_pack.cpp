// Packing: each chart is turned so its principal axis runs along x and described by its mask (the
// texels within the gutter of its triangles), then per column by the first and last row the mask
// covers. Charts, tallest first, drop onto a skyline (per page column, the first free row) at the
// column offset where they come to rest lowest, so their outlines nest against each other. Charts
// at most gap_chart texels across come last and go first into a gap the others left (a place
// where every row of their mask finds free texels), else onto the skyline.
#include "bake/atlas_stages.h"

#include "core/error.h"
#include "core/huge_pages.h"
#include "core/memory.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

namespace homotex::atlas_detail {

namespace {

using V2 = Eigen::Vector2d;

// A chart's footprint for packing: the texels whose centre lies within the gutter of one of its
// triangles (the texels the bake writes), as rows of bits, and which triangle each belongs to.
struct Mask {
    int width = 0, height = 0, words = 0;
    std::vector<std::uint64_t> bits;   // row r: bits[r * words ..]
    std::vector<int> first, last;   // per row: first and last set column (first > last: empty)
    std::vector<std::int32_t> owner;   // per texel: the nearest triangle within the gutter, or -1
    std::size_t count = 0;
    const std::uint64_t* row(int r) const { return &bits[std::size_t(r) * std::size_t(words)]; }
};

Mask chart_mask(const std::vector<std::uint32_t>& tris, const std::vector<V2>& uv, int width, int height, double g)
{
    Mask mk;
    mk.width = width;
    mk.height = height;
    mk.words = (width + 63) / 64;
    mk.bits.assign(std::size_t(mk.words) * std::size_t(height), 0);
    mk.owner.assign(std::size_t(width) * std::size_t(height), -1);
    std::vector<float> dist(mk.owner.size(), std::numeric_limits<float>::max());
    auto set = [&](int x, int y) { mk.bits[std::size_t(y) * std::size_t(mk.words) + std::size_t(x / 64)] |= std::uint64_t(1) << (x % 64); };
    // Every texel whose centre is within distance `reach` of a triangle, with its index and the
    // triangle's layout, triangle by triangle in order.
    auto cover = [&](const std::uint32_t t, double reach, auto&& visit) {
        const V2* q = &uv[3 * t];
        const double x0 = std::min({q[0].x(), q[1].x(), q[2].x()}) - reach, x1 = std::max({q[0].x(), q[1].x(), q[2].x()}) + reach;
        const double y0 = std::min({q[0].y(), q[1].y(), q[2].y()}) - reach, y1 = std::max({q[0].y(), q[1].y(), q[2].y()}) + reach;
        const PlaneTriangle tri(q);
        for (int y = std::max(0, int(std::floor(y0 - 0.5))); y <= std::min(height - 1, int(std::ceil(y1 - 0.5))); ++y)
            for (int x = std::max(0, int(std::floor(x0 - 0.5))); x <= std::min(width - 1, int(std::ceil(x1 - 0.5))); ++x)
                visit(tri, x, y, std::size_t(y) * std::size_t(width) + std::size_t(x));
    };
    // The texels inside a triangle first: theirs is the first triangle holding them (distance 0,
    // ties to the earlier), whatever comes later. Then the gutters, for the texels inside none: the
    // nearest triangle, ties to the earlier, as if all had gone in one pass in triangle order.
    for (const std::uint32_t t : tris)
        cover(t, 0.0, [&](const PlaneTriangle& tri, int x, int y, std::size_t i) {
            double b[3];
            if (dist[i] == 0 || tri.distance(x + 0.5, y + 0.5, b, 0.0) > 0) return;
            set(x, y);
            dist[i] = 0;
            mk.owner[i] = std::int32_t(t);
        });
    for (const std::uint32_t t : tris)
        cover(t, g, [&](const PlaneTriangle& tri, int x, int y, std::size_t i) {
            if (dist[i] == 0) return;
            // Where an earlier triangle is nearer than this one's edge lines, this one cannot win
            // and the texel is in the mask already, so the edge lines' lower bound decides there;
            // the exact distance only where it can matter.
            double b[3];
            const double d = tri.distance(x + 0.5, y + 0.5, b, std::min(g, double(dist[i])));
            if (d > g) return;
            set(x, y);
            if (float(d) < dist[i]) {   // ties to the earlier triangle
                dist[i] = float(d);
                mk.owner[i] = std::int32_t(t);
            }
        });
    mk.first.assign(std::size_t(height), width);
    mk.last.assign(std::size_t(height), -1);
    for (int r = 0; r < height; ++r) {
        for (int x = 0; x < width; ++x)
            if (mk.row(r)[x / 64] >> (x % 64) & 1) {
                mk.first[std::size_t(r)] = std::min(mk.first[std::size_t(r)], x);
                mk.last[std::size_t(r)] = x;
                ++mk.count;
            }
    }
    return mk;
}

// The free texels of a page below a given height, for dropping small charts into the gaps the big
// ones leave: per texel, the length of the free (> 0) or taken (< 0) run that starts there, to the
// right. A mask fits where, in each of its rows, the span from its first to its last texel is free.
class GapFiller {
public:
    GapFiller(int width, int height)
        : width_(width), height_(height), taken_(std::size_t(width) * std::size_t(height), 0), run_(taken_.size()), longest_(std::size_t(height))
    {
        tbb::parallel_for(0, height, [&](int y) { update(y); });   // rows are independent
    }

    void occupy(const Mask& mk, int x0, int y0)
    {
        for (int r = 0; r < mk.height; ++r) {
            const int y = y0 + r;
            if (y >= height_ || mk.first[std::size_t(r)] > mk.last[std::size_t(r)]) continue;
            for (int x = mk.first[std::size_t(r)]; x <= mk.last[std::size_t(r)]; ++x) taken_[std::size_t(y) * std::size_t(width_) + std::size_t(x0 + x)] = 1;
            update(y, x0 + mk.first[std::size_t(r)], x0 + mk.last[std::size_t(r)]);
        }
    }

    // The first place where the mask fits wholly inside the page's height, rows scanned from the
    // row the last chart found (charts come largest first, so gaps fill from the top down), then
    // leftmost.
    std::optional<std::pair<int, int>> find(const Mask& mk)
    {
        int r0 = 0;
        while (r0 < mk.height && mk.first[std::size_t(r0)] > mk.last[std::size_t(r0)]) ++r0;
        if (r0 == mk.height) return std::nullopt;
        const int f0 = mk.first[std::size_t(r0)], len0 = mk.last[std::size_t(r0)] - f0 + 1;
        for (int i = 0; i + mk.height <= height_; ++i) {
            const int y = (i + hint_) % (height_ - mk.height + 1);   // from where the last chart went, then round
            if (longest_[std::size_t(y + r0)] < len0) continue;
            const std::int32_t* row = &run_[std::size_t(y + r0) * std::size_t(width_)];
            for (int x = 0; x < width_;) {
                const std::int32_t len = row[x];
                if (len >= len0 && x >= f0) {
                    const int x0 = x - f0;   // the mask's first row starts where the free run does
                    if (x0 + mk.width <= width_ && fits(mk, x0, y)) {
                        hint_ = y;
                        return std::pair{x0, y};
                    }
                }
                x += std::abs(len);
            }
        }
        return std::nullopt;
    }

private:
    bool fits(const Mask& mk, int x0, int y0) const
    {
        for (int r = 0; r < mk.height; ++r) {
            const int f = mk.first[std::size_t(r)], l = mk.last[std::size_t(r)];
            if (f > l) continue;
            if (run_[std::size_t(y0 + r) * std::size_t(width_) + std::size_t(x0 + f)] < l - f + 1) return false;
        }
        return true;
    }

    // Row y's runs again from column `to` leftwards: through `from` (the span just taken, which may
    // hold texels taken before), then as far as they change. `longest_` stays an upper bound (runs
    // only shrink).
    void update(int y, int from = -1, int to = -1)
    {
        const std::uint8_t* t = &taken_[std::size_t(y) * std::size_t(width_)];
        std::int32_t* r = &run_[std::size_t(y) * std::size_t(width_)];
        std::int32_t longest = 0;
        for (int x = to < 0 ? width_ - 1 : to; x >= 0; --x) {
            const bool same = x + 1 < width_ && t[x + 1] == t[x];
            const std::int32_t v = t[x] ? (same ? r[x + 1] - 1 : -1) : (same ? r[x + 1] + 1 : 1);
            if (x < from && v == r[x] && t[x]) break;   // left of a taken texel that did not change, nothing does
            r[x] = v;
            longest = std::max(longest, v);
        }
        if (from < 0) longest_[std::size_t(y)] = longest;
    }

    int width_, height_;
    std::vector<std::uint8_t> taken_;
    std::vector<std::int32_t> run_;
    std::vector<std::int32_t> longest_;   // per row: its longest free run
    int hint_ = 0;
};

}   // namespace

void orient_charts(std::vector<Chart>& charts, std::vector<V2>& uv, int gutter)
{
    tbb::parallel_for(std::size_t(0), charts.size(), [&](std::size_t ci) {   // each chart turns its own corners
        Chart& c = charts[ci];
        V2 mean = V2::Zero();
        for (const std::uint32_t t : c.triangles)
            for (int k = 0; k < 3; ++k) mean += uv[3 * t + k];
        mean /= double(3 * c.triangles.size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (const std::uint32_t t : c.triangles)
            for (int k = 0; k < 3; ++k) {
                const V2 d = uv[3 * t + k] - mean;
                cov += d * d.transpose();
            }
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
        V2 major = es.eigenvectors().col(1);
        if (!(major.norm() > 0)) major = V2(1, 0);
        if (major.x() < 0 || (major.x() == 0 && major.y() < 0)) major = -major;   // deterministic sign
        const Eigen::Matrix2d Rm = (Eigen::Matrix2d() << major.x(), major.y(), -major.y(), major.x()).finished();
        V2 lo = V2::Constant(std::numeric_limits<double>::max()), hi = -lo;
        for (const std::uint32_t t : c.triangles)
            for (int k = 0; k < 3; ++k) {
                V2& q = uv[3 * t + k];
                q = Rm * (q - mean);
                lo = lo.cwiseMin(q);
                hi = hi.cwiseMax(q);
            }
        const V2 shift = V2::Constant(gutter + 0.5) - lo;
        for (const std::uint32_t t : c.triangles)
            for (int k = 0; k < 3; ++k) uv[3 * t + k] += shift;
        c.width = int(std::ceil(hi.x() - lo.x() + 2 * gutter + 1));
        c.height = int(std::ceil(hi.y() - lo.y() + 2 * gutter + 1));
    });
}

void pack_charts(Atlas& at, const std::vector<V2>& uv, const AtlasOptions& opt, const std::string& source)
{
    std::vector<Mask> masks(at.charts.size());
    double reserved = 0;
    int widest = 0;
    for (const Chart& c : at.charts) {
        if (c.width > opt.max_texture || c.height > opt.max_texture) {
            std::ostringstream s;
            s << "triangle " << c.triangles[0] << " spans " << c.width << " x " << c.height << " texels with its gutter, more than a " << opt.max_texture
              << "-texel page; raise --texel-size or --max-texture";
            throw InputError(source, s.str());
        }
        widest = std::max(widest, c.width);
    }
    tbb::parallel_for(std::size_t(0), at.charts.size(), [&](std::size_t ci) {
        const Chart& c = at.charts[ci];
        masks[ci] = chart_mask(c.triangles, uv, c.width, c.height, opt.gutter);
    });
    for (const Mask& mk : masks) { reserved += double(mk.count); }

    // Page width: the power of two that holds the charts in about a square, at most max_texture.
    int width = 64;
    while (width < opt.max_texture && double(width) * width < reserved / 0.75) width *= 2;
    width = std::max(std::min(width, opt.max_texture), widest);

    // Skyline packing: per page column, the first row no chart has used below. Tallest first,
    // each chart drops onto the skyline at the column offset where it ends lowest, so its column
    // profile (first and last row its mask covers in every column) nests against the ones below.
    std::vector<std::vector<int>> lo(masks.size()), hi(masks.size());
    tbb::parallel_for(std::size_t(0), masks.size(), [&](std::size_t ci) {
        const Mask& mk = masks[ci];
        lo[ci].assign(std::size_t(mk.width), mk.height);
        hi[ci].assign(std::size_t(mk.width), -1);
        for (int r = 0; r < mk.height; ++r)
            for (int x = mk.first[std::size_t(r)]; x <= mk.last[std::size_t(r)]; ++x)
                if (mk.row(r)[x / 64] >> (x % 64) & 1) {
                    lo[ci][std::size_t(x)] = std::min(lo[ci][std::size_t(x)], r);
                    hi[ci][std::size_t(x)] = r;
                }
    });
    std::vector<std::size_t> order(at.charts.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return at.charts[a].height > at.charts[b].height; });
    std::vector<std::vector<int>> sky;
    std::vector<int> used;
    // Small charts, after the others: first into a gap the big charts left (GapFiller), else the skyline.
    const auto small = std::stable_partition(order.begin(), order.end(),
                                             [&](std::size_t ci) { return std::max(at.charts[ci].width, at.charts[ci].height) > opt.gap_chart; });
    const std::size_t first_small = std::size_t(small - order.begin());
    std::vector<GapFiller> gaps;
    std::vector<std::pair<int, int>> no_gap;   // sizes of charts that found no gap
    for (std::size_t n = 0; n < order.size(); ++n) {
        const std::size_t ci = order[n];
        Chart& c = at.charts[ci];
        const std::vector<int>&l = lo[ci], &h = hi[ci];
        if (n == first_small) {   // the big charts are placed: their pages' gaps, up to the rows in use
            for (std::size_t pg = 0; pg < sky.size(); ++pg) gaps.emplace_back(width, used[pg]);
            for (std::size_t k = 0; k < first_small; ++k)
                gaps[std::size_t(at.charts[order[k]].page)].occupy(masks[order[k]], at.charts[order[k]].x, at.charts[order[k]].y);
        }
        // A chart at least as wide and as tall as one that found no gap will hardly find one (gaps
        // only fill up): it goes straight to the skyline, so a full atlas is not searched again.
        const bool hopeless = std::any_of(no_gap.begin(), no_gap.end(),
                                          [&](const std::pair<int, int>& f) { return c.width >= f.first && c.height >= f.second; });
        if (n >= first_small && !hopeless) {
            bool placed = false;
            for (std::size_t pg = 0; pg < gaps.size() && !placed; ++pg)
                if (const auto xy = gaps[pg].find(masks[ci])) {
                    c.page = int(pg);
                    c.x = xy->first;
                    c.y = xy->second;
                    gaps[pg].occupy(masks[ci], c.x, c.y);
                    std::vector<int>& s = sky[pg];
                    for (int col = 0; col < c.width; ++col)
                        if (h[std::size_t(col)] >= 0) s[std::size_t(c.x + col)] = std::max(s[std::size_t(c.x + col)], c.y + h[std::size_t(col)] + 1);
                    placed = true;
                }
            if (placed) continue;
            no_gap.emplace_back(c.width, c.height);
        }
        // The chart's column profile for the skyline: its lowest row per column, or far above any
        // skyline where the column is empty (so it never decides), and its height, 0 when empty.
        std::vector<int> l_or_never(std::size_t(c.width));
        int profile_height = 0;
        for (int col = 0; col < c.width; ++col) {
            l_or_never[std::size_t(col)] = h[std::size_t(col)] >= 0 ? l[std::size_t(col)] : std::numeric_limits<int>::max() / 2;
            if (h[std::size_t(col)] >= 0) profile_height = std::max(profile_height, h[std::size_t(col)] + 1);
        }
        int best_page = -1, best_x = 0, best_y = 0, best_top = std::numeric_limits<int>::max();
        for (std::size_t pg = 0; best_page < 0; ++pg) {
            if (pg == sky.size()) {
                if (int(sky.size()) >= opt.max_pages) {
                    std::ostringstream s;
                    s << "the atlas needs more than " << opt.max_pages << " pages of " << opt.max_texture << " texels at texel size " << opt.texel_size
                      << "; raise --texel-size or --max-texture";
                    throw InputError(source, s.str());
                }
                sky.emplace_back(std::size_t(width), 0);
                used.push_back(0);
            }
            const int* s = sky[pg].data();
            for (int x = 0; x + c.width <= width; ++x) {
                // The lowest row the chart can drop to at column offset x, and its top there
                // (the profile's height above it). (No tests in the loop: it vectorises.)
                int y = 0;
                for (int col = 0; col < c.width; ++col) y = std::max(y, s[x + col] - l_or_never[std::size_t(col)]);
                const int top = profile_height > 0 ? y + profile_height : 0;
                if (top <= opt.max_texture && top < best_top) {
                    best_top = top;
                    best_x = x;
                    best_y = y;
                    best_page = int(pg);
                }
            }
        }
        std::vector<int>& s = sky[std::size_t(best_page)];
        for (int col = 0; col < c.width; ++col)
            if (h[std::size_t(col)] >= 0) s[std::size_t(best_x + col)] = std::max(s[std::size_t(best_x + col)], best_y + h[std::size_t(col)] + 1);
        used[std::size_t(best_page)] = std::max(used[std::size_t(best_page)], best_top);
        c.page = best_page;
        c.x = best_x;
        c.y = best_y;
        if (std::size_t(best_page) < gaps.size()) gaps[std::size_t(best_page)].occupy(masks[ci], c.x, c.y);
        if (opt.progress && n % 64 == 0) opt.progress(0.8 + 0.2 * double(n) / double(order.size()));
    }
    for (const int u : used) at.pages.push_back({width, std::min(opt.max_texture, (u + 3) / 4 * 4)});
    const std::uint64_t texels = page_texels(at);
    check_memory(source, texels * sizeof(std::int32_t),
                 "the atlas's owner maps (" + std::to_string(at.pages.size()) + " pages, " + std::to_string(texels) + " texels)");
    for (const auto& [w, h] : at.pages) {
        at.owner.emplace_back();
        reserve_huge(at.owner.back(), std::size_t(w) * std::size_t(h));
        at.owner.back().assign(std::size_t(w) * std::size_t(h), -1);
    }
    tbb::parallel_for(std::size_t(0), at.charts.size(), [&](std::size_t ci) {   // masks are disjoint
        const Chart& c = at.charts[ci];
        const Mask& mk = masks[ci];
        std::vector<std::int32_t>& page = at.owner[std::size_t(c.page)];
        for (int y = 0; y < mk.height; ++y)
            for (int x = 0; x < mk.width; ++x)
                if (const std::int32_t t = mk.owner[std::size_t(y) * std::size_t(mk.width) + std::size_t(x)]; t >= 0)
                    page[std::size_t(c.y + y) * std::size_t(width) + std::size_t(c.x + x)] = t;
    });
}

}   // namespace homotex::atlas_detail
