#include "extract/carve.h"

#include "core/error.h"
#include "core/value_blocks.h"
#include "extract/fine_extract.h"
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
    mo.source = opt.source;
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
    refine_on_fine_edges(m, fine, [&](const Vec3& x) { return g.value(x); });
    // Area-weighted vertex normals: g has no analytic gradient, and its central differences follow
    // the pattern's finest detail, which the fine grid does not (tried: the lambert images of
    // ray-cast and mesh differed more).
    area_weighted_normals(m);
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

}   // namespace homotex
