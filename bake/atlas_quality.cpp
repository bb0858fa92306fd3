#include "bake/atlas_quality.h"

#include "core/mapping_analysis.h"

#include <Eigen/Dense>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace homotex {

namespace {
Eigen::Vector2d corner(const Atlas& a, std::size_t t, int k) { return {a.corners[6 * t + 2 * k], a.corners[6 * t + 2 * k + 1]}; }
}  // namespace

std::vector<double> texel_density_ratios(const Mesh& m, const Atlas& atlas)
{
    std::vector<double> r;
    r.reserve(m.triangle_count());
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        double worst = 1;
        for (int k = 0; k < 3; ++k) {
            const double l3 = (mesh_vertex(m, m.indices[3 * t + std::size_t((k + 1) % 3)]) - mesh_vertex(m, m.indices[3 * t + std::size_t(k)])).norm() / atlas.texel_size;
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

SeamStats measure_seams(const Mesh& m, const Atlas& atlas, const std::vector<Image>& pages, const Box* grid)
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
    // Bilinear on the texels as a PNG stores them (8-bit levels).
    auto sample8 = [](const Image& page, double x, double y, double* out) {
        x = std::clamp(x - 0.5, 0.0, double(page.width - 1));
        y = std::clamp(y - 0.5, 0.0, double(page.height - 1));
        const int x0 = std::min(int(x), page.width - 1), y0 = std::min(int(y), page.height - 1);
        const int x1 = std::min(x0 + 1, page.width - 1), y1 = std::min(y0 + 1, page.height - 1);
        const double fx = x - x0, fy = y - y0;
        auto q = [](float v) { return std::round(std::clamp(v, 0.f, 1.f) * 255.f); };
        for (int k = 0; k < std::min(3, page.channels); ++k)
            out[k] = (q(page.at(x0, y0)[k]) * (1 - fx) + q(page.at(x1, y0)[k]) * fx) * (1 - fy) + (q(page.at(x0, y1)[k]) * (1 - fx) + q(page.at(x1, y1)[k]) * fx) * fy;
    };
    const std::vector<std::int64_t> nb = edge_neighbours(m);
    // Per block of triangles, in order, so the samples do not depend on the thread count.
    const std::size_t block = 4096, nblocks = (m.triangle_count() + block - 1) / block;
    std::vector<std::vector<double>> diffs(nblocks);
    std::vector<long> edges(nblocks, 0), rims(nblocks, 0);
    tbb::parallel_for(std::size_t(0), nblocks, [&](std::size_t bi) {
        for (std::size_t t = bi * block; t < std::min(m.triangle_count(), (bi + 1) * block); ++t)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
                if (nb[3 * t + k] <= std::int64_t(t)) continue;   // each edge once, boundaries not at all
                const auto u = std::size_t(nb[3 * t + k]);
                int ua = 0, ub = 0;
                while (m.indices[3 * u + ua] != a) ++ua;
                while (m.indices[3 * u + ub] != b) ++ub;
                const Eigen::Vector2d ta = corner(atlas, t, k), tb = corner(atlas, t, (k + 1) % 3), va = corner(atlas, u, ua), vb = corner(atlas, u, ub);
                const std::uint32_t ct = atlas.triangle_chart[t], cu = atlas.triangle_chart[u];
                if (ct == cu && ta == va && tb == vb) continue;   // continuous: not a seam
                if (on_face(mesh_vertex(m, a), mesh_vertex(m, b))) {
                    ++rims[bi];
                    continue;
                }
                const Image& pt = pages[std::size_t(atlas.charts[ct].page)];
                const Image& pu = pages[std::size_t(atlas.charts[cu].page)];
                const int n = std::max(2, int(std::ceil((mesh_vertex(m, b) - mesh_vertex(m, a)).norm() / atlas.texel_size)));
                ++edges[bi];
                for (int j = 0; j < n; ++j) {
                    const double f = (j + 0.5) / n;
                    const Eigen::Vector2d x = ta + f * (tb - ta), y = va + f * (vb - va);
                    double c1[3] = {0, 0, 0}, c2[3] = {0, 0, 0};
                    sample8(pt, x.x(), x.y(), c1);
                    sample8(pu, y.x(), y.y(), c2);
                    diffs[bi].push_back(std::max({std::abs(c1[0] - c2[0]), std::abs(c1[1] - c2[1]), std::abs(c1[2] - c2[2])}));
                }
            }
    });
    SeamStats s;
    std::vector<double> d;
    for (std::size_t bi = 0; bi < nblocks; ++bi) {
        s.edges += edges[bi];
        s.rim_edges += rims[bi];
        d.insert(d.end(), diffs[bi].begin(), diffs[bi].end());
    }
    s.samples = long(d.size());
    if (!d.empty()) {
        s.max = *std::max_element(d.begin(), d.end());
        s.p99 = percentile(d, 99);
        s.median = percentile(d, 50);
    }
    return s;
}

double utilization(const Atlas& atlas, long inside_texels)
{
    double total = 0;
    for (const auto& [w, h] : atlas.pages) total += double(w) * double(h);
    return total > 0 ? double(inside_texels) / total : 0;
}

}  // namespace homotex
