// What the baked atlas delivers, measured from the atlas and its pages alone: texel density per
// triangle, and how well the colours agree where two sides of an edge are laid out apart (seams).
#pragma once

#include "bake/atlas.h"
#include "core/box.h"
#include "core/image.h"
#include "core/pattern.h"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace homotex {

// Per triangle: texels per world unit along its edges over the target 1 / texel_size, the edge
// farthest from 1 among those at least half a texel long (edges, unlike areas, stay well measured
// on slivers). 1 is the target.
std::vector<double> texel_density_ratios(const Mesh& m, const Atlas& atlas);

// Bilinear sample of a page at page position (x, y) (texel centres at i + 0.5, as a glTF viewer
// samples with texture coordinates (x / width, y / height)), edges clamped.
Color sample_page(const Image& page, double x, double y);

// A mesh edge whose two sides are laid out apart: on side A (triangle t) it runs from a0 to a1 on
// page pa, on side B (triangle u) from b0 to b1 on page pb (page texel coordinates).
struct SeamEdge {
    std::size_t t = 0, u = 0;
    int pa = 0, pb = 0;
    Eigen::Vector2d a0, a1, b0, b1;
    double length = 0;   // world units
    bool border = false;   // between two charts (else a crack inside one)
};

// The seam edges in triangle order (each once), without the rims on `grid`'s faces (see
// measure_seams), whose number goes to *rims.
std::vector<SeamEdge> seam_edges(const Mesh& m, const Atlas& atlas, const Box* grid, long* rims = nullptr);

struct SeamFigures {
    long edges = 0, samples = 0;
    double median = 0, p99 = 0, max = 0;   // 8-bit sRGB levels: largest channel difference per sample
};

constexpr int seam_levels = 3;   // mip levels 0, 1, 2

struct SeamStats {
    long edges = 0;   // seam edges measured
    long rim_edges = 0;   // seam edges on a rim, left out (below)
    long samples = 0;
    double median = 0, p99 = 0, max = 0;   // level 0, every kind (levels[0])
    std::array<SeamFigures, seam_levels> levels;   // every seam edge, by mip level
    SeamFigures borders, cracks;   // level 0: edges between charts, and cut inside one chart
};

// For every mesh edge whose two sides are laid out apart, both sides' colours sampled at points
// along the edge (one per texel of its length, at least 2) as a viewer samples an sRGB texture:
// the page quantized to 8 bits, decoded to linear light, bilinear, encoded again; at mip levels 1
// and 2 from the levels a viewer builds (each texel the linear mean of the 2 x 2 below it, stored
// at 8 bits). The figures are by level, and at level 0 by kind: chart borders, and cracks inside a
// chart (an edge its unfolding cut). With `grid` (a level set's sample box), the edges whose two
// ends lie on one of its faces are rims, where the surface inside the grid meets the cap that
// closes it at the border: there the mapping itself turns from the surface's frames to the face's
// plane (as in the ray-caster), so the two sides differ by design; they are counted apart and
// left out. oneTBB-parallel, the same figures at any thread count.
SeamStats measure_seams(const Mesh& m, const Atlas& atlas, const std::vector<Image>& pages, const Box* grid = nullptr);

// The atlas utilization: texels whose centre lies inside a triangle over all page texels.
double utilization(const Atlas& atlas, long inside_texels);

}   // namespace homotex
