// The mapping's quality measures of docs/mapping.md §7: area scale and anisotropy of the pattern on the
// surface, from the Jacobian d(px,py)/ds over an orthonormal tangent frame.
#pragma once

#include "core/mapping.h"

#include <functional>
#include <optional>
#include <vector>

namespace homotex {

struct ScaleSample {
    double area = 0;   // sqrt(s1 s2) / density; ideal 1
    double anisotropy = 0;   // s1 / s2; ideal 1 (infinite where s2 = 0)
};

// Finds the surface frame nearest a point (a projection onto the surface).
using FrameAt = std::function<std::optional<SurfaceFrame>(const Vec3&)>;

// The slope at a point from the one-sided slopes either side of it (fwd, back) and the central
// one: the central, where both halves agree (in direction, and to within a tenth); else a turning
// point of h (the mirrored tiling's fold, where the slope turns from S to -S) lies between the
// ends, and the central difference would average the slopes either side of it: the half on the
// point's side is the one that does not cross it, the steeper. (Over a step of a fraction of a
// texel, the curvature and the variation of S change the slope by far less than a tenth.)
double slope_across_turns(double fwd, double back, double central);

// Differences of the mapping's uv over steps of `step` world units either side along fr.T1 and
// fr.T2 (each end moved back onto the surface by frame_at), per coordinate slope_across_turns.
// Nothing where a neighbour cannot be projected.
std::optional<ScaleSample> measure_scale(const FrameAt& frame_at, const SurfaceFrame& fr, const MappingParams& p, double step);

struct ScaleStats {
    int count = 0;
    double area_p5 = 0, area_median = 0, area_p95 = 0;
    double aniso_median = 0, aniso_p95 = 0;
};
ScaleStats summarize(const std::vector<ScaleSample>& s);

// p-th percentile (p in [0,100]) by linear interpolation between order statistics; v is reordered.
double percentile(std::vector<double>& v, double p);

// n points spread evenly over the unit sphere (the Fibonacci lattice), deterministic.
std::vector<Vec3> fibonacci_sphere(int n);

}   // namespace homotex
