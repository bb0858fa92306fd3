// The bake stage as one call: texel size, atlas, pattern prefilter, texel evaluation, and the
// quality measures of the result. Plain data in and out; the CLI reads, extracts and exports.
#pragma once

#include "bake/atlas.h"
#include "bake/atlas_quality.h"
#include "bake/seam_solve.h"
#include "bake/texel_bake.h"

#include <functional>
#include <string>
#include <vector>

namespace homotex {

struct BakeParams {
    double pattern_size = 10;   // world units per pattern instance (1 / density); > 0
    double texel_size = 0;   // world units per texel; 0: automatic (bake_mesh: one page filled, 64 to pattern-width texels per instance)
    int auto_max_pages = defaults::auto_max_pages;   // the automatic texel size keeps the atlas within this many pages
    int max_texture = defaults::max_texture;
    int gutter = defaults::gutter;
    MappingKind mapping = MappingKind::homotopy;
    Box box;   // the mapping's box (surface_box)
    const Field* mapping_field = nullptr;   // --pattern-smooth's field, or nothing
    bool project = true;   // false: the mesh is not the level set (a carved surface); see TexelBakeOptions
    double join_blend = 0;   // patches: see TexelBakeOptions
    int scale_every = 64;
    bool solve_seams = true;   // seam-aware texels after the evaluation (bake/seam_solve.h; off: --no-seam-solve)
    std::function<void(const std::string& stage, double fraction)> progress;
    std::function<void(const std::string& message)> warn;
};

struct BakeStats {
    double texel_size = 0;
    double pattern_pixels_per_texel = 0;   // before prefiltering
    int prefiltered_width = 0, prefiltered_height = 0;
    double utilization = 0;
    double density_min = 0, density_p5 = 0, density_median = 0, density_p95 = 0, density_max = 0;
    SeamStats seams;
    SeamSolveStats seam_solve;   // zero when not solved
    ScaleStats scale;
    double seconds_atlas = 0, seconds_texels = 0, seconds_seams = 0, seconds_quality = 0;
};

struct BakeResult {
    Atlas atlas;
    TexelBakeResult texels;
    std::vector<Mesh> parts;   // one per page, with uvs (atlas_meshes)
    BakeStats stats;
};

// The pattern as the bake samples it at texel size `texel`: averaged over 2.5 texels
// (prefilter_pattern; a box at least two texels wide passes almost nothing at the texel grid's
// Nyquist frequency, where bilinear filtering would rebuild the pattern differently on the two
// sides of a chart border). What the consistency checks evaluate the mapping with.
Image bake_pattern(const Image& pattern, double texel, double pattern_size);

// Bakes `pattern` onto mesh m (a surface of ls) at the given size. Throws InputError naming
// `source` when the atlas cannot fit (a triangle larger than a page, or too many pages at an
// explicit texel size). Deterministic at any thread count.
BakeResult bake_surface(const Mesh& m, const LevelSet& ls, const Image& pattern, const BakeParams& p, const std::string& source);

// The same for a mesh tessellated from Bezier patches: texels at their true (u, v) on the
// patches (bake_patch_texels). p.mapping_field and p.project do not apply.
BakeResult bake_patches(const PatchMesh& pm, const std::vector<BezierPatch>& patches, const PatchTopology& topo, const Image& pattern, const BakeParams& p,
                        const std::string& source);

}   // namespace homotex
