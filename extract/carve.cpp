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
    std::atomic<long> samples{0}, pattern{0};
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
            pattern += np;
        });
    };
    Mesh m = marching_cubes(fine, mo);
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
        stats->pattern_samples = pattern;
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
