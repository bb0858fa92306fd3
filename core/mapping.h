// The whole pattern mapping as one function: a surface frame in, pattern coordinates and colour
// out (docs/mapping.md §3-6). Beside it the two baselines the project is compared against.
#pragma once

#include "core/box.h"
#include "core/pattern.h"

#include <optional>
#include <span>

namespace homotex {

enum class MappingKind {
    homotopy,   // size-preserving pattern mapping (the paper)
    envmap,   // the normal's hit on the box, one fixed tiling per wall: S = F * density, no R
    triplanar,   // world-space projection along x, y and z, blended by |N_i|^sharpness
};

// Parses "homotopy", "envmap", "triplanar"; throws InputError naming `what` otherwise.
MappingKind parse_mapping(const std::string& s, const std::string& what = "--mapping");
const char* mapping_name(MappingKind k);

struct MappingParams {
    Box box;   // world units; every evaluated point must lie inside
    double density = 0.1;   // pattern instances per world unit (1 / pattern size); > 0
    double eps = 1e-3;   // Jacobian clamp of docs/mapping.md §4
    MappingKind kind = MappingKind::homotopy;
    double triplanar_sharpness = 4;   // blend exponent; larger = narrower blend zones
};

struct MapResult {
    WallHit hit;   // for triplanar: the dominant axis, lambda 0
    Vec2 S = Vec2::Zero();   // instance counts (envmap: the fixed ones; triplanar: 0)
    Vec2 uv = Vec2::Zero();   // pattern coordinates (px, py) in [0,1]
    bool clamped = false;
};

// The surface frame the mapping sees at a point X of space near the surface: X projected onto the
// level set, the normal and shape operator there taken from `mapping_field` when given (the
// smoothed copy of --pattern-smooth; the surface's own field where its gradient vanishes), and the
// position clamped into `box` (the level set may reach a little beyond the box where the volume
// touches the grid's border). Nothing where the projection fails. The baker calls it at texel
// centres, the ray-caster at ray hits: one code path, so the two agree.
std::optional<SurfaceFrame> mapping_frame(const LevelSet& surface, const Field* mapping_field, const Box& box, const Vec3& X, const ProjectOptions& opt = {});

// What mapping_frame's frames are made from, for up to project_batch_most points at once, each with its own
// options: out[i]->P is the frame's position (in the box) and out[i]->s the sample its normal and
// shape operator come from, so mapping_frame(surface, mapping_field, box, X[i], *opt[i]) is
// frame_from_sample(out[i]->P, out[i]->s, surface.inside). Each step is taken for all points
// before the next, so one point's field evaluations overlap another's.
void mapping_samples(const LevelSet& surface, const Field* mapping_field, const Box& box, std::span<const Vec3> X, std::span<const ProjectOptions* const> opt,
                     std::span<std::optional<SurfaceSample>> out);

// The frame at X itself, without moving it: the level set of the mapping field (or, where its
// gradient vanishes, the surface's field) through X, position clamped into `box`. For surfaces
// that are not a level set of the field (carved ones, docs/mapping.md §8), whose points are mapped where
// they are. Nothing where both gradients vanish.
std::optional<SurfaceFrame> mapping_frame_at(const LevelSet& surface, const Field* mapping_field, const Box& box, const Vec3& X);

// Pattern coordinates at a surface frame. For triplanar, uv is the dominant projection's.
MapResult map_frame(const SurfaceFrame& fr, const MappingParams& p);

// Colour at a surface frame: the pattern at map_frame's uv, or for triplanar the blend of the
// three projections.
Color shade_frame(const SurfaceFrame& fr, const MappingParams& p, const Image& pattern);

// Triplanar's per-axis coordinates: the mirrored tiling of world position times density, the same
// 0..1..0 path the homotopy uses, so the pattern's bottom/left edges meet as on the box.
Vec2 triplanar_uv(const Vec3& P, int axis, double density);

}   // namespace homotex
