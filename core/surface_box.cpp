// docs/mapping.md §3, the default box. The extremes are found on the continuous level set, not on the
// grid, so the box is tight to within the projection tolerance before the one-voxel growth.
#include "core/surface_box.h"

#include "core/error.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace homotex {

namespace {
struct Candidate {
    double coord;
    Vec3 p;
};

// Moves a surface point as far as it goes along direction e (gradient ascent of e.P restricted to
// the surface, steps of at most half a voxel), and returns the reached point.
Vec3 push_to_extreme(const LevelSet& ls, Vec3 P, const Vec3& e)
{
    const double h = ls.field.min_spacing();
    double step = 0.5 * h;
    for (int it = 0; it < 200 && step > 1e-6 * h; ++it) {
        const FieldSample s = ls.field.sample(P);
        const double g = s.grad.norm();
        if (!(g > 0)) break;
        const Vec3 n = s.grad / g;
        const Vec3 t = e - n * n.dot(e);
        if (t.norm() < 1e-9) break;
        ProjectOptions po;
        po.max_distance = 2 * h;
        const std::optional<Vec3> Q = project_to_level(ls.field, ls.iso, P + step * t.normalized(), po);
        if (Q && e.dot(*Q) > e.dot(P))
            P = *Q;
        else
            step *= 0.5;
    }
    return P;
}
}   // namespace

