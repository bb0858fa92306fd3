// Value and gradient bounds of the B-spline field over blocks of 8^3 cells.
#pragma once

#include "core/volume.h"

#include <vector>

namespace homotex {

// Bounds of the B-spline field over blocks of cells, for skipping space that cannot hold the surface
// (rays, carving). The field at a point is a convex combination of the 4x4x4 samples around it
// (the weights are non-negative and sum to 1), so within a block it stays inside the range of the
// samples its stencils read: a block whose range excludes iso has no crossing and one sign
// throughout. Its derivative along an axis is a convex combination of the differences of
// neighbouring samples along that axis (the derivative of a cubic B-spline is a quadratic one of
// the differences), so |grad f| is at most the norm of the largest differences over spacing.
class ValueBlocks {
public:
    static constexpr int cells = 8;   // block side, cells
    explicit ValueBlocks(const Volume& v);
    // Value range of the samples the field reads anywhere in the block holding grid point g
    // (grid coordinates: (x - origin) / spacing).
    struct Range {
        float lo, hi;
        float grad;   // bound on |grad f| in the block, value per world unit
    };
    int block_of(const Vec3& g, int b[3]) const;   // returns the linear index
    const Range& range(int index) const { return ranges_[std::size_t(index)]; }
    // Grid-coordinate box of block b (the outer blocks reach beyond the grid).
    void bounds(const int b[3], Vec3& lo, Vec3& hi) const;
    // How far along gd (a direction in grid coordinates) the point g of block b leaves it: the
    // parameter s at which g + s gd crosses the block's box.
    double exit(const int b[3], const Vec3& g, const Vec3& gd) const;
    double data_range() const { return data_range_; }   // max - min over the whole volume
    std::size_t count() const { return ranges_.size(); }

private:
    double data_range_ = 0;
    int n_[3] = {0, 0, 0}, nb_[3] = {0, 0, 0};
    std::vector<Range> ranges_;
};

}   // namespace homotex
