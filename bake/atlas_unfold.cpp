// Unfolding: a chart grows from its members (a conformal chart's, or one free triangle laid flat
// with its true edge lengths). Neighbours join nearest the seed first (by their shared edge's
// midpoint), each unfolded across the edge it shares with a chart triangle (its third corner placed
// by its two other edge lengths), so it keeps its exact shape and the texture is continuous across
// that edge. A neighbour is refused when it would land on or within the gutter of a chart triangle
// that shows a different part of the surface there: the two triangles' maps from the plane to
// space, compared at their corners, may differ by at most max_mismatch texels along the surface
// (overlaps are allowed only between triangles sharing a vertex, where the angles around it do not
// sum to 360 degrees). It is also refused when it turns too far from the seed's normal or reaches
// beyond the chart radius. Refused triangles seed charts of their own later.
#include "bake/atlas_stages.h"

#include "bake/atlas_geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace homotex::atlas_detail {

namespace {

struct Grower {
    const Mesh& m;
    const AtlasOptions& opt;
    const std::vector<std::int64_t>& nb;
    std::vector<std::int64_t>& chart_of;   // -1: free
    std::vector<V2>& uv;   // 3 per triangle, chart-local texels during growth

    // Per chart state.
    std::vector<std::uint32_t> members;
    std::vector<PlaneMap> maps;   // parallel to members
    PlaneGrid grid;   // slots parallel to members

    void add(std::uint32_t t, const V2* q, std::int64_t chart)
    {
        chart_of[t] = chart;
        for (int k = 0; k < 3; ++k) uv[3 * t + k] = q[k];
        V3 P[3];
        for (int k = 0; k < 3; ++k) P[k] = mesh_vertex(m, m.indices[3 * t + k]);
        members.push_back(t);
        maps.push_back(plane_map(P, q));
        grid.add(plane_box(q));
    }

    // Whether triangle t, laid out at q and joining across its edge with member `parent`, fits.
    bool fits(std::uint32_t t, const V2* q, std::uint32_t parent_slot)
    {
        V3 P[3];
        for (int k = 0; k < 3; ++k) P[k] = mesh_vertex(m, m.indices[3 * t + k]);
        const PlaneMap mt = plane_map(P, q);
        const double near = defaults::chart_reach(opt.gutter);
        return grid.near(plane_box(q), [&](std::uint32_t s) {
            if (s == parent_slot) return true;
            const std::uint32_t u = members[s];
            const V2* qu = &uv[3 * u];
            const bool over = overlap(q, qu, 1e-6);
            if (!over && separated(q, qu, near)) return true;
            // Overlapping or close in the plane: allowed only where both show the same surface
            // to within max_mismatch texels (neighbours around a vertex whose angles do not sum to 360
            // degrees), so the texels there serve either.
            if (over && !share_corner(m, t, u)) return false;
            const V3 n = (mt.n + maps[s].n).normalized();
            for (int j = 0; j < 6; ++j) {
                const V2& p = j < 3 ? q[j] : qu[j - 3];
                const V3 d = mt(p, q[0]) - maps[s](p, qu[0]);
                if ((d - d.dot(n) * n).norm() > opt.max_mismatch * opt.texel_size) return false;
            }
            return true;
        });
    }

    void clear()
    {
        members.clear();
        maps.clear();
        grid.clear();
        grid.reach = defaults::chart_reach(opt.gutter);
    }

    // A chart laid out already (uv set for `tris`) grown further by unfolding.
    void extend(const std::vector<std::uint32_t>& tris, std::int64_t chart)
    {
        clear();
        V2 centre = V2::Zero();
        for (const std::uint32_t t : tris) {
            add(t, &uv[3 * std::size_t(t)], chart);
            centre += (uv[3 * t] + uv[3 * t + 1] + uv[3 * t + 2]) / 3;
        }
        spread(maps[0].n, centre / double(tris.size()), chart, true);
    }

    void grow(std::uint32_t seed, std::int64_t chart)
    {
        clear();
        const double s = 1.0 / opt.texel_size;
        V3 P[3];
        for (int k = 0; k < 3; ++k) P[k] = mesh_vertex(m, m.indices[3 * seed + k]);
        const double l01 = (P[1] - P[0]).norm() * s, l02 = (P[2] - P[0]).norm() * s, l12 = (P[2] - P[1]).norm() * s;
        V2 q[3];
        q[0] = V2(0, 0);
        q[1] = V2(l01, 0);
        const double x = l01 > 0 ? (l02 * l02 - l12 * l12 + l01 * l01) / (2 * l01) : 0;
        q[2] = V2(x, std::sqrt(std::max(0.0, l02 * l02 - x * x)));
        add(seed, q, chart);
        spread(maps[0].n, (q[0] + q[1] + q[2]) / 3, chart, false);
    }

