// Joins are found by comparing control polygons (sorted by their centroid's x, so only near ones
// are compared); orientation spreads over the joins breadth first.
#include "extract/patch_joins.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

namespace homotex {

namespace {

std::vector<Vec3> side_polygon(const BezierPatch& p, int side)
{
    std::vector<Vec3> s;
    if (side == 0)
        for (int i = 0; i <= p.n; ++i) s.push_back(p.at(i, 0));
    else if (side == 1)
        for (int j = 0; j <= p.m; ++j) s.push_back(p.at(p.n, j));
    else if (side == 2)
        for (int i = p.n; i >= 0; --i) s.push_back(p.at(i, p.m));
    else
        for (int j = p.m; j >= 0; --j) s.push_back(p.at(0, j));
    return s;
}

void reverse_v(BezierPatch& p)
{
    for (int i = 0; i <= p.n; ++i)
        for (int j = 0; j < (p.m + 1) / 2; ++j) std::swap(p.P[std::size_t(i * (p.m + 1) + j)], p.P[std::size_t(i * (p.m + 1) + p.m - j)]);
}

struct Match {
    PatchSide a, b;
    bool same_way = false;   // both run the same direction: one of the two patches is flipped
};

struct Sides {
    std::vector<Match> matches;
    std::vector<PatchSide> poles, open;
};

Sides match_sides(const std::vector<BezierPatch>& patches, double tol)
{
    struct S {
        PatchSide id;
        std::vector<Vec3> poly;
        Vec3 centroid;
    };
    std::vector<S> sides;
    Sides out;
    for (int p = 0; p < int(patches.size()); ++p)
        for (int k = 0; k < 4; ++k) {
            S s{{p, k}, side_polygon(patches[std::size_t(p)], k), Vec3::Zero()};
            double spread = 0;
            for (const Vec3& q : s.poly) {
                s.centroid += q;
                spread = std::max(spread, (q - s.poly[0]).norm());
            }
            s.centroid /= double(s.poly.size());
            if (spread <= tol)
                out.poles.push_back(s.id);
            else
                sides.push_back(std::move(s));
        }
    std::vector<std::size_t> order(sides.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
        return sides[x].centroid.x() < sides[y].centroid.x() || (sides[x].centroid.x() == sides[y].centroid.x() && x < y);
    });
    std::vector<bool> used(sides.size(), false);
    auto equal = [&](const std::vector<Vec3>& a, const std::vector<Vec3>& b, bool reversed) {
        for (std::size_t i = 0; i < a.size(); ++i)
            if ((a[i] - b[reversed ? b.size() - 1 - i : i]).norm() > tol) return false;
        return true;
    };
    for (std::size_t oi = 0; oi < order.size(); ++oi) {
        const std::size_t i = order[oi];
        if (used[i]) continue;
        for (std::size_t oj = oi + 1; oj < order.size() && sides[order[oj]].centroid.x() - sides[i].centroid.x() <= tol; ++oj) {
            const std::size_t j = order[oj];
            if (used[j] || sides[j].poly.size() != sides[i].poly.size() || (sides[j].id.patch == sides[i].id.patch && sides[j].id.side == sides[i].id.side))
                continue;
            const bool opposite = equal(sides[i].poly, sides[j].poly, true), same = !opposite && equal(sides[i].poly, sides[j].poly, false);
            if (!opposite && !same) continue;
            PatchSide a = sides[i].id, b = sides[j].id;
            if (b.patch < a.patch || (b.patch == a.patch && b.side < a.side)) std::swap(a, b);
            out.matches.push_back({a, b, same});
            used[i] = used[j] = true;
            break;
        }
    }
    for (std::size_t i = 0; i < sides.size(); ++i)
        if (!used[i]) out.open.push_back(sides[i].id);
    auto less = [](const PatchSide& x, const PatchSide& y) { return x.patch < y.patch || (x.patch == y.patch && x.side < y.side); };
    std::sort(out.matches.begin(), out.matches.end(), [&](const Match& x, const Match& y) { return less(x.a, y.a); });
    std::sort(out.open.begin(), out.open.end(), less);
    return out;
}

// Connected sets of patches over the matches: a component id per patch, and their number.
int components(std::size_t n, const std::vector<Match>& matches, std::vector<int>& comp)
{
    std::vector<std::vector<int>> adj(n);
    for (const Match& m : matches) {
        adj[std::size_t(m.a.patch)].push_back(m.b.patch);
        adj[std::size_t(m.b.patch)].push_back(m.a.patch);
    }
    comp.assign(n, -1);
    int count = 0;
    for (std::size_t s = 0; s < n; ++s) {
        if (comp[s] >= 0) continue;
        std::queue<int> q;
        q.push(int(s));
        comp[s] = count;
        while (!q.empty()) {
            const int p = q.front();
            q.pop();
            for (int o : adj[std::size_t(p)])
                if (comp[std::size_t(o)] < 0) {
                    comp[std::size_t(o)] = count;
                    q.push(o);
                }
        }
        ++count;
    }
    return count;
}

}   // namespace

