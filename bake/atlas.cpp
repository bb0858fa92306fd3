// Charts: conformal disks first, then unfolding; packing by a skyline of column profiles, small
// charts into the gaps.
//
// Conformal charts: seeds about disk_spacing texels apart along the surface grow together into
// compact topological disks (each triangle to the seed that reaches it first), bounded by the
// curvature they hold; each disk is flattened by least-squares conformal maps (CGAL) and scaled to
// texels. Its triangles are then checked in the order they joined: one stays when its edges keep
// their length to within max_stretch, it is counter-clockwise, and the disk has not folded onto
// itself there (a kept triangle near it in the plane but not on the surface). The conformal
// layout bends each triangle a little, so texel density varies by up to max_stretch, and keeps the
// texture continuous across every interior edge.
// Refused triangles go to the next round, or to unfolding.
//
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
//
// Packing: each chart is turned so its principal axis runs along x and described by its mask (the
// texels within the gutter of its triangles), then per column by the first and last row the mask
// covers. Charts, tallest first, drop onto a skyline (per page column, the first free row) at the
// column offset where they come to rest lowest, so their outlines nest against each other. Charts
// at most gap_chart texels across come last and go first into a gap the others left (a place
// where every row of their mask finds free texels), else onto the skyline.
#include "bake/atlas.h"

#include "bake/chart_param.h"
#include "core/error.h"
#include "core/huge_pages.h"

#include <Eigen/Dense>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <queue>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace homotex {

namespace {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

// Interiors of two counter-clockwise triangles overlap by more than tol (separating axes).
bool overlap(const V2* a, const V2* b, double tol)
{
    for (int pass = 0; pass < 2; ++pass) {
        const V2* p = pass ? b : a;
        const V2* q = pass ? a : b;
        for (int k = 0; k < 3; ++k) {
            const V2 e = p[(k + 1) % 3] - p[k];
            const V2 n(e.y(), -e.x());   // outward for a counter-clockwise triangle
            const double len = n.norm();
            if (!(len > 0)) continue;
            const double off = n.dot(p[k]) / len;
            double qmin = std::numeric_limits<double>::max();
            for (int j = 0; j < 3; ++j) qmin = std::min(qmin, n.dot(q[j]) / len);
            if (qmin >= off - tol) return false;   // q lies beyond this edge of p
        }
    }
    return true;
}

// Whether two triangles that do not overlap are at least `d` apart: yes where their boxes are; no
// as soon as a corner of one comes closer than d to an edge of the other; else the root of the least
// squared corner-edge distance against d (one root for the eighteen pairs: the root of the least
// square is the least root).
bool separated(const V2* a, const V2* b, double d)
{
    const double d2 = d * d;
    // Boxes apart by more than d (with room for rounding): the triangles are, too.
    double gap2 = 0;
    for (int k = 0; k < 2; ++k) {
        const double alo = std::min({a[0][k], a[1][k], a[2][k]}), ahi = std::max({a[0][k], a[1][k], a[2][k]});
        const double blo = std::min({b[0][k], b[1][k], b[2][k]}), bhi = std::max({b[0][k], b[1][k], b[2][k]});
        const double gap = std::max({0.0, blo - ahi, alo - bhi});
        gap2 += gap * gap;
    }
    if (gap2 > d2 * (1 + 1e-9)) return true;
    double least = std::numeric_limits<double>::max();
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
            least = std::min({least, segment_distance2(a[i], b[k], b[(k + 1) % 3]), segment_distance2(b[i], a[k], a[(k + 1) % 3])});
            if (least < d2 * (1 - 1e-9)) return false;   // (the margin: the root of a square just below d2 may round to d)
        }
    return std::sqrt(least) >= d;
}

// The affine map from a laid-out triangle to its place in space: X(q) = o + A (q - q0).
struct PlaneMap {
    V3 o;
    Eigen::Matrix<double, 3, 2> A;
    V3 n;
    V3 operator()(const V2& q, const V2& q0) const { return o + A * (q - q0); }
};

PlaneMap plane_map(const V3* P, const V2* Q)
{
    Eigen::Matrix2d E;
    E.col(0) = Q[1] - Q[0];
    E.col(1) = Q[2] - Q[0];
    Eigen::Matrix<double, 3, 2> F;
    F.col(0) = P[1] - P[0];
    F.col(1) = P[2] - P[0];
    PlaneMap pm;
    pm.o = P[0];
    pm.A = F * E.inverse();
    pm.n = F.col(0).cross(F.col(1)).normalized();
    return pm;
}

