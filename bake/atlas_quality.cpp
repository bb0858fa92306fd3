#include "bake/atlas_quality.h"

#include "core/mapping_analysis.h"

#include <Eigen/Dense>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace homotex {

namespace {
Eigen::Vector2d corner(const Atlas& a, std::size_t t, int k) { return {a.corners[6 * t + 2 * k], a.corners[6 * t + 2 * k + 1]}; }
}   // namespace

std::vector<double> texel_density_ratios(const Mesh& m, const Atlas& atlas)
{
    std::vector<double> r;
    r.reserve(m.triangle_count());
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        double worst = 1;
        for (int k = 0; k < 3; ++k) {
            const double l3 = (mesh_vertex(m, m.indices[3 * t + std::size_t((k + 1) % 3)]) - mesh_vertex(m, m.indices[3 * t + std::size_t(k)])).norm() /
                atlas.texel_size;
            const double l2 = (corner(atlas, t, (k + 1) % 3) - corner(atlas, t, k)).norm();
            if (l3 < 0.5) continue;   // below half a texel, the float corners (1/2048 texel at 4096) dominate
            const double q = l2 / l3;
            if (std::abs(q - 1) > std::abs(worst - 1)) worst = q;
        }
        r.push_back(worst);
    }
    return r;
}

Color sample_page(const Image& page, double x, double y)
{
    x = std::clamp(x - 0.5, 0.0, double(page.width - 1));
    y = std::clamp(y - 0.5, 0.0, double(page.height - 1));
    const int x0 = std::min(int(x), page.width - 1), y0 = std::min(int(y), page.height - 1);
    const int x1 = std::min(x0 + 1, page.width - 1), y1 = std::min(y0 + 1, page.height - 1);
    const double fx = x - x0, fy = y - y0;
    Color c{0, 0, 0, 1};
    for (int k = 0; k < std::min(page.channels, 4); ++k)
        c[std::size_t(k)] = float((page.at(x0, y0)[k] * (1 - fx) + page.at(x1, y0)[k] * fx) * (1 - fy) +
                                  (page.at(x0, y1)[k] * (1 - fx) + page.at(x1, y1)[k] * fx) * fy);
    return c;
}

