// The Utah teapot (models/teapot.bpt, compiled in) and signed distance volumes of patch surfaces,
// so that the volume path can paint the same object as the patch path.
#pragma once

#include "core/bezier.h"
#include "core/volume.h"
#include "models/defaults.h"

#include <vector>

namespace homotex::models {

// The 32 patches of models/teapot.bpt, as read_bpt returns them (not yet oriented).
std::vector<BezierPatch> utah_teapot();

struct DistanceVolumeStats {
    std::size_t triangles = 0;   // of the tessellation distances and winding numbers are taken on
    double chordal_error = 0;
    double spacing = 0;
    long inside = 0;   // samples with winding number >= 1/2
    long ambiguous = 0;   // samples with winding number in [0.25, 0.75] (near holes)
};

// Signed distance to the surface of `patches` (world units, positive inside; iso 0), sampled on
// cubic voxels: n samples along the longest side of the patches' bounds with 4 voxels of margin
// on every side, as many as that spacing needs along the others. The distance is CGAL's AABB tree
// query on a tessellation within a tenth of a voxel; the sign is its generalized winding number
// (Jacobson et al. 2013: the solid angle of every triangle summed, over 4 pi; inside where at least
// 1/2), which closes a surface that has holes or parts that pierce each other (the teapot's gap
// between lid and rim, its open spout, and the handle's and spout's ends inside the body) the way a
// ray-parity test cannot. Far clusters of triangles count as one dipole (their area vector at their
// centroid). Units "unknown" (those of the patches). oneTBB-parallel, the same at any thread count.
// (`homotex models teapot-volume` without --size: n = default_teapot_volume_size, models/defaults.h.)
Volume patch_distance_volume(std::vector<BezierPatch> patches, int n, DistanceVolumeStats* stats = nullptr);

}   // namespace homotex::models