// Whether a triangle with corners P in space (world units) and q in the plane (texels; s texels
// per world unit) keeps the length of every edge to within `stretch` (below half a texel: within
// `stretch` of half a texel, where float page corners dominate anyway).
bool even_edges(const V3* P, const V2* q, double s, double stretch)
{
    for (int k = 0; k < 3; ++k) {
        const double l3 = (P[(k + 1) % 3] - P[k]).norm() * s, l2 = (q[(k + 1) % 3] - q[k]).norm();
        if (std::abs(l2 - l3) > stretch * std::max(l3, 0.5)) return false;
    }
    return true;
}

// A laid-out triangle's bounds in the plane.
Eigen::AlignedBox2d plane_box(const V2* q) { return {q[0].cwiseMin(q[1]).cwiseMin(q[2]), q[0].cwiseMax(q[1]).cwiseMax(q[2])}; }

// Whether triangles t and u of m have a corner in common.
bool share_corner(const Mesh& m, std::size_t t, std::size_t u)
{
    for (std::size_t i = 0; i < 3; ++i)
        for (std::size_t j = 0; j < 3; ++j)
            if (m.indices[3 * t + i] == m.indices[3 * u + j]) return true;
    return false;
}

// Triangles laid out in one chart, bucketed in 16-texel cells by their bounds grown by `reach`,
// so that the ones within `reach` of a new triangle are found without looking at the rest.
struct PlaneGrid {
    double reach = 0;
    std::vector<Eigen::AlignedBox2d> boxes;   // per slot
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
    std::vector<std::uint32_t> stamp;         // per slot: the last query that saw it
    std::uint32_t query = 0;
    static constexpr double cell = 16;

    void clear()
    {
        boxes.clear();
        cells.clear();
        stamp.clear();
        query = 0;
    }
    template <class F>
    static void for_cells(const Eigen::AlignedBox2d& box, double pad, F&& f)
    {
        for (auto cx = std::int64_t(std::floor((box.min().x() - pad) / cell)); cx <= std::int64_t(std::floor((box.max().x() + pad) / cell)); ++cx)
            for (auto cy = std::int64_t(std::floor((box.min().y() - pad) / cell)); cy <= std::int64_t(std::floor((box.max().y() + pad) / cell)); ++cy)
                f((cx << 32) ^ (cy & 0xffffffff));
    }
    // The next slot, for a triangle with these bounds.
    std::uint32_t add(const Eigen::AlignedBox2d& box)
    {
        const auto slot = std::uint32_t(boxes.size());
        boxes.push_back(box);
        stamp.push_back(0);
        for_cells(box, reach, [&](std::int64_t c) { cells[c].push_back(slot); });
        return slot;
    }
    // f(slot) once for every slot whose bounds come within `reach` of `box`, until f returns false.
    // Returns whether no call returned false.
    template <class F>
    bool near(const Eigen::AlignedBox2d& box, F&& f)
    {
        ++query;
        bool go = true;
        for_cells(box, 0, [&](std::int64_t c) {
            if (!go) return;
            const auto it = cells.find(c);
            if (it == cells.end()) return;
            for (const std::uint32_t s : it->second) {
                if (stamp[s] == query) continue;
                stamp[s] = query;
                if (boxes[s].exteriorDistance(box) >= reach) continue;
                if (!f(s)) {
                    go = false;
                    return;
                }
            }
        });
        return go;
    }
};

struct Grower {
    const Mesh& m;
    const AtlasOptions& opt;
    const std::vector<std::int64_t>& nb;
    std::vector<std::int64_t>& chart_of;   // -1: free
    std::vector<V2>& uv;                   // 3 per triangle, chart-local texels during growth