namespace {
// The sRGB transfer (core/image.h) both ways by tables: decoding an 8-bit level; encoding a linear value to the 8-bit
// level a viewer stores (exact: the level whose interval holds it) or to a continuous one (4096
// steps, linearly interpolated: within a hundredth of a level).
struct Srgb {
    std::array<double, 256> lin{};   // level -> linear
    std::array<double, 256> upper{};   // linear values below upper[i] round to level <= i
    std::array<double, 4097> enc{};   // linear i / 4096 -> sRGB in levels
    std::vector<std::uint8_t> guess;   // linear i / 65536 -> the level of its cell's low end
    Srgb() : guess(65537)
    {
        for (int i = 0; i < 256; ++i) {
            lin[std::size_t(i)] = srgb_to_linear(i / 255.0);
            upper[std::size_t(i)] = i == 255 ? 2.0 : srgb_to_linear((i + 0.5) / 255.0);
        }
        for (int i = 0; i <= 4096; ++i) enc[std::size_t(i)] = 255 * linear_to_srgb(i / 4096.0);
        for (int i = 0, l = 0; i <= 65536; ++i) {
            while (l < 255 && upper[std::size_t(l)] <= i / 65536.0) ++l;
            guess[std::size_t(i)] = std::uint8_t(l);
        }
    }
    // The level whose rounding interval holds v (ties up): from the table's guess, stepped up
    // while v reaches the next interval (a cell of the table spans at most a few levels near 0).
    std::uint8_t level(double v) const
    {
        v = std::clamp(v, 0.0, 1.0);
        int l = guess[std::size_t(v * 65536)];
        while (l < 255 && upper[std::size_t(l)] <= v) ++l;
        return std::uint8_t(l);
    }
    double encode(double v) const
    {
        const double x = std::clamp(v, 0.0, 1.0) * 4096;
        const int i = std::min(int(x), 4095);
        return enc[std::size_t(i)] + (x - i) * (enc[std::size_t(i + 1)] - enc[std::size_t(i)]);
    }
};

// One level of a page as a viewer holds it: 8-bit sRGB levels, up to 3 channels.
struct Level {
    int width = 0, height = 0, channels = 0;
    std::vector<std::uint8_t> q;
    std::uint8_t at(int x, int y, int c) const { return q[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * std::size_t(channels) + std::size_t(c)]; }
};

// The 8-bit level a PNG stores for v: round(clamp(v, 0, 1) * 255) (v >= 0, so half up).
inline std::uint8_t quantize(float v) { return std::uint8_t(int(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f)); }

// The next mip level as viewers build it: each texel the mean of the 2 x 2 below it (the last row
// or column repeated on odd sizes), averaged in linear light, stored as 8-bit sRGB again. `at`
// gives the level below's 8-bit samples (level 0: the page's floats, quantized as stored).
template <class At>
Level half(int width, int height, int channels, const At& at, const Srgb& srgb)
{
    Level h{std::max(1, width / 2), std::max(1, height / 2), channels, {}};
    h.q.resize(std::size_t(h.width) * std::size_t(h.height) * std::size_t(h.channels));
    tbb::parallel_for(0, h.height, [&](int y) {
        const int y0 = std::min(2 * y, height - 1), y1 = std::min(2 * y + 1, height - 1);
        for (int x = 0; x < h.width; ++x) {
            const int x0 = std::min(2 * x, width - 1), x1 = std::min(2 * x + 1, width - 1);
            for (int c = 0; c < h.channels; ++c) {
                const double sum = srgb.lin[at(x0, y0, c)] + srgb.lin[at(x1, y0, c)] + srgb.lin[at(x0, y1, c)] + srgb.lin[at(x1, y1, c)];
                h.q[(std::size_t(y) * std::size_t(h.width) + std::size_t(x)) * std::size_t(h.channels) + std::size_t(c)] = srgb.level(sum / 4);
            }
        }
    });
    return h;
}

// Bilinear at level-0 texel position (x, y) on a level of width x height texels, `scale` level-0
// texels to one (texel centres at i + 0.5), in linear light, returned as sRGB in 8-bit units: what
// a viewer shows there. `at` gives the level's 8-bit samples.
template <class At>
void sample_level(int width, int height, int channels, double scale, const At& at, double x, double y, const Srgb& srgb, double* out)
{
    x = std::clamp(x / scale - 0.5, 0.0, double(width - 1));
    y = std::clamp(y / scale - 0.5, 0.0, double(height - 1));
    const int x0 = std::min(int(x), width - 1), y0 = std::min(int(y), height - 1);
    const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
    const double fx = x - x0, fy = y - y0;
    const auto& lin = srgb.lin;
    for (int c = 0; c < 3; ++c) {
        if (c >= channels) {
            out[c] = 0;
            continue;
        }
        const double v = (lin[at(x0, y0, c)] * (1 - fx) + lin[at(x1, y0, c)] * fx) * (1 - fy) + (lin[at(x0, y1, c)] * (1 - fx) + lin[at(x1, y1, c)] * fx) * fy;
        out[c] = srgb.encode(v);
    }
}

SeamFigures figures(std::vector<double>& d, long edges)
{
    SeamFigures f;
    f.edges = edges;
    f.samples = long(d.size());
    if (!d.empty()) {
        f.max = *std::max_element(d.begin(), d.end());
        f.p99 = percentile(d, 99);
        f.median = percentile(d, 50);
    }
    return f;
}
}   // namespace

std::vector<SeamEdge> seam_edges(const Mesh& m, const Atlas& atlas, const Box* grid, long* rims)
{
    // On one face of the grid's box, to a millionth of its size (the vertices are floats).
    auto on_face = [&](const Vec3& a, const Vec3& b) {
        if (!grid) return false;
        for (int ax = 0; ax < 3; ++ax) {
            const double tol = 1e-6 * std::max(1.0, grid->size().maxCoeff());
            for (const double f : {grid->lo[ax], grid->hi[ax]})
                if (std::abs(a[ax] - f) <= tol && std::abs(b[ax] - f) <= tol) return true;
        }
        return false;
    };
    const std::vector<std::int64_t> nb = edge_neighbours(m);
    std::vector<SeamEdge> out;
    long rim = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
            if (nb[3 * t + k] <= std::int64_t(t)) continue;   // each edge once, boundaries not at all
            const auto u = std::size_t(nb[3 * t + k]);
            int ua = 0, ub = 0;
            while (m.indices[3 * u + ua] != a) ++ua;
            while (m.indices[3 * u + ub] != b) ++ub;
            SeamEdge e;
            e.t = t, e.u = u;
            e.a0 = corner(atlas, t, k), e.a1 = corner(atlas, t, (k + 1) % 3), e.b0 = corner(atlas, u, ua), e.b1 = corner(atlas, u, ub);
            const std::uint32_t ct = atlas.triangle_chart[t], cu = atlas.triangle_chart[u];
            if (ct == cu && e.a0 == e.b0 && e.a1 == e.b1) continue;   // continuous: not a seam
            const Vec3 A = mesh_vertex(m, a), B = mesh_vertex(m, b);
            if (on_face(A, B)) {
                ++rim;
                continue;
            }
            e.pa = atlas.charts[ct].page, e.pb = atlas.charts[cu].page;
            e.length = (B - A).norm();
            e.border = ct != cu;
            out.push_back(e);
        }
    if (rims) *rims = rim;
    return out;
}

