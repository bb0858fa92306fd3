// The homotopy mapping (docs/mapping.md §2-5) for several surface points at once, the baker's batches of
// texels: the points sit in the lanes of vectors (core/lanes.h), so one point's chain of square
// roots and divisions overlaps the others' and each instruction serves four. The arithmetic is
// the kernels frame_from_sample, wall_hit, wall_ratios and homotopy run (core/mapping_kernel.h),
// so every point gets the bits map_frame gives it alone.
#pragma once

#include "core/lanes.h"
#include "core/mapping.h"

#include <span>

namespace homotex {

// One point: its frame is frame_from_sample(P, *sample, inside) when sample is given, else *frame.
struct LanePoint {
    Vec3 P = Vec3::Zero();   // in the box
    const FieldSample* sample = nullptr;
    const SurfaceFrame* frame = nullptr;
};

constexpr std::size_t map_lanes_width = lanes::width;

// map_frame(frame of in[i], p).uv for up to map_lanes_width points, into uv[i]. Homotopy only;
// the same checks as map_frame (a point outside the box, a zero normal) end the program the same way.
void map_lanes(std::span<const LanePoint> in, Inside inside, const MappingParams& p, std::span<Vec2> uv);

}   // namespace homotex
