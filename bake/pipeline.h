// The bake route as library calls: a volume (or Bezier patches) and a pattern in; the surface, its
// atlas and texels, and every stage's report out. `homotex bake`, the benches and the tests call
// these; the options' defaults are the CLI's defaults. Reading files, printing, writing glTF and
// the report are the caller's. Deterministic at any thread count, as every stage is.
#pragma once

#include "bake/bake.h"
#include "core/cavity.h"
#include "core/fill.h"
#include "core/smooth_choice.h"
#include "core/surface_box.h"
#include "extract/carve.h"
#include "extract/components.h"
#include "extract/decimate.h"
#include "extract/fine_extract.h"
#include "extract/patch_joins.h"
#include "extract/mesh_analysis.h"
#include "extract/tessellate.h"

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace homotex {

// --cavity: the object carved by an image's intensity (docs/mapping.md §8).
struct CavityOptions {
    const Image* image = nullptr;   // none: no carving
    CavitySpec spec;
    int supersample = 2;   // fine samples per voxel along each axis for the carved surface, 1 .. 8
};

struct VolumeBakeOptions {
    std::optional<double> iso;   // none: the volume's suggestion (volume_stats), with its caution as a warning
    Inside inside = Inside::greater;
    bool outer = true;   // only the surface seen from outside (fill_cavities; --surfaces outer)
    ComponentFilter keep;   // connected components kept (all)
    std::optional<int> extract_supersample;   // K; none: extract_level_set's choice (not for a carved surface)
    std::size_t max_triangles = defaults::max_triangles;   // decimated to at most this many; 0: not decimated
    double max_error = 0;   // the decimation's bound, world units; 0: half a voxel
    std::optional<double> pattern_smooth;   // the mapping field's width; none: PatternSmoothing's choice
    CavityOptions cavity;
    BakeParams bake;   // pattern size, texel size, pages, mapping, seams; progress and warn serve every stage
};

// What bake_volume did, stage by stage: the report's sources.
struct VolumeBake {
    VolumeStats stats;   // of the volume as given
    double iso = 0;
    FillReport fill;   // outer only
    SurfaceBoxInfo box;   // the mapping's box
    std::unique_ptr<PatternSmoothing> smoothing;   // the width chosen and why (holds the smoothed field)
    SupersampleChoice supersampling;   // the level set's mesh (not carved)
    CavityParams cavity;   // carved only
    CarveStats carve;   // carved only
    std::size_t extracted = 0;   // triangles before the components were filtered
    ComponentReport components;
    DecimateReport decimation;
    Mesh mesh;   // the surface baked
    BakeResult bake;
    std::map<std::string, double> seconds;   // fill, box, smooth, extract, decimate, atlas, bake, seams (when solved), quality
};

// Fills (outer), extracts or carves, keeps components, decimates, sizes the box and bakes. Throws
// InputError naming `source` for an iso outside the data, no surface at iso, or an atlas that
// cannot fit.
VolumeBake bake_volume(const Volume& input, const Image& pattern, const VolumeBakeOptions& opt, const std::string& source);

struct PatchBakeOptions {
    double max_error = 0;   // the tessellation's chordal error; 0: 0.1% of the control points' bounding-box diagonal
    std::optional<double> join_blend;   // world units the curvature is blended over across smooth joins; none: half the pattern size
    BakeParams bake;
};

struct PatchesBake {
    PatchTopology topology;
    PatchMesh mesh;
    double max_error = 0, join_blend = 0;   // as used
    Box box, surface;   // the mapping's box; the tessellation's bounds
    BakeResult bake;
    std::map<std::string, double> seconds;   // joins, tessellate, atlas, bake, seams (when solved), quality
};

// Orients and joins the patches (reorienting `patches` where they disagree), tessellates them
// and bakes the texels at their true (u, v). Throws InputError naming `source` when every
// control point is the same point or the atlas cannot fit.
PatchesBake bake_bezier(std::vector<BezierPatch>& patches, const Image& pattern, const PatchBakeOptions& opt, const std::string& source);

}   // namespace homotex