    // Per chart state.
    std::vector<std::uint32_t> members;
    std::vector<PlaneMap> maps;            // parallel to members
    PlaneGrid grid;                        // slots parallel to members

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
        const double near = opt.gutter + 2;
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
        grid.reach = opt.gutter + 2;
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
            if (m.indices[3 * t + tb] != a) continue;  // inconsistent orientation: not unfolded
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

// Conformal charts, phase 1: a disk grown from a seed, nearest its centroid first, through free
// triangles, keeping the set a topological disk (a triangle joins only where it meets the set in
// one edge, or in two edges around one corner), within disk_radius texels of the seed in space.
// Per vertex: its triangles (compressed rows) and its angle defect (2 pi minus the angles around
// it: the Gaussian curvature it carries).
struct VertexFans {
    std::vector<std::uint32_t> start, tris;   // vertex v's triangles: tris[start[v] .. start[v + 1])
    std::vector<double> defect;
};

VertexFans vertex_fans(const Mesh& m)
{
    VertexFans f;
    const std::size_t nv = m.vertex_count(), nt = m.triangle_count();
    f.start.assign(nv + 1, 0);
    for (const std::uint32_t v : m.indices) ++f.start[v + 1];
    for (std::size_t v = 0; v < nv; ++v) f.start[v + 1] += f.start[v];
    f.tris.resize(m.indices.size());
    std::vector<std::uint32_t> fill(f.start.begin(), f.start.end() - 1);
    f.defect.assign(nv, 2 * M_PI);
    for (std::size_t t = 0; t < nt; ++t)
        for (std::size_t k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * t + k];
            f.tris[fill[v]++] = std::uint32_t(t);
            const V3 a = mesh_vertex(m, m.indices[3 * t + (k + 1) % 3]) - mesh_vertex(m, v), b = mesh_vertex(m, m.indices[3 * t + (k + 2) % 3]) - mesh_vertex(m, v);
            f.defect[v] -= std::atan2(a.cross(b).norm(), a.dot(b));
        }
    return f;
}

