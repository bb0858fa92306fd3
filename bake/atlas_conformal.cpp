// Conformal charts: seeds about disk_spacing texels apart along the surface grow together into
// compact topological disks (each triangle to the seed that reaches it first), bounded by the
// curvature they hold; each disk is flattened by least-squares conformal maps (CGAL) and scaled to
// texels. Its triangles are then checked in the order they joined: one stays when its edges keep
// their length to within max_stretch, it is counter-clockwise, and the disk has not folded onto
// itself there (a kept triangle near it in the plane but not on the surface). The conformal
// layout bends each triangle a little, so texel density varies by up to max_stretch, and keeps the
// texture continuous across every interior edge.
// Refused triangles go to the next round, or to unfolding.
#include "bake/atlas_stages.h"

#include "bake/atlas_geometry.h"
#include "bake/chart_param.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace homotex::atlas_detail {

namespace {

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
            const V3 a = mesh_vertex(m, m.indices[3 * t + (k + 1) % 3]) - mesh_vertex(m, v),
                     b = mesh_vertex(m, m.indices[3 * t + (k + 2) % 3]) - mesh_vertex(m, v);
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
    grid.reach = defaults::chart_reach(opt.gutter);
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

}   // namespace

void conformal_charts(ChartLayout& lay, const AtlasOptions& opt, std::vector<Chart>& charts, std::size_t& done)
{
    const Mesh& m = lay.m;
    const std::size_t nt = m.triangle_count();
    const AtlasOptions limited = limited_radii(opt);
    const VertexFans fans = opt.disk_radius > 0 ? vertex_fans(m) : VertexFans{};
    for (int round = 0; opt.disk_radius > 0 && round < opt.disk_rounds; ++round) {
        std::vector<std::vector<std::uint32_t>> disks = grow_disks(m, limited, lay.nb, fans, lay.chart_of,
                                                                   opt.disk_spacing * opt.texel_size / double(1 << round));
        std::erase_if(disks, [&](const std::vector<std::uint32_t>& d) { return d.size() < std::size_t(opt.min_disk); });
        std::vector<std::vector<std::uint32_t>> kept(disks.size());
        tbb::parallel_for(std::size_t(0), disks.size(), [&](std::size_t i) {   // each disk writes its own triangles' uv
            if (conformal_layout(m, disks[i], opt.texel_size, opt.max_stretch, lay.uv)) kept[i] = check_disk(m, limited, disks[i], lay.uv);
        });
        std::size_t kept_n = 0;
        for (std::vector<std::uint32_t>& k : kept) {
            if (k.size() < std::size_t(opt.min_disk)) continue;
            kept_n += k.size();
            for (const std::uint32_t t : k) lay.chart_of[t] = std::int64_t(charts.size());
            Chart c;
            c.triangles = std::move(k);
            charts.push_back(std::move(c));
            done += charts.back().triangles.size();
        }
        if (opt.progress) opt.progress(0.5 * double(done) / double(nt));
        if (kept_n == 0) break;
    }
}

}   // namespace homotex::atlas_detail
