// The generated models' defaults in one place: the sizes each model has unless told (the
// functions' default arguments and `homotex models` without --size) and the seed of the seeded
// ones (noise, the CT-like head's noise, `homotex models --seed`).
#pragma once

#include <cstdint>

namespace homotex::models {

// Samples per axis: 101 for the shapes (a 100 mm domain at 1 mm), 64 for noise, 160 for the
// CT-like head (a head's width at 1 mm), 100 along x for the dose; the volumetric teapot 128
// along its longest side.
inline constexpr int default_shape_size = 101, default_noise_size = 64, default_ct_head_size = 160, default_dose_size = 100;
inline constexpr int default_teapot_volume_size = 128;
// Pixels per side of a pattern.
inline constexpr int default_pattern_size = 512;
// The seed of noise, of the CT-like head and of `homotex models skin` (the demo's skin, and every
// figure measured with it, are seed 1's; models::skin's own default stays 7, see patterns.h).
inline constexpr std::uint64_t default_seed = 1;

}   // namespace homotex::models
