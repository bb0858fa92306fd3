// The reference ray-caster (docs/mapping.md §9): the paper's own method, the pattern evaluated per ray.
// `surface` finds the first crossing of the B-spline level set along each ray and colours it with
// the mapping the baker calls (mapping_frame, shade_frame); `paint` composites samples through a
// transfer function with the pattern modulating every sample's colour (the paper's §4.1).
#pragma once

#include "core/camera.h"
#include "core/cavity.h"
#include "core/image.h"
#include "core/mapping.h"
#include "core/value_blocks.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace homotex {

enum class RayMode { surface, paint };
enum class Shading { unlit, lambert };

// Parse "surface"/"paint" and "unlit"/"lambert"; throw InputError naming `what` otherwise.
RayMode parse_ray_mode(const std::string& s, const std::string& what = "--mode");
Shading parse_shading(const std::string& s, const std::string& what = "--shading");

// The headlight both the ray-caster and the mesh renderer use: ambient 0.25, diffuse 0.75 from the
// eye. N and L (towards the eye) unit.
inline double lambert_factor(const Vec3& N, const Vec3& L) { return 0.25 + 0.75 * std::max(0.0, N.dot(L)); }

struct PaintOptions {
    // Opacity ramps from 0 at iso to full at iso + width on the object's side (value units);
    // 0: a tenth of the volume's value range.
    double width = 0;
    // World units of full-opacity material that make 95% opacity; 0: one voxel (smallest spacing).
    double depth = 0;
    double stop = 0.99;   // early ray termination at this accumulated opacity
};

struct RaycastOptions {
    Camera camera;
    int width = 512, height = 512;
    int samples = 1;   // rays per pixel along each axis (samples^2 per pixel), averaged
    RayMode mode = RayMode::surface;
    Shading shading = Shading::unlit;
    MappingParams map;   // box, density, kind: as the bake's
    const Field* mapping_field = nullptr;   // --pattern-smooth's field, or nothing
    double step = 0;   // world units between samples; 0: half the smallest spacing
    PaintOptions paint;
    // Set: render the carved surface {g = 0} (docs/mapping.md §8) instead of the level set, its points
    // mapped where they are (mapping_frame_at), as a carved bake maps its texels. Surface mode only.
    const CarvedField* carved = nullptr;
    std::function<void(double)> progress;   // fraction done; from worker threads, one at a time
};

struct RaycastStats {
    long rays = 0, hits = 0;
    long pattern_evaluations = 0;   // mapped points (one per hit in surface mode, per sample in paint)
    long field_evaluations = 0;   // B-spline values taken while marching and bisecting
};

struct RayHit {
    double t = 0;
    Vec3 P = Vec3::Zero();
    int cap_axis = -1;   // >= 0: the ray entered the object through the cap on this axis (grid border)
    int cap_sign = 0;   // the cap's outward side along cap_axis
};

// The ray's entry and exit of the grid box grown by half a voxel (where Marching Cubes puts its
// caps). Nothing when the ray misses it.
std::optional<std::array<double, 2>> grid_interval(const Volume& v, const Vec3& o, const Vec3& d);

// The first crossing of the level set along o + t d (d unit), t in [t0, t1]: steps of at most
// `step` (empty blocks skipped whole), then bisection to |f - iso| < 1e-6 of the data range.
// A ray that enters the grid box inside the object hits the cap there (at t0). `evaluations`
// counts field values taken.
std::optional<RayHit> first_crossing(const LevelSet& ls, const ValueBlocks& blocks, const Vec3& o, const Vec3& d, double t0, double t1, double step,
                                     long* evaluations = nullptr);

// The same for the carved field's zero set; `decided`: carved.decide_blocks(blocks, 0).
std::optional<RayHit> first_crossing(const CarvedField& carved, const ValueBlocks& blocks, const std::vector<signed char>& decided, const Vec3& o,
                                     const Vec3& d, double t0, double t1, double step, long* evaluations = nullptr);

// The colour the ray-caster gives a hit: the baker's code path (mapping_frame, then shade_frame).
// A cap hit is mapped like the baker's cap texels: from the level set within a voxel when there
// is one, else with the cap's own plane.
Color hit_colour(const LevelSet& ls, const Field* mapping_field, const MappingParams& map, const Image& pattern, const RayHit& hit);

// The unit outward normal the lambert shading uses at a hit: the surface field's (not the
// mapping field's), the cap's plane at a cap.
Vec3 hit_normal(const LevelSet& ls, const RayHit& hit);

// Renders the view: RGBA, colour averaged over the pixel's rays that hit, alpha the fraction of
// them that hit (paint: the mean accumulated opacity). `pattern` is sampled as given: prefilter it
// for the pixel footprint first (pixel_footprint, prefilter_pattern). Tiles run in parallel with
// oneTBB; the bytes do not depend on the thread count.
Image raycast(const LevelSet& ls, const Image& pattern, const RaycastOptions& opt, RaycastStats* stats = nullptr);

}   // namespace homotex