SeamStats measure_seams(const Mesh& m, const Atlas& atlas, const std::vector<Image>& pages, const Box* grid)
{
    static const Srgb srgb;
    // Every page at levels 1 and 2 (level 0: the page itself, quantized where it is read).
    static_assert(seam_levels == 3);
    std::vector<std::array<Level, 2>> mips(pages.size());
    for (std::size_t p = 0; p < pages.size(); ++p) {
        const Image& pg = pages[p];
        const int ch = std::min(3, pg.channels);
        mips[p][0] = half(
            pg.width, pg.height, ch, [&](int x, int y, int c) { return quantize(pg.at(x, y)[c]); }, srgb);
        const Level& l1 = mips[p][0];
        mips[p][1] = half(
            l1.width, l1.height, ch, [&](int x, int y, int c) { return l1.at(x, y, c); }, srgb);
    }
    auto sample = [&](int page, int level, double x, double y, double* out) {
        if (level == 0) {
            const Image& pg = pages[std::size_t(page)];
            return sample_level(
                pg.width, pg.height, std::min(3, pg.channels), 1.0, [&](int i, int j, int c) { return quantize(pg.at(i, j)[c]); }, x, y, srgb, out);
        }
        const Level& l = mips[std::size_t(page)][std::size_t(level - 1)];
        sample_level(
            l.width, l.height, l.channels, std::ldexp(1.0, level), [&](int i, int j, int c) { return l.at(i, j, c); }, x, y, srgb, out);
    };
    SeamStats s;
    const std::vector<SeamEdge> edges = seam_edges(m, atlas, grid, &s.rim_edges);
    // Per block of edges, in order, so the samples do not depend on the thread count.
    const std::size_t block = 2048, nblocks = (edges.size() + block - 1) / block;
    struct Block {
        std::array<std::vector<double>, seam_levels> all;   // per level, every seam sample
        std::vector<double> borders, cracks;   // level 0 by kind
    };
    std::vector<Block> blocks(nblocks);
    tbb::parallel_for(std::size_t(0), nblocks, [&](std::size_t bi) {
        Block& B = blocks[bi];
        for (std::size_t i = bi * block; i < std::min(edges.size(), (bi + 1) * block); ++i) {
            const SeamEdge& e = edges[i];
            const int n = std::max(2, int(std::ceil(e.length / atlas.texel_size)));
            for (int j = 0; j < n; ++j) {
                const double f = (j + 0.5) / n;
                const Eigen::Vector2d x = e.a0 + f * (e.a1 - e.a0), y = e.b0 + f * (e.b1 - e.b0);
                for (int l = 0; l < seam_levels; ++l) {
                    double c1[3], c2[3];
                    sample(e.pa, l, x.x(), x.y(), c1);
                    sample(e.pb, l, y.x(), y.y(), c2);
                    const double d = std::max({std::abs(c1[0] - c2[0]), std::abs(c1[1] - c2[1]), std::abs(c1[2] - c2[2])});
                    B.all[std::size_t(l)].push_back(d);
                    if (l == 0) (e.border ? B.borders : B.cracks).push_back(d);
                }
            }
        }
    });
    std::array<std::vector<double>, seam_levels> all;
    std::vector<double> borders, cracks;
    for (const Block& B : blocks) {
        for (int l = 0; l < seam_levels; ++l) all[std::size_t(l)].insert(all[std::size_t(l)].end(), B.all[std::size_t(l)].begin(), B.all[std::size_t(l)].end());
        borders.insert(borders.end(), B.borders.begin(), B.borders.end());
        cracks.insert(cracks.end(), B.cracks.begin(), B.cracks.end());
    }
    const long border_edges = long(std::count_if(edges.begin(), edges.end(), [](const SeamEdge& e) { return e.border; }));
    s.edges = long(edges.size());
    for (int l = 0; l < seam_levels; ++l) s.levels[std::size_t(l)] = figures(all[std::size_t(l)], s.edges);
    s.borders = figures(borders, border_edges);
    s.cracks = figures(cracks, s.edges - border_edges);
    s.samples = s.levels[0].samples;
    s.median = s.levels[0].median;
    s.p99 = s.levels[0].p99;
    s.max = s.levels[0].max;
    return s;
}

double utilization(const Atlas& atlas, long inside_texels)
{
    const double total = double(page_texels(atlas));
    return total > 0 ? double(inside_texels) / total : 0;
}

}   // namespace homotex