Vec2 side_param(int side, double t)
{
    switch (side) {
    case 0: return {t, 0};
    case 1: return {1, t};
    case 2: return {1 - t, 1};
    default: return {0, 1 - t};
    }
}

std::vector<std::size_t> PatchTopology::creases() const
{
    std::vector<std::size_t> c;
    for (std::size_t i = 0; i < joins.size(); ++i)
        if (joins[i].max_angle > crease_angle) c.push_back(i);
    return c;
}

PatchTopology orient_patches(std::vector<BezierPatch>& patches, double tolerance)
{
    PatchTopology topo;
    const std::size_t n = patches.size();
    std::vector<char> flip(n, 0);

    // Orientation across joins: breadth first from the lowest patch of each connected set.
    Sides s = match_sides(patches, tolerance);
    {
        std::vector<std::vector<std::pair<int, bool>>> adj(n);
        for (const Match& m : s.matches) {
            adj[std::size_t(m.a.patch)].push_back({m.b.patch, m.same_way});
            adj[std::size_t(m.b.patch)].push_back({m.a.patch, m.same_way});
        }
        std::vector<char> seen(n, 0);
        for (std::size_t start = 0; start < n; ++start) {
            if (seen[start]) continue;
            std::queue<int> q;
            q.push(int(start));
            seen[start] = 1;
            while (!q.empty()) {
                const int p = q.front();
                q.pop();
                for (const auto& [o, same] : adj[std::size_t(p)])
                    if (!seen[std::size_t(o)]) {
                        seen[std::size_t(o)] = 1;
                        flip[std::size_t(o)] = char(flip[std::size_t(p)] ^ char(same));
                        q.push(o);
                    }
            }
        }
        for (std::size_t p = 0; p < n; ++p)
            if (flip[p]) reverse_v(patches[p]);
        s = match_sides(patches, tolerance);
    }

    // Outwards: the volume a connected set encloses, about its own centre, from a coarse
    // tessellation (8 x 8 quads a patch), is positive when its normals point away from it.
    std::vector<int> comp;
    topo.components = components(n, s.matches, comp);
    {
        std::vector<Vec3> lo(std::size_t(topo.components), Vec3::Constant(1e300)), hi(std::size_t(topo.components), Vec3::Constant(-1e300));
        std::vector<char> joined(std::size_t(topo.components), 0);
        for (const Match& m : s.matches) joined[std::size_t(comp[std::size_t(m.a.patch)])] = 1;
        for (std::size_t p = 0; p < n; ++p)
            for (const Vec3& q : patches[p].P) {
                lo[std::size_t(comp[p])] = lo[std::size_t(comp[p])].cwiseMin(q);
                hi[std::size_t(comp[p])] = hi[std::size_t(comp[p])].cwiseMax(q);
            }
        std::vector<double> volume(std::size_t(topo.components), 0);
        constexpr int k = 8;
        for (std::size_t p = 0; p < n; ++p) {
            const Vec3 c = 0.5 * (lo[std::size_t(comp[p])] + hi[std::size_t(comp[p])]);
            Vec3 g[k + 1][k + 1];
            for (int i = 0; i <= k; ++i)
                for (int j = 0; j <= k; ++j) g[i][j] = evaluate(patches[p], double(i) / k, double(j) / k).S - c;
            double v = 0;
            for (int i = 0; i < k; ++i)
                for (int j = 0; j < k; ++j) v += g[i][j].dot(g[i + 1][j].cross(g[i + 1][j + 1])) + g[i][j].dot(g[i + 1][j + 1].cross(g[i][j + 1]));
            volume[std::size_t(comp[p])] += v / 6;
        }
        bool any = false;
        for (std::size_t p = 0; p < n; ++p)
            if (joined[std::size_t(comp[p])] && volume[std::size_t(comp[p])] < 0) {
                reverse_v(patches[p]);
                flip[p] ^= 1;
                any = true;
            }
        if (any) s = match_sides(patches, tolerance);
    }
    for (std::size_t p = 0; p < n; ++p)
        if (flip[p]) topo.flipped.push_back(int(p));

    topo.side_join.assign(n, {-1, -1, -1, -1});
    topo.poles = s.poles;
    topo.open = s.open;
    for (const Match& m : s.matches) {
        if (m.same_way) {
            ++topo.unorientable;
            topo.open.push_back(m.a);
            topo.open.push_back(m.b);
            continue;
        }
        PatchJoin j{m.a, m.b, 0};
        constexpr int samples = 16;
        for (int i = 0; i <= samples; ++i) {
            const double t = double(i) / samples;
            const Vec2 pa = side_param(m.a.side, t), pb = side_param(m.b.side, 1 - t);
            const auto fa = patch_frame(patches[std::size_t(m.a.patch)], pa.x(), pa.y());
            const auto fb = patch_frame(patches[std::size_t(m.b.patch)], pb.x(), pb.y());
            if (!fa || !fb) continue;
            j.max_angle = std::max(j.max_angle, std::acos(std::clamp(fa->N.dot(fb->N), -1.0, 1.0)) * 180 / M_PI);
        }
        topo.side_join[std::size_t(m.a.patch)][std::size_t(m.a.side)] = int(topo.joins.size());
        topo.side_join[std::size_t(m.b.patch)][std::size_t(m.b.side)] = int(topo.joins.size());
        topo.joins.push_back(j);
    }
    return topo;
}