// Conformal charts, phase 1: disks grown together from seeds about `spacing` apart along the
// surface, each triangle going to the seed that reaches it first (distance along the dual graph,
// from centroid to centroid), so the disks come out compact. A triangle joins a disk only where it
// meets it in one edge, or in two edges around one corner, so every disk stays a topological disk;
// and only while its normal stays within max_normal_angle of the seed's. A disk stops growing once
// the curvature of its interior vertices, summed as absolute angle defects, would pass
// disk_curvature: where the surface is bumpy or strongly curved, a conformal layout's scale drifts
// across the disk, and the disk has to stay small. `taken[t]` >= 0 marks triangles that are not
// free. Returns the disks, in seed order, each in the order its triangles joined.
std::vector<std::vector<std::uint32_t>> grow_disks(const Mesh& m, const AtlasOptions& opt, const std::vector<std::int64_t>& nb, const VertexFans& fans,
                                                   const std::vector<std::int64_t>& taken, double spacing)
{
    const std::size_t nt = m.triangle_count();
    auto corner = [&](std::size_t t, int k) { return m.indices[3 * t + std::size_t(k)]; };
    std::vector<V3> centroid(nt), normal(nt);
    tbb::parallel_for(std::size_t(0), nt, [&](std::size_t t) {
        const V3 p0 = mesh_vertex(m, corner(t, 0)), p1 = mesh_vertex(m, corner(t, 1)), p2 = mesh_vertex(m, corner(t, 2));
        centroid[t] = (p0 + p1 + p2) / 3;
        const V3 n = (p1 - p0).cross(p2 - p0);
        normal[t] = n.norm() > 0 ? V3(n.normalized()) : V3(0, 0, 0);
    });
    struct Front {
        double dist;
        std::uint32_t tri, disk;
        bool operator<(const Front& o) const { return dist != o.dist ? dist > o.dist : tri != o.tri ? tri > o.tri : disk > o.disk; }
    };
    // Seeds: the lowest-numbered free triangle not within `spacing` of an earlier seed.
    std::vector<std::uint32_t> seeds;
    {
        std::vector<double> reach(nt, std::numeric_limits<double>::max());
        for (std::size_t s = 0; s < nt; ++s) {
            if (taken[s] >= 0 || reach[s] < spacing || normal[s].norm() == 0) continue;
            seeds.push_back(std::uint32_t(s));
            std::priority_queue<Front> q;
            q.push({0, std::uint32_t(s), 0});
            reach[s] = 0;
            while (!q.empty()) {
                const Front f = q.top();
                q.pop();
                if (f.dist > reach[f.tri]) continue;
                for (int k = 0; k < 3; ++k) {
                    const std::int64_t n = nb[3 * std::size_t(f.tri) + std::size_t(k)];
                    if (n < 0 || taken[std::size_t(n)] >= 0) continue;
                    const double d = f.dist + (centroid[std::size_t(n)] - centroid[f.tri]).norm();
                    if (d < spacing && d < reach[std::size_t(n)]) {
                        reach[std::size_t(n)] = d;
                        q.push({d, std::uint32_t(n), 0});
                    }
                }
            }
        }
    }
    std::vector<std::vector<std::uint32_t>> disks(seeds.size());
    std::vector<double> curvature(seeds.size(), 0), bumpiness(seeds.size(), 0);
    std::vector<char> closed(seeds.size(), 0);
    std::vector<std::int64_t> disk_of(nt, -1);
    auto in = [&](std::int64_t t, std::uint32_t d) { return t >= 0 && disk_of[std::size_t(t)] == std::int64_t(d); };
    auto vertex_in = [&](std::uint32_t v, std::uint32_t d, std::uint32_t except, bool all) {   // any / all of v's triangles but `except` in d
        for (std::uint32_t i = fans.start[v]; i < fans.start[v + 1]; ++i) {
            const std::uint32_t t = fans.tris[i];
            if (t == except) continue;
            if (in(t, d) != all) return !all;
        }
        return all;
    };
    const double min_cos = std::cos(opt.max_normal_angle * M_PI / 180);
    const double limit = opt.disk_radius * opt.texel_size;
    std::priority_queue<Front> queue;
    for (std::size_t d = 0; d < seeds.size(); ++d) queue.push({0, seeds[d], std::uint32_t(d)});
    while (!queue.empty()) {
        const auto [dist, t, d] = queue.top();
        queue.pop();
        if (taken[t] >= 0 || disk_of[t] >= 0 || dist > limit) continue;
        if (!disks[d].empty()) {
            if (normal[t].dot(normal[seeds[d]]) < min_cos) continue;
            int shared = 0;
            for (int k = 0; k < 3; ++k) shared += in(nb[3 * std::size_t(t) + std::size_t(k)], d);
            if (shared == 0 || shared == 3) continue;
            if (shared == 1) {   // the corner opposite the shared edge must be new to the disk (no pinch)
                int k = 0;
                while (!in(nb[3 * std::size_t(t) + std::size_t(k)], d)) ++k;
                if (vertex_in(corner(t, (k + 2) % 3), d, t, false)) continue;
            }
            if (closed[d]) continue;
            double more = 0, more_abs = 0;   // the curvature of the corners t closes
            for (int k = 0; k < 3; ++k)
                if (vertex_in(corner(t, k), d, t, true)) {
                    more += fans.defect[corner(t, k)];
                    more_abs += std::abs(fans.defect[corner(t, k)]);
                }
            if (std::abs(curvature[d] + more) > opt.disk_curvature || bumpiness[d] + more_abs > opt.disk_bumpiness) {
                closed[d] = 1;   // full: the disk stops growing, so it stays round
                continue;
            }
            curvature[d] += more;
            bumpiness[d] += more_abs;
        }
        disk_of[t] = std::int64_t(d);
        disks[d].push_back(t);
        for (int k = 0; k < 3; ++k) {
            const std::int64_t n = nb[3 * std::size_t(t) + std::size_t(k)];
            if (n >= 0 && taken[std::size_t(n)] < 0 && disk_of[std::size_t(n)] < 0)
                queue.push({dist + (centroid[std::size_t(n)] - centroid[t]).norm(), std::uint32_t(n), d});
        }
    }
    return disks;
}

