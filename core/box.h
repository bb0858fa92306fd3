// The box of docs/mapping.md §3-4: where the normal hits it, and the ratio of wall step to surface step
// that gives the instance counts S_a, S_b (paper Eq. 1, 5, 7-11).
#pragma once

#include "core/frame.h"

#include <Eigen/Dense>
#include <string>

namespace homotex {

using Vec2 = Eigen::Vector2d;

// Axis-aligned box [lo, hi] in world units; hi > lo on every axis.
struct Box {
    Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
    Vec3 size() const { return hi - lo; }
    bool contains(const Vec3& p, double slack = 0) const { return (p.array() >= lo.array() - slack).all() && (p.array() <= hi.array() + slack).all(); }
};

// Where the ray P + lambda N leaves the box.
struct WallHit {
    int axis = 2;   // exit axis i
    int sign = +1;   // +1: the hi wall, -1: the lo wall
    int a = 0, b = 1;   // wall axes: X -> (y,z), Y -> (x,z), Z -> (x,y)
    double lambda = 0;   // world units along N
    Vec3 hit = Vec3::Zero();
    Vec2 w = Vec2::Zero();   // wall coordinates in [0,1]
};

// "+x", "-y", ...
std::string wall_name(const WallHit& h);

// The exit wall: smallest lambda_j over axes with N_j != 0; ties go to the lower axis index.
// P must lie inside the box (a point outside is a caller's bug: HOMOTEX_CHECK); N must be unit.
WallHit wall_hit(const Box& box, const Vec3& P, const Vec3& N);

struct WallRatios {
    Vec2 R = Vec2::Zero();   // wall length per surface length along D_a, D_b
    Vec2 S = Vec2::Zero();   // instance counts F_a * density / R_a, F_b * density / R_b
    Eigen::Matrix2d J = Eigen::Matrix2d::Zero();   // columns: (dHit_a, dHit_b) per unit tangent step
    bool clamped = false;   // the eps clamp of docs/mapping.md §4 was active on either axis
};

// docs/mapping.md §4 from a frame's tangents and dN along them. Non-orthonormal tangents (patches) are
// first replaced by an orthonormal pair of the same plane, with dN transformed linearly, so the
// clamp means the same thing for volumes and patches. density: pattern instances per world unit.
WallRatios wall_ratios(const Box& box, const WallHit& hit, const SurfaceFrame& fr, double density, double eps = 1e-3);

// The orthonormal tangent pair wall_ratios works in: the frame's own when it is orthonormal, else
// Gram-Schmidt on T1, T2 with dN carried along linearly (D1, D2: dN along the new T1, T2).
void orthonormal_tangents(const SurfaceFrame& fr, Vec3& T1, Vec3& T2, Vec3& D1, Vec3& D2);

}   // namespace homotex