std::optional<SurfaceFrame> joined_frame(const std::vector<BezierPatch>& patches, const PatchTopology& topo, int p, double u, double v, double blend)
{
    std::optional<SurfaceFrame> f = patch_frame(patches[std::size_t(p)], u, v);
    if (!f || !(blend > 0)) return f;
    Mat3 C = Mat3::Zero();
    bool any = false;
    for (int side = 0; side < 4; ++side) {
        const int ji = topo.side_join[std::size_t(p)][std::size_t(side)];
        if (ji < 0) continue;
        const PatchJoin& j = topo.joins[std::size_t(ji)];
        if (j.max_angle > topo.crease_angle) continue;   // a crease keeps its seam
        // Parameter distance to the side and position t along it (its counter-clockwise order),
        // in world units through the tangent across the side.
        double dp = 0, t = 0, across = 0;
        switch (side) {
        case 0: dp = v, t = u, across = f->T2.norm(); break;
        case 1: dp = 1 - u, t = v, across = f->T1.norm(); break;
        case 2: dp = 1 - v, t = 1 - u, across = f->T2.norm(); break;
        default: dp = u, t = 1 - v, across = f->T1.norm(); break;
        }
        const double d = std::max(dp, 0.0) * across;
        if (d >= blend) continue;
        t = std::clamp(t, 0.0, 1.0);
        const PatchSide& other = (j.a.patch == p && j.a.side == side) ? j.b : j.a;
        const Vec2 ps = side_param(side, t), po = side_param(other.side, 1 - t);
        const auto fs = patch_frame(patches[std::size_t(p)], ps.x(), ps.y());
        const auto fo = patch_frame(patches[std::size_t(other.patch)], po.x(), po.y());
        if (!fs || !fo) continue;
        const double x = d / blend, phi = (1 - x) * (1 - x) * (1 + 2 * x);
        C += 0.5 * phi * (fo->W - fs->W);
        any = true;
    }
    if (!any) return f;
    const Mat3 P = Mat3::Identity() - f->N * f->N.transpose();
    f->W += P * C * P;
    f->dN1 = f->W * f->T1;
    f->dN2 = f->W * f->T2;
    return f;
}

}   // namespace homotex
