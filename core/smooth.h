// The "blurred and shrunk down version of the drawn volume" of the paper's §4.2: a Gaussian-
// smoothed copy of a volume, so the mapping's normal and shape operator do not follow scanner noise.
#pragma once

#include "core/volume.h"

namespace homotex {

// The volume convolved with a Gaussian of standard deviation sigma (world units) along each axis
// (sigma / spacing samples), truncated at 3 sigma, edges clamped. sigma <= 0 returns a copy.
// oneTBB-parallel; the result does not depend on the thread count.
Volume gaussian_smooth(const Volume& v, double sigma);

}  // namespace homotex
