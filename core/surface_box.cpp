// MATH.md §3, the default box. The extremes are found on the continuous level set, not on the
// grid, so the box is tight to within the projection tolerance before the one-voxel growth.
#include "core/surface_box.h"

#include "core/error.h"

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
        if (Q && e.dot(*Q) > e.dot(P)) P = *Q;
        else step *= 0.5;
    }
    return P;
}
}  // namespace

SurfaceBoxInfo surface_box(const LevelSet& ls, const std::string& source)
{
    const Volume& vol = ls.field.volume();
    const Volume G = sample_field_at_voxels(vol);
    const double iso = ls.iso;
    const int n[3] = {vol.nx, vol.ny, vol.nz};

    // Per axis and side, the crossing points (linear along the edge) in the outermost slab.
    constexpr int kMaxCandidates = 64;
    std::vector<Candidate> cand[3][2];
    int ext_lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, ext_hi[3] = {-1, -1, -1};
    long crossings = 0;
    auto inside = [&](float v) { return v >= iso; };
    std::vector<Vec3> points;
    for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
            for (int i = 0; i < n[0]; ++i) {
                const float v0 = G.at(i, j, k);
                const int ijk[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) {
                    if (ijk[a] + 1 >= n[a]) continue;
                    int q[3] = {i, j, k};
                    q[a] += 1;
                    const float v1 = G.at(q[0], q[1], q[2]);
                    if (inside(v0) == inside(v1)) continue;
                    ++crossings;
                    const double t = std::clamp((iso - v0) / (double(v1) - v0), 0.0, 1.0);
                    Vec3 p = vol.position(i, j, k);
                    p[a] += t * vol.spacing[a];
                    points.push_back(p);
                    for (int b = 0; b < 3; ++b) {
                        const int lo_idx = std::min(ijk[b], q[b]), hi_idx = std::max(ijk[b], q[b]);
                        ext_lo[b] = std::min(ext_lo[b], lo_idx);
                        ext_hi[b] = std::max(ext_hi[b], hi_idx);
                    }
                }
            }
    if (crossings == 0) {
        std::ostringstream s;
        s << "no surface at iso " << iso << ": the sampled field never crosses it";
        throw InputError(source, s.str());
    }
    for (const Vec3& p : points)
        for (int b = 0; b < 3; ++b) {
            const double u = (p[b] - vol.origin[b]) / vol.spacing[b];
            if (u <= ext_lo[b] + 1.0) cand[b][0].push_back({p[b], p});
            if (u >= ext_hi[b] - 1.0) cand[b][1].push_back({-p[b], p});
        }

    SurfaceBoxInfo info;
    info.crossing_edges = crossings;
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
            if (side == 0) info.surface.lo[b] = std::max(glo[b], -best);
            else info.surface.hi[b] = std::min(ghi[b], best);
        }
    info.box.lo = info.surface.lo - vol.spacing;
    info.box.hi = info.surface.hi + vol.spacing;
    return info;
}

}  // namespace homotex
