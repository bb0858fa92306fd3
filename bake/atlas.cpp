// build_atlas: the triangles laid out in charts (conformal disks first, then unfolding), the
// charts turned and packed onto pages; the algorithms are in atlas_conformal.cpp,
// atlas_unfold.cpp and atlas_pack.cpp, their stages declared in atlas_stages.h.
#include "bake/atlas.h"

#include "bake/atlas_stages.h"
#include "core/error.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

namespace homotex {

namespace atlas_detail {

AtlasOptions limited_radii(const AtlasOptions& opt)
{
    AtlasOptions o = opt;
    o.chart_radius = std::min(o.chart_radius, 0.5 * (opt.max_texture - 2 * opt.gutter - 2) - 1);
    o.disk_radius = std::min(o.disk_radius, 0.9 * o.chart_radius);   // a disk laid out stays within half a page of its seed
    return o;
}

}   // namespace atlas_detail

namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

// Every triangle's corners on its chart's page (chart-local texels plus the chart's place).
void place_corners(Atlas& at, const std::vector<Eigen::Vector2d>& uv)
{
    for (std::size_t ci = 0; ci < at.charts.size(); ++ci) {
        const Chart& c = at.charts[ci];
        for (const std::uint32_t t : c.triangles) {
            at.triangle_chart[t] = std::uint32_t(ci);
            for (int k = 0; k < 3; ++k) {
                at.corners[6 * t + 2 * k] = float(uv[3 * t + k].x() + c.x);
                at.corners[6 * t + 2 * k + 1] = float(uv[3 * t + k].y() + c.y);
            }
        }
    }
}

// Edges: continuous where both sides share the chart and both corners' positions.
void count_edges(const Mesh& m, const std::vector<std::int64_t>& nb, Atlas& at)
{
    const std::size_t nt = m.triangle_count();
    for (std::size_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            const std::int64_t u = nb[3 * t + k];
            if (u < std::int64_t(t)) continue;   // each edge once (and boundary edges not at all)
            const std::uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
            auto corner = [&](std::size_t tri, std::uint32_t v) {
                int j = 0;
                while (m.indices[3 * tri + j] != v) ++j;
                return std::pair{at.corners[6 * tri + 2 * j], at.corners[6 * tri + 2 * j + 1]};
            };
            const bool same = at.triangle_chart[t] == at.triangle_chart[std::size_t(u)] && corner(t, a) == corner(std::size_t(u), a) &&
                corner(t, b) == corner(std::size_t(u), b);
            (same ? at.unfolded_edges : at.seam_edges) += 1;
        }
}

}   // namespace

// The directed edges sorted, and each edge's reverse looked up.
std::vector<std::int64_t> edge_neighbours(const Mesh& m)
{
    const std::size_t nt = m.triangle_count();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> directed(3 * nt);
    auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; };
    tbb::parallel_for(std::size_t(0), nt, [&](std::size_t t) {
        for (std::size_t k = 0; k < 3; ++k) directed[3 * t + k] = {key(m.indices[3 * t + k], m.indices[3 * t + (k + 1) % 3]), std::uint32_t(t)};
    });
    tbb::parallel_sort(directed.begin(), directed.end());
    std::vector<std::int64_t> nb(3 * nt, -1);
    tbb::parallel_for(std::size_t(0), nt, [&](std::size_t t) {
        for (std::size_t k = 0; k < 3; ++k) {
            const std::uint64_t rev = key(m.indices[3 * t + (k + 1) % 3], m.indices[3 * t + k]);
            const auto it = std::lower_bound(directed.begin(), directed.end(), std::pair{rev, std::uint32_t(0)});
            if (it != directed.end() && it->first == rev && it->second != t) nb[3 * t + k] = it->second;
        }
    });
    return nb;
}

PlaneTriangle::PlaneTriangle(const Eigen::Vector2d* q)
{
    for (int k = 0; k < 3; ++k) q_[k] = q[k];
    for (int k = 0; k < 3; ++k) {
        const V2 a = q[(k + 1) % 3], e = q[(k + 2) % 3] - a;   // the edge opposite corner k
        const double len = e.norm();
        n_[k] = len > 0 ? V2(-e.y() / len, e.x() / len) : V2(0, 0);   // inward for counter-clockwise
        c_[k] = -n_[k].dot(a);
        h_[k] = n_[k].dot(q[k]) + c_[k];
    }
}

double surface_area(const Mesh& m)
{
    double a = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const V3 p0 = mesh_vertex(m, m.indices[3 * t]), p1 = mesh_vertex(m, m.indices[3 * t + 1]), p2 = mesh_vertex(m, m.indices[3 * t + 2]);
        a += 0.5 * (p1 - p0).cross(p2 - p0).norm();
    }
    return a;
}

Atlas build_atlas(const Mesh& m, const AtlasOptions& opt, const std::string& source)
{
    using namespace atlas_detail;
    HOMOTEX_CHECK(opt.texel_size > 0 && opt.gutter >= 1 && opt.max_texture > 2 * opt.gutter, "atlas options");
    const std::size_t nt = m.triangle_count();
    if (nt == 0) throw InputError(source, "no triangles to lay out");
    const std::vector<std::int64_t> nb = edge_neighbours(m);
    ChartLayout lay{m, nb, std::vector<std::int64_t>(nt, -1), std::vector<Eigen::Vector2d>(3 * nt)};
    Atlas at;
    at.texel_size = opt.texel_size;
    at.gutter = opt.gutter;
    at.triangle_chart.resize(nt);
    at.corners.resize(6 * nt);
    std::size_t done = 0;
    conformal_charts(lay, opt, at.charts, done);
    unfold_charts(lay, opt, at.charts, done);
    orient_charts(at.charts, lay.uv, opt.gutter);
    pack_charts(at, lay.uv, opt, source);
    place_corners(at, lay.uv);
    count_edges(m, nb, at);
    if (opt.progress) opt.progress(1);
    return at;
}

}   // namespace homotex
