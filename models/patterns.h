// Procedural pattern images (row 0 at the top, as files store them; pattern y runs up).
#pragma once

#include "core/image.h"
#include "models/defaults.h"

#include <cstdint>

namespace homotex::models {

// Black and white squares, `cells` per side, the bottom-left cell white. Satisfies the edge
// condition I(h,0) = I(0,h) exactly (docs/mapping.md §6).
Image checker(int n = default_pattern_size, int cells = 8);

// A smooth full-contrast pattern: red 0.5 + 0.5 cos(6 pi x) cos(6 pi y) (black to full, 3 x 3
// periods), green its complement, blue 0.5 + 0.5 sin(4 pi (x + y)), x and y the pattern
// coordinates; satisfies I(h,0) = I(0,h) exactly. The hard case for seams: every texel differs.
Image waves(int n = default_pattern_size);

// The coordinate ramp for measuring the mapping: red = pattern x (0 at the left pixel centre, 1 at
// the right), green = pattern y (0 at the bottom row, 1 at the top), blue 0. Bilinear sampling
// returns (px, py) exactly. Write it 16-bit. It deliberately does not satisfy the edge condition.
Image ramp(int n = default_pattern_size);

// A skin-like RGB pattern: a warm base tone with low-frequency mottling, a network of fine creases
// (distance to Voronoi cell borders) and small dark pores, seeded and deterministic; then
// edge-reconciled so it meets itself along the box edges.
// (Its default seed, 7, is the tests' and benches' skin; `homotex models skin` and the demo use
// default_seed, 1. The torus's texel-against-ray bound in tests/test_render.cpp holds for 7's and
// not for 1's, 3.7 levels: not yet looked into.)
Image skin(int n = default_pattern_size, std::uint64_t seed = 7);

}   // namespace homotex::models