// Conformal charts, phase 2: the layout checked triangle by triangle, in the order they joined.
// A triangle stays when it is counter-clockwise, each of its edges is within max_stretch of its
// length in texels (or, below half a texel, within max_stretch of half a texel), and every kept
// triangle within the gutter of it in the plane either shares a corner with it or is about as
// near on the surface (no fold, no overlap). The others return to the free triangles.
std::vector<std::uint32_t> check_disk(const Mesh& m, const AtlasOptions& opt, const std::vector<std::uint32_t>& tris, const std::vector<V2>& uv)
{
    std::vector<std::uint32_t> kept;
    PlaneGrid grid;   // slots parallel to kept
    grid.reach = opt.gutter + 2;
    const double s = 1.0 / opt.texel_size;
    for (const std::uint32_t t : tris) {
        const V2* q = &uv[3 * std::size_t(t)];
        V3 P[3];
        for (int k = 0; k < 3; ++k) P[k] = mesh_vertex(m, m.indices[3 * std::size_t(t) + std::size_t(k)]);
        const double area = (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
        if (!(area > 0) || !even_edges(P, q, s, opt.max_stretch)) continue;
        const Eigen::AlignedBox2d box = plane_box(q);
        const bool ok = grid.near(box, [&](std::uint32_t sl) {
            const std::uint32_t u = kept[sl];
            const V2* qu = &uv[3 * std::size_t(u)];
            if (share_corner(m, t, u)) return true;   // the layout is continuous through their common corner
            const bool over = overlap(q, qu, 1e-6);
            if (over) return false;
            if (separated(q, qu, grid.reach)) return true;
            // Close in the plane, apart in the mesh: fine where they are as close on the surface
            // (the layout keeps distances to within max_stretch), not where the disk folds
            // far-apart surface together.
            double d2 = std::numeric_limits<double>::max(), d3 = d2;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    d2 = std::min(d2, (q[i] - qu[j]).norm());
                    d3 = std::min(d3, (P[i] - mesh_vertex(m, m.indices[3 * std::size_t(u) + std::size_t(j)])).norm() * s);
                }
            return d3 <= (1 + 2 * opt.max_stretch) * d2 + opt.max_mismatch;
        });
        if (!ok) continue;
        kept.push_back(t);
        grid.add(box);
    }
    return kept;
}

