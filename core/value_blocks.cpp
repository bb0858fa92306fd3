#include "core/value_blocks.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace homotex {

ValueBlocks::ValueBlocks(const Volume& v)
{
    n_[0] = v.nx, n_[1] = v.ny, n_[2] = v.nz;
    for (int a = 0; a < 3; ++a) nb_[a] = (n_[a] - 1) / cells + 1;
    ranges_.resize(std::size_t(nb_[0]) * std::size_t(nb_[1]) * std::size_t(nb_[2]));
    // Block b holds the cells b*cells .. b*cells + cells - 1, whose stencils read the samples
    // b*cells - 1 .. b*cells + cells + 1 (clamped to the grid).
    tbb::parallel_for(0, nb_[2], [&](int bk) {
        for (int bj = 0; bj < nb_[1]; ++bj)
            for (int bi = 0; bi < nb_[0]; ++bi) {
                const int b[3] = {bi, bj, bk};
                int lo[3], hi[3];
                for (int a = 0; a < 3; ++a) {
                    lo[a] = std::max(0, b[a] * cells - 1);
                    hi[a] = std::min(n_[a] - 1, b[a] * cells + cells + 1);
                }
                float mn = std::numeric_limits<float>::max(), mx = -mn;
                double dmax[3] = {0, 0, 0};
                for (int k = lo[2]; k <= hi[2]; ++k)
                    for (int j = lo[1]; j <= hi[1]; ++j)
                        for (int i = lo[0]; i <= hi[0]; ++i) {
                            const float x = v.at(i, j, k);
                            mn = std::min(mn, x);
                            mx = std::max(mx, x);
                            if (i < hi[0]) dmax[0] = std::max(dmax[0], std::abs(double(v.at(i + 1, j, k)) - x));
                            if (j < hi[1]) dmax[1] = std::max(dmax[1], std::abs(double(v.at(i, j + 1, k)) - x));
                            if (k < hi[2]) dmax[2] = std::max(dmax[2], std::abs(double(v.at(i, j, k + 1)) - x));
                        }
                const double g = Vec3(dmax[0] / v.spacing.x(), dmax[1] / v.spacing.y(), dmax[2] / v.spacing.z()).norm();
                ranges_[std::size_t(bi) + std::size_t(nb_[0]) * (std::size_t(bj) + std::size_t(nb_[1]) * std::size_t(bk))] = {mn, mx, float(g * (1 + 1e-6))};
            }
    });
    float mn = std::numeric_limits<float>::max(), mx = -mn;
    for (const Range& r : ranges_) mn = std::min(mn, r.lo), mx = std::max(mx, r.hi);
    data_range_ = ranges_.empty() ? 0.0 : double(mx) - double(mn);
}

int ValueBlocks::block_of(const Vec3& g, int b[3]) const
{
    for (int a = 0; a < 3; ++a) {
        const double c = std::floor(g[a]);
        const int cell = c < 0 ? 0 : c > n_[a] - 1 ? n_[a] - 1 : int(c);
        b[a] = cell / cells;
    }
    return b[0] + nb_[0] * (b[1] + nb_[1] * b[2]);
}

void ValueBlocks::bounds(const int b[3], Vec3& lo, Vec3& hi) const
{
    constexpr double far = 1e30;   // the outer blocks reach to the grid box's faces and beyond
    for (int a = 0; a < 3; ++a) {
        lo[a] = b[a] == 0 ? -far : double(b[a] * cells);
        hi[a] = b[a] == nb_[a] - 1 ? far : double((b[a] + 1) * cells);
    }
}

double ValueBlocks::exit(const int b[3], const Vec3& g, const Vec3& gd) const
{
    Vec3 lo, hi;
    bounds(b, lo, hi);
    double te = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
        if (gd[a] != 0) te = std::min(te, ((gd[a] > 0 ? hi[a] : lo[a]) - g[a]) / gd[a]);
    return te;
}

}   // namespace homotex
