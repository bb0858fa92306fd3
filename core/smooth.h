// The "blurred and shrunk down version of the drawn volume" of the paper's §4.2: a Gaussian-
// smoothed, subsampled copy of a volume, so the mapping's normal and shape operator do not follow
// scanner noise.
#pragma once

#include "core/volume.h"

namespace homotex {

// The volume convolved with a Gaussian of standard deviation sigma (world units) along each axis
// (sigma / spacing samples, truncated at 3 sigma, edges clamped) and kept at every k-th sample
// along that axis, k = max(1, floor(sigma / (2 spacing))): the blur removes what the finer grid
// could hold, and the B-spline field over the coarser grid stays smooth at the scale of sigma.
// The result covers the same world box from the same origin with spacing k * spacing, and then 3
// more samples beyond every face that repeat the edge samples: the same field (MATH.md §1 clamps
// outside the grid), but the points of the original box and a little beyond are evaluated from
// whole rows in memory, not through clamped indices (a third of the smoothed head's evaluations
// were). sigma <= 0 returns a copy. oneTBB-parallel; the result does not depend on the thread count.
Volume gaussian_smooth(const Volume& v, double sigma);

}  // namespace homotex
