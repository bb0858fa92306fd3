// Bezier patches (the paper's §3, docs/mapping.md §2 for parametric surfaces): evaluation with first and
// second derivatives, the frame from the surface itself (no volume), and the classic .bpt file.
#pragma once

#include "core/box.h"
#include "core/frame.h"

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace homotex {

struct BezierPatch {
    int n = 3, m = 3;   // degrees along u and v, 1 .. 7
    std::vector<Vec3> P;   // (n + 1) (m + 1) control points, P[i (m + 1) + j]: i along u, j along v
    const Vec3& at(int i, int j) const { return P[std::size_t(i) * std::size_t(m + 1) + std::size_t(j)]; }
};

// S(u, v) and its partial derivatives, from the Bernstein form (u, v in [0, 1]).
struct PatchPoint {
    Vec3 S, Su, Sv, Suu, Suv, Svv;
};
PatchPoint evaluate(const BezierPatch& p, double u, double v);

// The bounds of every control point: the patches lie within them (a Bezier patch lies in the
// convex hull of its control points), though the surface's own bounds may be smaller.
Box control_box(const std::vector<BezierPatch>& patches);

// S(u, v) by de Casteljau's repeated linear interpolation: the reference evaluate() is tested against.
Vec3 de_casteljau(const BezierPatch& p, double u, double v);

// The frame at (u, v): P = S, N = Su x Sv / |Su x Sv|, tangents Su and Sv with dN along them,
// N_u = (I - N N^T)(Suu x Sv + Su x Suv) / |Su x Sv| (and N_v likewise), so W follows
// (frame_from_tangents). Where Su x Sv vanishes (an edge collapsed to a point: the teapot's lid and
// bottom poles) the limit normal is taken: the frame of the point 1e-6 towards the patch's centre
// in (u, v), with P kept. Nothing when no nearby point has independent tangents either.
std::optional<SurfaceFrame> patch_frame(const BezierPatch& p, double u, double v);

// Reads the classic teapot format: the number of patches, then for each its degrees "n m" and
// (n + 1)(m + 1) control points "x y z", one per line (i along u slowest, j along v fastest;
// commas may separate the numbers; blank lines and # comments are skipped). Throws InputError
// "PATH: line L: problem" for wrong counts, non-numbers, degrees outside 1 .. 7 and truncation.
std::vector<BezierPatch> read_bpt(const std::string& path);

// The same from a stream; `path` names it in errors.
std::vector<BezierPatch> parse_bpt(std::istream& in, const std::string& path);

}   // namespace homotex