// A chart's footprint for packing: the texels whose centre lies within the gutter of one of its
// triangles (the texels the bake writes), as rows of bits, and which triangle each belongs to.
struct Mask {
    int width = 0, height = 0, words = 0;
    std::vector<std::uint64_t> bits;   // row r: bits[r * words ..]
    std::vector<int> first, last;      // per row: first and last set column (first > last: empty)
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

}  // namespace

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
    HOMOTEX_CHECK(opt.texel_size > 0 && opt.gutter >= 1 && opt.max_texture > 2 * opt.gutter, "atlas options");
    const std::size_t nt = m.triangle_count();
    if (nt == 0) throw InputError(source, "no triangles to lay out");
    const std::vector<std::int64_t> nb = edge_neighbours(m);
    std::vector<std::int64_t> chart_of(nt, -1);
    std::vector<V2> uv(3 * nt);
    AtlasOptions o = opt;
    o.chart_radius = std::min(o.chart_radius, 0.5 * (opt.max_texture - 2 * opt.gutter - 2) - 1);
    o.disk_radius = std::min(o.disk_radius, 0.9 * o.chart_radius);   // a disk laid out stays within half a page of its seed
    Grower g{m, o, nb, chart_of, uv, {}, {}, {}};

    Atlas at;
    at.texel_size = opt.texel_size;
    at.gutter = opt.gutter;
    at.triangle_chart.resize(nt);
    at.corners.resize(6 * nt);
    std::size_t done = 0;
    // Conformal charts first, in rounds: the triangles one round's layouts refuse, and the disks too
    // small to lay out, go to the next round's disks, seeded twice as densely. Then each conformal
    // chart grows by unfolding into the free triangles around it (the ones its layout refused), and
    // what remains forms unfolded charts of its own.
    const VertexFans fans = opt.disk_radius > 0 ? vertex_fans(m) : VertexFans{};
    for (int round = 0; opt.disk_radius > 0 && round < opt.disk_rounds; ++round) {
        std::vector<std::vector<std::uint32_t>> disks = grow_disks(m, o, nb, fans, chart_of, opt.disk_spacing * opt.texel_size / double(1 << round));
        std::erase_if(disks, [&](const std::vector<std::uint32_t>& d) { return d.size() < std::size_t(opt.min_disk); });
        std::vector<std::vector<std::uint32_t>> kept(disks.size());
        tbb::parallel_for(std::size_t(0), disks.size(), [&](std::size_t i) {   // each disk writes its own triangles' uv
            if (conformal_layout(m, disks[i], opt.texel_size, opt.max_stretch, uv)) kept[i] = check_disk(m, o, disks[i], uv);
        });
        std::size_t kept_n = 0;
        for (std::vector<std::uint32_t>& k : kept) {
            if (k.size() < std::size_t(opt.min_disk)) continue;
            kept_n += k.size();
            for (const std::uint32_t t : k) chart_of[t] = std::int64_t(at.charts.size());
            Chart c;
            c.triangles = std::move(k);
            at.charts.push_back(std::move(c));
            done += at.charts.back().triangles.size();
        }
        if (opt.progress) opt.progress(0.5 * double(done) / double(nt));
        if (kept_n == 0) break;
    }
    for (std::size_t ci = 0; ci < at.charts.size(); ++ci) {
        const std::size_t before = at.charts[ci].triangles.size();
        g.extend(at.charts[ci].triangles, std::int64_t(ci));
        at.charts[ci].triangles = g.members;
        done += g.members.size() - before;
    }
    for (std::size_t seed = 0; seed < nt; ++seed) {
        if (chart_of[seed] >= 0) continue;
        g.grow(std::uint32_t(seed), std::int64_t(at.charts.size()));
        Chart c;
        c.triangles = g.members;
        at.charts.push_back(std::move(c));
        done += g.members.size();
        if (opt.progress && at.charts.size() % 64 == 0) opt.progress(0.8 * double(done) / double(nt));
    }

    // Turn each chart along its principal axis and move it to the origin with the gutter around it.
    std::vector<Mask> masks(at.charts.size());
    double reserved = 0;
    int widest = 0;
    tbb::parallel_for(std::size_t(0), at.charts.size(), [&](std::size_t ci) {   // each chart turns its own corners
        Chart& c = at.charts[ci];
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
        const V2 shift = V2::Constant(opt.gutter + 0.5) - lo;
        for (const std::uint32_t t : c.triangles)
            for (int k = 0; k < 3; ++k) uv[3 * t + k] += shift;
        c.width = int(std::ceil(hi.x() - lo.x() + 2 * opt.gutter + 1));
        c.height = int(std::ceil(hi.y() - lo.y() + 2 * opt.gutter + 1));
    });
    for (const Chart& c : at.charts) {
        if (c.width > opt.max_texture || c.height > opt.max_texture) {
            std::ostringstream s;
            s << "triangle " << c.triangles[0] << " spans " << c.width << " x " << c.height << " texels with its gutter, more than a "
              << opt.max_texture << "-texel page; raise --texel-size or --max-texture";
            throw InputError(source, s.str());
        }
        widest = std::max(widest, c.width);
    }
    tbb::parallel_for(std::size_t(0), at.charts.size(), [&](std::size_t ci) {
        const Chart& c = at.charts[ci];
        masks[ci] = chart_mask(c.triangles, uv, c.width, c.height, opt.gutter);
    });
    for (const Mask& mk : masks) {
        reserved += double(mk.count);
    }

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
    const auto small = std::stable_partition(order.begin(), order.end(), [&](std::size_t ci) {
        return std::max(at.charts[ci].width, at.charts[ci].height) > opt.gap_chart;
    });
    const std::size_t first_small = std::size_t(small - order.begin());
    std::vector<GapFiller> gaps;
    std::vector<std::pair<int, int>> no_gap;   // sizes of charts that found no gap
    for (std::size_t n = 0; n < order.size(); ++n) {
        const std::size_t ci = order[n];
        Chart& c = at.charts[ci];
        const std::vector<int>&l = lo[ci], &h = hi[ci];
        if (n == first_small) {   // the big charts are placed: their pages' gaps, up to the rows in use
            for (std::size_t pg = 0; pg < sky.size(); ++pg) gaps.emplace_back(width, used[pg]);
            for (std::size_t k = 0; k < first_small; ++k) gaps[std::size_t(at.charts[order[k]].page)].occupy(masks[order[k]], at.charts[order[k]].x, at.charts[order[k]].y);
        }
        // A chart at least as wide and as tall as one that found no gap will hardly find one (gaps
        // only fill up): it goes straight to the skyline, so a full atlas is not searched again.
        const bool hopeless = std::any_of(no_gap.begin(), no_gap.end(), [&](const std::pair<int, int>& f) { return c.width >= f.first && c.height >= f.second; });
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
    // Edges: continuous where both sides share the chart and both corners' positions.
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
    if (opt.progress) opt.progress(1);
    return at;
}

}  // namespace homotex