    // Unfolding from the members' edges, nearest `centre` first.
    void spread(const V3 seed_n, const V2 centre, std::int64_t chart, bool all_edges)   // by value: add() moves maps
    {
        const double s = 1.0 / opt.texel_size;
        const double min_cos = std::cos(opt.max_normal_angle * M_PI / 180);

        // Nearest edges first (by the distance of their midpoint from the seed), so charts grow round.
        struct Front {
            double dist;
            std::uint64_t order;
            std::uint32_t slot, edge;
            bool operator<(const Front& o) const { return dist != o.dist ? dist > o.dist : order > o.order; }
        };
        std::priority_queue<Front> queue;
        std::uint64_t pushed = 0;
        auto push = [&](std::uint32_t sl, std::uint32_t e) {
            const std::uint32_t tri = members[sl];
            const V2 mid = 0.5 * (uv[3 * tri + e] + uv[3 * tri + (e + 1) % 3]);
            queue.push({(mid - centre).norm(), pushed++, sl, e});
        };
        for (std::uint32_t sl = 0; sl < (all_edges ? members.size() : 1); ++sl)
            for (std::uint32_t k = 0; k < 3; ++k) push(sl, k);
        while (!queue.empty()) {
            const auto [dist_, order_, slot, k] = queue.top();
            queue.pop();
            const std::uint32_t p = members[slot];
            const std::int64_t n = nb[3 * p + k];
            if (n < 0 || chart_of[std::size_t(n)] >= 0) continue;
            const auto t = std::uint32_t(n);
            // The shared edge runs a -> b in p, so b -> a in t.
            const std::uint32_t a = m.indices[3 * p + k], b = m.indices[3 * p + (k + 1) % 3];
            int ta = 0;
            while (m.indices[3 * t + ta] != b) ++ta;   // t's corner ta is b, ta+1 is a
            const int tb = (ta + 1) % 3, tc = (ta + 2) % 3;
            if (m.indices[3 * t + tb] != a) continue;   // inconsistent orientation: not unfolded
            const V2 A = uv[3 * p + (k + 1) % 3], B = uv[3 * p + k];   // t's first two corners: b, a
            const V3 Pa = mesh_vertex(m, b), Pb = mesh_vertex(m, a), Pc = mesh_vertex(m, m.indices[3 * t + tc]);
            const V2 e = B - A;
            const double lab = e.norm();
            if (!(lab > 0)) continue;
            const double la = (Pc - Pa).norm() * s, lb = (Pc - Pb).norm() * s;
            const double along = (la * la - lb * lb + lab * lab) / (2 * lab);
            const double across = std::sqrt(std::max(0.0, la * la - along * along));
            const V2 u = e / lab, left(-u.y(), u.x());
            V2 qt[3];
            qt[ta] = A;
            qt[tb] = B;
            qt[tc] = A + along * u + across * left;
            bool inside = true;
            for (int j = 0; j < 3; ++j) inside = inside && (qt[j] - centre).norm() <= opt.chart_radius;
            if (!inside) continue;
            V3 Pt[3];
            for (int j = 0; j < 3; ++j) Pt[j] = mesh_vertex(m, m.indices[3 * t + j]);
            // Unfolded across an edge of a conformally laid out triangle, whose length is off by up
            // to max_stretch, t is bent too (much, if it is a sliver): it has to keep its edges as well.
            if (!even_edges(Pt, qt, s, opt.max_stretch)) continue;
            const V3 nt = (Pt[1] - Pt[0]).cross(Pt[2] - Pt[0]);
            if (!(nt.norm() > 0) || nt.normalized().dot(seed_n) < min_cos) continue;
            if (!fits(t, qt, slot)) continue;
            add(t, qt, chart);
            const auto ns = std::uint32_t(members.size() - 1);
            for (std::uint32_t j = 0; j < 3; ++j)
                if (int(j) != ta) push(ns, j);
        }
    }
};

}   // namespace

void unfold_charts(ChartLayout& lay, const AtlasOptions& opt, std::vector<Chart>& charts, std::size_t& done)
{
    const std::size_t nt = lay.m.triangle_count();
    const AtlasOptions limited = limited_radii(opt);
    Grower g{lay.m, limited, lay.nb, lay.chart_of, lay.uv, {}, {}, {}};
    for (std::size_t ci = 0; ci < charts.size(); ++ci) {
        const std::size_t before = charts[ci].triangles.size();
        g.extend(charts[ci].triangles, std::int64_t(ci));
        charts[ci].triangles = g.members;
        done += g.members.size() - before;
    }
    for (std::size_t seed = 0; seed < nt; ++seed) {
        if (lay.chart_of[seed] >= 0) continue;
        g.grow(std::uint32_t(seed), std::int64_t(charts.size()));
        Chart c;
        c.triangles = g.members;
        charts.push_back(std::move(c));
        done += g.members.size();
        if (opt.progress && charts.size() % 64 == 0) opt.progress(0.8 * double(done) / double(nt));
    }
}

}   // namespace homotex::atlas_detail
