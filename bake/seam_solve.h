// Seam-aware texel values: after the texels are evaluated, the texels that bilinear lookups on
// either side of a seam read are moved, as little as they can, so that both sides show the same
// colour along the seam (the least-squares problem of Liu, Ferguson, Jacobson and Gingold,
// "Seamless: seam erasure and seam-aware decoupling of shape from mesh resolution", 2017; the
// choices and figures: docs/bake.md, "Seams").
#pragma once

#include "bake/atlas.h"
#include "core/box.h"
#include "core/image.h"

#include <vector>

namespace homotex {

struct SeamSolveOptions {
    // The weight of a texel's squared change against the seam integral (per page texel of edge
    // length): small, so the seams close; not zero, so every texel is held. A texel no chart
    // owns (read only where the gutter is narrower than a texel) weighs unowned_weight times as much.
    double data_weight = 1e-4, unowned_weight = 0.1;
    int iterations = 8;   // conjugate-gradient steps per solve
    int bound_rounds = 2;   // solves: the first, then with the texels it took out of [0, 1] held at the bound
    double bound_slack = 1e-4;   // how far past a bound counts (linear light)
};

struct SeamSolveStats {
    long seam_edges = 0;   // edges in the energy (chart borders and cracks, rims left out)
    long rows = 0;   // quadrature points of the seam integral
    long texels = 0;   // page texels the rows read (the unknowns)
    long changed = 0;   // of them, those whose value changed
    long held = 0;   // texel channels held at a bound of [0, 1]
    int rounds = 0;   // solves (the first, then one per round of holding)
};

// For each channel in linear light (the pages are sRGB, which viewers decode before they filter;
// alpha as it is), minimises the seam energy plus a data term over the texels bilinear lookups
// along the seams read:
//
//   sum over seam edges of the integral along the edge of s^2 (A's lookup - B's lookup)^2
//     + data_weight * sum over those texels of (value - evaluated value)^2
//
// (the integral by 2-point Gauss quadrature on every piece between bilinear cells, weighted by the
// edge's length in page texels; s the slope of the sRGB encoding at the colour the evaluated
// texels give there, 1 for alpha, so that the difference is weighed as a viewer sees it, in
// encoded levels; mip level 0 only: docs/bake.md says why). The solver is `iterations` steps of
// Jacobi-preconditioned conjugate gradients on the normal equations, from the evaluated values;
// then the texels it took out of [0, 1] are held at the bound they crossed and the rest solved
// again (bound_rounds solves in all); the result is clamped and written back, texels it did not
// move untouched. The seams are those measure_seams measures: edges whose two sides are laid out
// apart, except rims on `grid`'s faces. oneTBB-parallel; every sum over a fixed partition joined
// in order, so the result is the same at any thread count.
SeamSolveStats solve_seams(const Mesh& m, const Atlas& atlas, std::vector<Image>& pages, const Box* grid, const SeamSolveOptions& opt = {});

}   // namespace homotex
