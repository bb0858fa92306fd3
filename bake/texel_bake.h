// Texel evaluation: every texel of every chart, gutter included, carried from its triangle's plane
// to the surface (onto the level set, docs/mapping.md §2, or to its (u, v) on a Bezier patch), mapped
// (§3-6) and written as colour.
#pragma once

#include "bake/atlas.h"
#include "core/bezier.h"
#include "extract/patch_joins.h"
#include "core/image.h"
#include "core/mapping.h"
#include "core/mapping_analysis.h"

#include <functional>
#include <optional>

namespace homotex {

struct TexelBakeOptions {
    MappingParams map;
    // Where the mapping's normal and shape operator come from: a smoothed copy of the volume
    // (--pattern-smooth), or nothing for the surface's own field.
    const Field* mapping_field = nullptr;
    // true: texel points are moved onto the level set first (the mesh is an extracted level set).
    // false: they are mapped where they are, with the frame of the level set through them (a
    // carved surface, which is no level set of the field: docs/mapping.md §8).
    bool project = true;
    double join_blend = 0;   // patches: world units over which curvature is blended across smooth joins (joined_frame)
    int scale_every = 64;   // one inside texel in this many also gets docs/mapping.md §7's scale measured
    std::function<void(double)> progress;   // fraction done; called from worker threads, one at a time
};

struct TexelBakeResult {
    std::vector<Image> pages;   // one per atlas page, the pattern's channel count (3 or 4)
    long inside_texels = 0;   // texel centres inside a triangle
    long gutter_texels = 0;   // evaluated outside every triangle, within the gutter
    long planar_texels = 0;   // off the surface (caps at the grid's border): mapped with their triangle's plane
    double max_move = 0;   // farthest an inside texel moved from its triangle to the surface, world units (gutter texels' points lie off the triangle)
    std::vector<ScaleSample> scale;   // docs/mapping.md §7 at a deterministic sample of inside texels
};

// Bakes the pattern into the atlas's pages. `pattern` is sampled as is: prefilter it for the
// texel footprint first (prefilter_pattern). oneTBB-parallel over charts; the bytes do not depend
// on the thread count. Texels no chart reaches get the pattern's mean colour.
TexelBakeResult bake_texels(const Mesh& m, const Atlas& atlas, const LevelSet& surface, const Image& pattern, const TexelBakeOptions& opt);

// The same for a mesh tessellated from Bezier patches (the patches and topology as tessellate()
// saw them, oriented): every texel is evaluated at its true (u, v) on its triangle's patch, the
// (u, v) of its barycentric coordinates (extrapolated beyond the patch's edge for gutter texels),
// with joined_frame(..., opt.join_blend), its position clamped into the box. opt.mapping_field
// and opt.project do not apply.
TexelBakeResult bake_patch_texels(const PatchMesh& pm, const std::vector<BezierPatch>& patches, const PatchTopology& topo, const Atlas& atlas,
                                  const Image& pattern, const TexelBakeOptions& opt);

}   // namespace homotex
