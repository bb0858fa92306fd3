#include "extract/fine_extract.h"

#include "core/error.h"
#include "extract/marching_cubes.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace homotex {

namespace {
// The fine grid's geometry (no samples): K samples per voxel along each axis over v's box.
Volume fine_grid(const Volume& v, int K)
{
    Volume fine;
    fine.nx = (v.nx - 1) * K + 1, fine.ny = (v.ny - 1) * K + 1, fine.nz = (v.nz - 1) * K + 1;
    fine.origin = v.origin;
    fine.spacing = v.spacing / K;
    fine.units = v.units;
    fine.axes = v.axes;
    return fine;
}

bool inside_grid(const Volume& v, const Vec3& x) { return !((x.array() < v.lo().array()).any() || (x.array() > v.hi().array()).any()); }
}   // namespace

void refine_on_fine_edges(Mesh& m, const Volume& fine, const std::function<double(const Vec3&)>& g)
{
    const Vec3 inv = fine.spacing.cwiseInverse();
    tbb::parallel_for(std::size_t(0), m.vertex_count(), [&](std::size_t i) {
        float* q = &m.positions[3 * i];
        const Vec3 x(q[0], q[1], q[2]);
        const Vec3 u = (x - fine.origin).cwiseProduct(inv);
        int axis = -1;
        for (int a = 0; a < 3; ++a) {
            const double frac = u[a] - std::floor(u[a]);
            if (frac > 1e-5 && frac < 1 - 1e-5) axis = a;
        }
        if (axis < 0 || (u.array() < 0).any() || u.x() > fine.nx - 1 || u.y() > fine.ny - 1 || u.z() > fine.nz - 1) return;
        Vec3 a = x, b = x;
        a[axis] = fine.origin[axis] + std::floor(u[axis]) * fine.spacing[axis];
        b[axis] = a[axis] + fine.spacing[axis];
        double ga = g(a), gb = g(b);
        if ((ga >= 0) == (gb >= 0)) return;   // not a crossing of g itself (a stand-in sign): keep
        double ta = 0, tb = 1;
        int side = 0;
        double t = ga / (ga - gb);
        for (int it = 0; it < 12; ++it) {
            t = (ta * gb - tb * ga) / (gb - ga);
            Vec3 p = a;
            p[axis] += t * fine.spacing[axis];
            const double gt = g(p);
            if (std::abs(gt) < 1e-6 * fine.spacing[axis] || tb - ta < 1e-6) break;
            if ((gt >= 0) == (ga >= 0)) {
                ta = t, ga = gt;
                if (side == -1) gb *= 0.5;
                side = -1;
            } else {
                tb = t, gb = gt;
                if (side == 1) ga *= 0.5;
                side = 1;
            }
        }
        t = std::clamp(t, 1e-4, 1 - 1e-4);   // as Marching Cubes keeps vertices off the samples
        q[axis] = float(a[axis] + t * fine.spacing[axis]);
    });
}

void area_weighted_normals(Mesh& m)
{
    const std::size_t nv = m.vertex_count();
    std::vector<Vec3> n(nv, Vec3::Zero());
    auto P = [&](std::uint32_t i) { return mesh_vertex(m, i); };
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const std::uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
        const Vec3 fn = (P(b) - P(a)).cross(P(c) - P(a));
        n[a] += fn, n[b] += fn, n[c] += fn;
    }
    m.normals.resize(3 * nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const Vec3 u = n[i].norm() > 0 ? Vec3(n[i].normalized()) : Vec3::UnitZ();
        for (int k = 0; k < 3; ++k) m.normals[3 * i + std::size_t(k)] = float(u[k]);
    }
}

