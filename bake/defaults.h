// The bake's defaults and shared constants, each named once with its reason. The option structs
// (AtlasOptions, BakeParams, VolumeBakeOptions) take their defaults from here, and `homotex bake`
// takes its flags' defaults from those structs.
#pragma once

#include <cstddef>

namespace homotex::defaults {

// The largest page side, texels: 4096 x 4096 is what desktop and mobile GPUs and the web's
// viewers (WebGL 2) take as one texture, and a 4096 page holds the head's skin at 103 texels
// per 12 mm pattern instance (docs/bake.md, "The texel size").
inline constexpr int max_texture = 4096;

// Texels evaluated around every chart: a bilinear lookup inside a triangle reads up to 1.5 texels
// away, the first mip level (2x2 texels) up to about 4 (docs/bake.md, "Gutter").
inline constexpr int gutter = 4;

// How near, in texels, a chart's triangles may come to one another in the plane before they must
// show the same surface: the gutter, and the two texels a bilinear lookup at its edge reaches.
inline constexpr int chart_reach(int gutter) { return gutter + 2; }

// The automatic texel size keeps the atlas within this many pages (and warns when it must coarsen
// the texel for it), raising the texel by texel_raise a try.
inline constexpr int auto_max_pages = 4;
inline constexpr double texel_raise = 1.1;

// The coarsest automatic texel: a pattern instance spans at least this many texels.
inline constexpr double texels_per_instance_least = 64;

// A volume's surface is decimated to at most this many triangles: the head's skin keeps its
// shape within half a voxel, and the asset stays a few MB of geometry.
inline constexpr std::size_t max_triangles = 200000;

}   // namespace homotex::defaults
