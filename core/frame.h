// The surface frame at a point of the level set (docs/mapping.md §2): position P, unit outward normal N,
// shape operator W (dN = W dP for tangent dP), and an orthonormal tangent pair with dN along each.
#pragma once

#include "core/bspline.h"

#include <optional>
#include <span>

namespace homotex {

struct SurfaceFrame {
    Vec3 P = Vec3::Zero();
    Vec3 N = Vec3::UnitZ();
    Mat3 W = Mat3::Zero();
    Vec3 T1 = Vec3::UnitX(), T2 = Vec3::UnitY();   // tangents (orthonormal for volumes)
    Vec3 dN1 = Vec3::Zero(), dN2 = Vec3::Zero();   // dN along T1 and T2
    bool orthonormal = false;   // T1, T2 known orthonormal (tangent_basis): wall_ratios skips Gram-Schmidt
};

// Which side of the level set is the object: {f >= iso} (default) or {f <= iso}.
enum class Inside { greater, less };

struct ProjectOptions {
    double tolerance = 1e-6;   // stop when |f - iso| < tolerance * |grad f| * min spacing
    int max_steps = 20;
    double max_distance = 0;   // world units a point may move in all; 0: 4 voxels (min spacing)
};

// Moves P onto {f = iso} by Newton steps along the gradient, P <- P - (f - iso) g / |g|^2
// (docs/mapping.md §2). Returns nothing when the gradient vanishes, the steps do not converge, or the
// point would travel farther than max_distance.
std::optional<Vec3> project_to_level(const Field& f, double iso, const Vec3& P, const ProjectOptions& opt = {});
// The most points the batched projection (and mapping_samples, core/mapping.h) takes at once.
constexpr std::size_t project_batch_most = 64;
// The same for up to project_batch_most points at once, each with its own options: out[i] is what
// project_to_level(f, iso, P[i], *opt[i]) returns, bit for bit. The points' steps are interleaved
// (every point's field sample, then every point's step), so one's evaluation overlaps another's.
void project_to_level(const Field& f, double iso, std::span<const Vec3> P, std::span<const ProjectOptions* const> opt, std::span<std::optional<Vec3>> out);

// An orthonormal tangent pair for unit normal N, chosen deterministically (T1 lies in the plane of N
// and the coordinate axis least aligned with it). Any pair gives the same mapping (docs/mapping.md §4).
void tangent_basis(const Vec3& N, Vec3& T1, Vec3& T2);

// The faces of a volume's sample box, numbered 2 axis + side (side 1: the high one). beyond_face:
// the face x lies farthest beyond, in samples (-1: inside the box): where Marching Cubes' cap
// closes a surface at the grid's border, mapped with that face's plane (docs/bake.md, "Caps").
// face_frame: the face's plane as a frame, its outward normal and tangents, no curvature, P zero.
int beyond_face(const Volume& v, const Vec3& x);
SurfaceFrame face_frame(int face);

// The unit outward normal for a gradient: -s g / |g| (s as below); +z where the gradient vanishes,
// for callers that must write some normal (mesh vertices).
inline Vec3 outward_normal(const Vec3& grad, Inside inside = Inside::greater)
{
    const double g = grad.norm();
    if (!(g > 0)) return Vec3::UnitZ();
    return (inside == Inside::greater ? -1.0 : 1.0) * grad / g;
}

// The frame of the level set through P from a field sample there:
// N = -s g/|g|, W = -s (I - N N^T) H / |g|, s = +1 for Inside::greater, -1 for Inside::less.
// Requires |g| > 0.
SurfaceFrame frame_from_sample(const Vec3& P, const FieldSample& s, Inside inside = Inside::greater);

// Builds a frame from a parametric surface's derivatives at one point (docs/mapping.md §2, patches):
// N = Su x Sv / |Su x Sv|, with dN along Su and Sv given.
SurfaceFrame frame_from_tangents(const Vec3& P, const Vec3& Su, const Vec3& Sv, const Vec3& Nu, const Vec3& Nv);

// A point of a level set and the field's sample there: what its frame is made from.
struct SurfaceSample {
    Vec3 P = Vec3::Zero();
    FieldSample s;
};

// A level set {f = iso} of a field, with the side that is the object.
struct LevelSet {
    const Field& field;
    double iso = 0;
    Inside inside = Inside::greater;

    // Projects X onto the level set and returns the frame there (nothing where projection fails).
    std::optional<SurfaceFrame> frame_near(const Vec3& X, const ProjectOptions& opt = {}) const;
    // The same before the frame is made: frame_near is frame_from_sample(P, s, inside) of it.
    std::optional<SurfaceSample> sample_near(const Vec3& X, const ProjectOptions& opt = {}) const;
};

}   // namespace homotex
