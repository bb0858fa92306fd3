// How the patches of a Bezier set meet: shared boundary curves (joins), edges collapsed to a point
// (poles), one orientation for every connected set of patches, and the continuity of each join.
#pragma once

#include "core/bezier.h"
#include "core/box.h"

#include <array>
#include <optional>
#include <vector>

namespace homotex {

// A side of a patch, in the counter-clockwise order of its parameter square (u right, v up):
// 0: v = 0 (u from 0 to 1), 1: u = 1 (v from 0 to 1), 2: v = 1 (u from 1 to 0), 3: u = 0 (v from 1 to 0).
struct PatchSide {
    int patch = 0;
    int side = 0;
};

// The side's boundary curve at t in [0, 1] along that order, as (u, v).
Vec2 side_param(int side, double t);

// Two sides with the same control polygon, run in opposite directions (as the sides of
// consistently oriented patches are): a's t is b's 1 - t.
struct PatchJoin {
    PatchSide a, b;
    double max_angle = 0;   // degrees: the largest angle between the two patches' normals along the join
};

struct PatchTopology {
    std::vector<PatchJoin> joins;
    std::vector<std::array<int, 4>> side_join;   // per patch and side: its join (index into joins), or -1
    std::vector<PatchSide> poles;   // sides collapsed to one point
    std::vector<PatchSide> open;   // sides on no join that are no pole: holes, or joins that are not whole sides
    std::vector<int> flipped;   // patches whose v was reversed so that every join runs both ways
    int unorientable = 0;   // joins that still run the same way (a one-sided set of patches)
    int components = 0;   // connected sets of patches
    // Joins whose normals differ by more than this many degrees: the patches meet with only C0
    // continuity (a crease), and the pattern, which follows the normal, has a seam there.
    double crease_angle = 0.5;
    std::vector<std::size_t> creases() const;   // indices into joins
};

// Finds the joins (control polygons equal within `tolerance` world units, either way round) and the
// poles, orients the patches (reversing v of those that run against their neighbours, then every
// connected set with at least one join so that its normals point away from the volume it bounds,
// by the sign of that volume), and measures each join's normal angle at 17 points.
// Reorders nothing: patch indices stay those of the file.
PatchTopology orient_patches(std::vector<BezierPatch>& patches, double tolerance);

// The frame the mapping sees at (u, v) of patch p. Bicubic patches that meet with C1 (even G1)
// continuity still differ in curvature across the join, and the mapping's instance counts follow
// the curvature (docs/mapping.md §4), so the pattern would step there. Within `blend` world units of a
// smooth join (no crease) the shape operator is therefore moved towards the neighbour's:
// W + (phi / 2) (W_other(j) - W_self(j)), j the join point across from (u, v), phi falling
// smoothly from 1 at the join to 0 at `blend` (3 x^2 - 2 x^3 of the distance's complement), so
// both sides see the mean at the join. Points beyond the patch's side (gutter texels) take phi 1.
// Where more than two patches meet, the corrections of the two sides add. blend 0: patch_frame.
std::optional<SurfaceFrame> joined_frame(const std::vector<BezierPatch>& patches, const PatchTopology& topo, int p, double u, double v, double blend);

}   // namespace homotex