Mesh marching_cubes_fine(const LevelSet& ls, int K, bool pad, const std::function<void(double)>& progress, const std::string& source)
{
    HOMOTEX_CHECK(K >= 1 && K <= 8, "supersample");
    const Volume& v = ls.field.volume();
    const Volume fine = fine_grid(v, K);
    const double sign = ls.inside == Inside::greater ? 1 : -1;
    auto g = [&](const Vec3& x) { return sign * (ls.field.value(x) - ls.iso); };
    MarchingCubesOptions mo;
    mo.project = false;
    mo.pad = pad;
    mo.progress = progress;
    mo.source = source;
    mo.planes = [&](int k, float* out) {
        tbb::parallel_for(0, fine.ny, [&](int j) {
            float* row = out + std::size_t(j) * std::size_t(fine.nx);
            for (int i = 0; i < fine.nx; ++i) row[i] = float(g(fine.position(i, j, k)));
        });
    };
    Mesh m = marching_cubes(fine, mo);
    refine_on_fine_edges(m, fine, g);
    // Normals: the gradient's on the level set, the faces' on the caps outside the grid.
    area_weighted_normals(m);
    tbb::parallel_for(std::size_t(0), m.vertex_count(), [&](std::size_t i) {
        const Vec3 x(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
        if (!inside_grid(v, x)) return;
        const FieldSample s = ls.field.value_gradient(x);
        if (!(s.grad.squaredNorm() > 0)) return;
        const Vec3 n = outward_normal(s.grad, ls.inside);
        for (int k = 0; k < 3; ++k) m.normals[3 * i + std::size_t(k)] = float(n[k]);
    });
    return m;
}

SupersampleChoice choose_supersample(const Mesh& coarse, const LevelSet& ls, double tolerance, double most_cells, bool pad, Mesh& out,
                                     const std::function<void(double)>& progress, const std::string& source)
{
    const Volume& v = ls.field.volume();
    SupersampleChoice c;
    const double cells = double(v.nx - 1) * double(v.ny - 1) * double(v.nz - 1);
    if (cells * 8 > most_cells) return c;   // no finer grid fits: nothing to choose (and not measured)
    c.coarse = c.distance = surface_error(coarse, ls);
    for (int K = 2; K <= 8 && c.distance.max > tolerance && cells * K * K * K <= most_cells; K *= 2) {
        Mesh m = marching_cubes_fine(ls, K, pad, progress, source);
        c.K = K;
        c.distance = surface_error(m, ls);
        out = std::move(m);
    }
    return c;
}

namespace {
// x as %g prints it.
std::string shortest(double x)
{
    std::ostringstream s;
    s << x;
    return s.str();
}
constexpr double supersample_tolerance_voxels = 0.1;   // the mesh's largest distance to the level set (surface_error), in voxels
constexpr double supersample_most_cells = 16777216;   // the fine grid's cells at most (2^24)
}   // namespace

Mesh extract_level_set(const Volume& v, const LevelSet& ls, const MarchingCubesOptions& mo, std::optional<int> K, SupersampleChoice& choice,
                       MarchingCubesStats* stats)
{
    if (K && *K > 1) {
        Mesh m = marching_cubes_fine(ls, *K, mo.pad, mo.progress, mo.source);
        choice.K = *K;
        choice.distance = surface_error(m, ls);
        return m;
    }
    Mesh coarse = marching_cubes(v, mo, stats);
    if (K) {
        choice.K = 1;
        choice.coarse = choice.distance = surface_error(coarse, ls);
        return coarse;
    }
    Mesh fine;
    choice = choose_supersample(coarse, ls, supersample_tolerance_voxels * v.spacing.minCoeff(), supersample_most_cells, mo.pad, fine, mo.progress, mo.source);
    return choice.K > 1 ? fine : coarse;
}

std::string describe(const SupersampleChoice& c, bool automatic, double voxel)
{
    std::ostringstream s;
    s.precision(3);
    s << "extracted at " << c.K << " sample" << (c.K > 1 ? "s" : "") << " per voxel";
    if (c.distance.samples == 0) return s.str() + " (auto: a finer grid would pass the budget of 2^24 cells)";
    if (automatic)
        s << " (auto: at most " << supersample_tolerance_voxels << " voxel from the level set asked"
          << (c.K > 1 ? "; the voxels' own mesh strayed up to " + shortest(c.coarse.max / voxel) + " voxel" : std::string())
          << (c.distance.max > supersample_tolerance_voxels * voxel ? "; not reached within the fine grid's budget of 2^24 cells" : "") << ")";
    s << "; the mesh lies within " << c.distance.max / voxel << " voxel of the level set (mean " << c.distance.mean / voxel << ")";
    return s.str();
}

}   // namespace homotex
