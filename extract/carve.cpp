#include "extract/carve.h"

#include "core/error.h"
#include "core/value_blocks.h"
#include "extract/marching_cubes.h"

#include <oneapi/tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <limits>

namespace homotex {

Mesh extract_carved(const CarvedField& g, const CarveOptions& opt, CarveStats* stats)
{
    HOMOTEX_CHECK(opt.supersample >= 1 && opt.supersample <= 8, "supersample");
    const LevelSet& ls = g.surface();
    const Volume& v = ls.field.volume();
    const int K = opt.supersample;
    Volume fine;   // the fine grid's geometry only
    fine.nx = (v.nx - 1) * K + 1, fine.ny = (v.ny - 1) * K + 1, fine.nz = (v.nz - 1) * K + 1;
    fine.origin = v.origin;
    fine.spacing = v.spacing / K;
    fine.units = v.units;
    const ValueBlocks blocks(v);
    const double margin = 2 * fine.spacing.maxCoeff();
    // Per block of the volume: -1 / +1 where the field alone decides g's sign, else 0.
    const std::vector<signed char> decided = g.decide_blocks(blocks, margin);
    std::atomic<long> samples{0}, undecided{0};
    MarchingCubesOptions mo;
    mo.project = false;
    mo.progress = opt.progress;
    mo.planes = [&](int k, float* out) {
        tbb::parallel_for(0, fine.ny, [&](int j) {
            long ns = 0, np = 0;
            float* row = out + std::size_t(j) * std::size_t(fine.nx);
            for (int i = 0; i < fine.nx; ++i) {
                const Vec3 gc(double(i) / K, double(j) / K, double(k) / K);   // volume grid coordinates
                int b[3];
                const int bi = blocks.block_of(gc, b);
                if (decided[std::size_t(bi)] != 0) {
                    row[i] = decided[std::size_t(bi)] > 0 ? 1.0f : -1.0f;
                    continue;
                }
                const Vec3 x = v.origin + gc.cwiseProduct(v.spacing);
                const FieldSample s = ls.field.value_gradient(x);
                ++ns;
                double val = 0;
                if (g.known(s.value, s.grad.norm(), margin, &val) == 0) {
                    val = g.value(x, s);
                    ++np;
                }
                row[i] = float(val);
            }
            samples += ns;
            undecided += np;
        });
    };
    Mesh m = marching_cubes(fine, mo);
    // Each vertex lies on a fine grid edge at the linear crossing of g; g is far from linear where
    // the pattern is steep, so the crossing is refined on the edge by the Illinois variant of
    // regula falsi on g itself (caps, half a fine voxel outside the grid, stay).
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
        double ga = g.value(a), gb = g.value(b);
        if ((ga >= 0) == (gb >= 0)) return;   // not a crossing of g itself (a stand-in sign): keep
        double ta = 0, tb = 1;
        int side = 0;
        double t = ga / (ga - gb);
        for (int it = 0; it < 12; ++it) {
            t = (ta * gb - tb * ga) / (gb - ga);
            Vec3 p = a;
            p[axis] += t * fine.spacing[axis];
            const double gt = g.value(p);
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
    // Area-weighted vertex normals (the sum of the incident faces' cross products): g has no
    // analytic gradient, and its central differences follow the pattern's finest detail, which
    // the fine grid does not (tried: the lambert images of ray-cast and mesh differed more).
    const std::size_t nv = m.vertex_count();
    std::vector<Vec3> n(nv, Vec3::Zero());
    auto P = [&](std::uint32_t i) { return Vec3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]); };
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
    if (stats) {
        stats->dims = {fine.nx, fine.ny, fine.nz};
        stats->spacing = fine.spacing;
        stats->samples = samples;
        stats->undecided_samples = undecided;
    }
    return m;
}

double CarvedDistance::estimate(const Vec3& x) const
{
    const Volume& v = g_.surface().field.volume();
    if ((x.array() < v.lo().array()).any() || (x.array() > v.hi().array()).any()) return 0;
    const FieldSample s = g_.surface().field.value_gradient(x);
    const double val = std::abs(g_.value(x, s));
    if (g_.params().mode == CavityMode::depth) return val;
    const double gn = s.grad.norm();
    return gn > 0 ? val * std::abs(g_.params().hi - g_.params().lo) / gn : std::numeric_limits<double>::infinity();
}

}  // namespace homotex
