// What the baked atlas delivers, measured from the atlas and its pages alone: texel density per
// triangle, and how well the colours agree where two sides of an edge are laid out apart (seams).
#pragma once

#include "bake/atlas.h"
#include "core/box.h"
#include "core/image.h"
#include "core/pattern.h"

#include <vector>

namespace homotex {

// Per triangle: texels per world unit along its edges over the target 1 / texel_size, the edge
// farthest from 1 among those at least half a texel long (edges, unlike areas, stay well measured
// on slivers). 1 is the target.
std::vector<double> texel_density_ratios(const Mesh& m, const Atlas& atlas);

// Bilinear sample of a page at page position (x, y) (texel centres at i + 0.5, as a glTF viewer
// samples with texture coordinates (x / width, y / height)), edges clamped.
Color sample_page(const Image& page, double x, double y);

struct SeamStats {
    long edges = 0;                  // seam edges measured
    long rim_edges = 0;              // seam edges on a rim, left out (below)
    long samples = 0;
    double median = 0, p99 = 0, max = 0;   // 8-bit levels: largest channel difference per sample
};

// For every mesh edge whose two sides are laid out apart, both sides' colours sampled bilinearly at
// points along the edge (one per texel of its length, at least 2), after 8-bit quantization as a
// PNG stores them. With `grid` (a level set's sample box), the edges whose two ends lie on one of
// its faces are rims, where the surface inside the grid meets the cap that closes it at the
// border: there the mapping itself turns from the surface's frames to the face's plane (as in the
// ray-caster), so the two sides differ by design; they are counted apart and left out.
SeamStats measure_seams(const Mesh& m, const Atlas& atlas, const std::vector<Image>& pages, const Box* grid = nullptr);

// The atlas utilization: texels whose centre lies inside a triangle over all page texels.
double utilization(const Atlas& atlas, long inside_texels);

}  // namespace homotex