SurfaceBoxInfo surface_box(const LevelSet& ls, const std::string& source)
{
    const Volume& vol = ls.field.volume();
    const double iso = ls.iso;
    const int n[3] = {vol.nx, vol.ny, vol.nz};
    const std::size_t nx = std::size_t(n[0]), slice = nx * std::size_t(n[1]);

    // Runs f(i, j, k, a, p) for the crossing points (linear along the edge) of the edges from each
    // voxel of slices [k0, k1) of the field at the voxels, in the order k, j, i, a, streamed from
    // for_field_slices_at_voxels (no copy of the volume): slice k's edges along z end in slice
    // k + 1. Both passes below stream it: recomputing the filtered slices costs less than keeping
    // a copy of the volume.
    auto crossings_in = [&](int k0, int k1, auto&& f) {
        std::vector<float> cur(slice);
        auto edges_of = [&](int k, const float* next) {
            for (int j = 0; j < n[1]; ++j)
                for (int i = 0; i < n[0]; ++i) {
                    const std::size_t at = std::size_t(j) * nx + std::size_t(i);
                    const float v0 = cur[at];
                    const float v1s[3] = {i + 1 < n[0] ? cur[at + 1] : v0, j + 1 < n[1] ? cur[at + nx] : v0, next ? next[at] : v0};
                    for (int a = 0; a < 3; ++a) {
                        const float v1 = v1s[a];
                        if ((v0 >= iso) == (v1 >= iso)) continue;
                        const double t = std::clamp((iso - v0) / (double(v1) - v0), 0.0, 1.0);
                        Vec3 p = vol.position(i, j, k);
                        p[a] += t * vol.spacing[a];
                        f(i, j, k, a, p);
                    }
                }
        };
        for_field_slices_at_voxels(vol, k0, std::min(k1 + 1, n[2]), [&](int k, const float* G) {
            if (k > k0) edges_of(k - 1, G);
            std::copy(G, G + slice, cur.begin());
        });
        if (k1 == n[2]) edges_of(k1 - 1, nullptr);
    };
    // Pass 1, parallel over slabs: how many edges cross, and the extreme voxel indices they
    // touch (sums, minima and maxima of integers: the same at any thread count).
    struct Extent {
        long crossings = 0;
        int lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {-1, -1, -1};
        void join(const Extent& o)
        {
            crossings += o.crossings;
            for (int b = 0; b < 3; ++b) lo[b] = std::min(lo[b], o.lo[b]), hi[b] = std::max(hi[b], o.hi[b]);
        }
    };
    // (Slabs of slab_slices slices: each streams its own and the next, and the slabs' results are
    // joined in slab order.)
    constexpr int slab_slices = 8;
    const int slabs = (n[2] + slab_slices - 1) / slab_slices;
    const Extent ext = tbb::parallel_reduce(
        tbb::blocked_range<int>(0, slabs), Extent{},
        [&](const tbb::blocked_range<int>& r, Extent e) {
            crossings_in(r.begin() * slab_slices, std::min(r.end() * slab_slices, n[2]), [&](int i, int j, int k, int a, const Vec3&) {
                ++e.crossings;
                const int ijk[3] = {i, j, k};
                for (int b = 0; b < 3; ++b) {
                    e.lo[b] = std::min(e.lo[b], ijk[b]);
                    e.hi[b] = std::max(e.hi[b], ijk[b] + (a == b));
                }
            });
            return e;
        },
        [](Extent x, const Extent& y) {
            x.join(y);
            return x;
        });
    if (ext.crossings == 0) {
        std::ostringstream s;
        s << "no surface at iso " << iso << ": the sampled field never crosses it";
        throw InputError(source, s.str());
    }
    // Pass 2, per slab: the crossing points within a voxel of an extreme, per axis and side,
    // gathered in slab order.
    constexpr std::size_t kMaxCandidates = 64;
    struct Slab {
        std::vector<Candidate> cand[3][2];
    };
    std::vector<Slab> per_slab(static_cast<std::size_t>(slabs));
    tbb::parallel_for(0, slabs, [&](int sb) {
        Slab& sl = per_slab[std::size_t(sb)];
        crossings_in(sb * slab_slices, std::min((sb + 1) * slab_slices, n[2]), [&](int, int, int, int, const Vec3& p) {
            for (int b = 0; b < 3; ++b) {
                const double u = (p[b] - vol.origin[b]) / vol.spacing[b];
                if (u <= ext.lo[b] + 1.0) sl.cand[b][0].push_back({p[b], p});
                if (u >= ext.hi[b] - 1.0) sl.cand[b][1].push_back({-p[b], p});
            }
        });
    });
    std::vector<Candidate> cand[3][2];
    for (const Slab& sl : per_slab)
        for (int b = 0; b < 3; ++b)
            for (int side = 0; side < 2; ++side) cand[b][side].insert(cand[b][side].end(), sl.cand[b][side].begin(), sl.cand[b][side].end());

    SurfaceBoxInfo info;
    info.crossing_edges = ext.crossings;
    const Vec3 glo = vol.lo(), ghi = vol.hi();
    for (int b = 0; b < 3; ++b)
        for (int side = 0; side < 2; ++side) {
            auto& c = cand[b][side];
            std::sort(c.begin(), c.end(), [](const Candidate& x, const Candidate& y) {
                if (x.coord != y.coord) return x.coord < y.coord;
                return std::lexicographical_compare(x.p.data(), x.p.data() + 3, y.p.data(), y.p.data() + 3);
            });
            if (c.size() > kMaxCandidates) c.resize(kMaxCandidates);
            const Vec3 e = side == 0 ? Vec3(-Vec3::Unit(b)) : Vec3(Vec3::Unit(b));
            double best = -std::numeric_limits<double>::infinity();
            for (const Candidate& cd : c) {
                double reach = e.dot(cd.p);
                if (const std::optional<Vec3> P = project_to_level(ls.field, iso, cd.p)) reach = std::max(reach, e.dot(push_to_extreme(ls, *P, e)));
                best = std::max(best, reach);
            }
            if (side == 0)
                info.surface.lo[b] = std::max(glo[b], -best);
            else
                info.surface.hi[b] = std::min(ghi[b], best);
        }
    info.box.lo = info.surface.lo - vol.spacing;
    info.box.hi = info.surface.hi + vol.spacing;
    return info;
}

}   // namespace homotex
