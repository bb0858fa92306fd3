#include "bake/pipeline.h"

#include "core/error.h"
#include "core/memory.h"
#include "core/timer.h"

#include <algorithm>
#include <sstream>

namespace homotex {

namespace {

// A stage's progress callback from the options' one (nothing when it has none).
std::function<void(double)> stage_progress(const BakeParams& p, const char* stage)
{
    if (!p.progress) return {};
    return [&p, stage](double fraction) { p.progress(stage, fraction); };
}

// The bake stage's seconds under the report's names (seams only when solved).
void add_bake_seconds(const BakeStats& st, bool solved, std::map<std::string, double>& seconds)
{
    seconds["atlas"] = st.seconds_atlas;
    seconds["bake"] = st.seconds_texels;
    if (solved) seconds["seams"] = st.seconds_seams;
    seconds["quality"] = st.seconds_quality;
}

void warn(const BakeParams& p, const std::string& message)
{
    if (p.warn) p.warn(message);
}

// The level set's mesh, or the carved surface (opt.cavity): the mesh, with what was done in `r`.
Mesh extract_surface(const Volume& v, const LevelSet& ls, const VolumeBakeOptions& opt, VolumeBake& r, std::optional<CarvedField>& carved,
                     const std::string& source)
{
    const Field* mapping_field = r.smoothing->field();
    if (opt.cavity.image) {
        r.cavity = cavity_params(opt.cavity.spec, r.iso, opt.inside, r.stats);
        r.cavity.map.box = r.box.box;
        r.cavity.map.density = 1 / opt.bake.pattern_size;
        r.cavity.map.kind = opt.bake.mapping;
        r.cavity.mapping_field = mapping_field;
        carved.emplace(ls, *opt.cavity.image, r.cavity);
        CarveOptions co;
        co.supersample = opt.cavity.supersample;
        co.progress = stage_progress(opt.bake, "carve");
        co.source = source;
        return extract_carved(*carved, co, &r.carve);
    }
    MarchingCubesOptions mo;
    mo.iso = r.iso;
    mo.inside = opt.inside;
    mo.progress = stage_progress(opt.bake, "extract");
    mo.source = source;
    return extract_level_set(v, ls, mo, opt.extract_supersample, r.supersampling);
}

}   // namespace

VolumeBake bake_volume(const Volume& input, const Image& pattern, const VolumeBakeOptions& opt, const std::string& source)
{
    VolumeBake r;
    Stopwatch clock;
    check_memory(source, working_copies_bytes(input, opt.outer, Field::surface_pad, smoothing_copies(opt.pattern_smooth)),
                 "the volume's working copies (fill, field, smoothing)");

    // 1. The iso, and the outer surface's fill.
    r.stats = volume_stats(input, {});
    r.iso = opt.iso ? *opt.iso : double(r.stats.suggested_iso);
    if (!opt.iso && !r.stats.caution.empty()) warn(opt.bake, source + ": " + r.stats.caution);
    check_iso_in_range(source, r.iso, r.stats);
    std::optional<Volume> filled;
    if (opt.outer) {
        filled = fill_cavities(input, r.iso, opt.inside, &r.fill);
        if (const std::string c = outer_fill_caution(r.fill); !c.empty()) warn(opt.bake, source + ": " + c);
    }
    const Volume& v = filled ? *filled : input;
    r.seconds["fill"] = clock.lap();

    // 2. The field (padded: the caps that close the surface half a voxel outside the grid, and the
    // Newton steps near them, are evaluated from whole rows, not through clamped indices), the
    // mapping's box, and the mapping's variables from a smoothed copy (needed before carving).
    const Field f(v, Field::surface_pad);
    const LevelSet ls{f, r.iso, opt.inside};
    r.box = surface_box(ls, source);
    r.seconds["box"] = clock.lap();
    MappingParams smooth_map;
    smooth_map.box = r.box.box;
    smooth_map.density = 1 / opt.bake.pattern_size;
    smooth_map.kind = opt.bake.mapping;
    r.smoothing = std::make_unique<PatternSmoothing>(opt.pattern_smooth, v, ls, smooth_map);
    r.seconds["smooth"] = clock.lap();

    // 3. The surface: extracted or carved, its components filtered.
    std::optional<CarvedField> carved;
    r.mesh = extract_surface(v, ls, opt, r, carved, source);
    if (r.mesh.triangle_count() == 0) {
        std::ostringstream s;
        s << "no surface at iso " << r.iso << " (data range " << r.stats.min << " .. " << r.stats.max << ")" << (carved ? " after carving" : "");
        throw InputError(source, s.str());
    }
    r.extracted = r.mesh.triangle_count();
    r.mesh = filter_components(r.mesh, opt.keep, &r.components);
    r.seconds["extract"] = clock.lap();

    // 4. Decimation: a carved surface is kept near the carved field's zero set, not the level set.
    if (opt.max_triangles && r.mesh.triangle_count() > opt.max_triangles) {
        DecimateOptions d;
        d.max_triangles = opt.max_triangles;
        d.max_error = opt.max_error;
        d.progress = stage_progress(opt.bake, "decimate");
        d.source = source;
        r.mesh = carved ? decimate(r.mesh, CarvedDistance(*carved, opt.cavity.supersample), d, &r.decimation) : decimate(r.mesh, ls, d, &r.decimation);
    }
    r.seconds["decimate"] = clock.lap();

    // 5. The bake.
    BakeParams bp = opt.bake;
    bp.box = r.box.box;
    bp.mapping_field = r.smoothing->field();
    bp.project = !carved;
    r.bake = bake_surface(r.mesh, ls, pattern, bp, source);
    add_bake_seconds(r.bake.stats, bp.solve_seams, r.seconds);
    return r;
}

PatchesBake bake_bezier(std::vector<BezierPatch>& patches, const Image& pattern, const PatchBakeOptions& opt, const std::string& source)
{
    PatchesBake r;
    const double diag = control_box(patches).size().norm();
    if (!(diag > 0)) throw InputError(source, "every control point is the same point");

    // 1. Joins, then the tessellation.
    Stopwatch clock;
    r.topology = orient_patches(patches, 1e-7 * diag);
    r.seconds["joins"] = clock.lap();
    TessellateOptions to;
    to.max_error = r.max_error = opt.max_error > 0 ? opt.max_error : 1e-3 * diag;
    r.mesh = tessellate(patches, r.topology, to, source);
    r.seconds["tessellate"] = clock.lap();

    // 2. The box: the tessellation's bounds grown by 1% of their largest side (no texel point
    // leaves it by more than the chordal error; gutter points beyond are clamped in).
    r.surface = mesh_bounds(r.mesh.mesh);
    const double grow = std::max(r.mesh.max_error, 0.01 * r.surface.size().maxCoeff());
    r.box = Box{r.surface.lo.array() - grow, r.surface.hi.array() + grow};

    // 3. The bake.
    BakeParams bp = opt.bake;
    bp.box = r.box;
    bp.join_blend = r.join_blend = opt.join_blend ? *opt.join_blend : opt.bake.pattern_size / 2;
    r.bake = bake_patches(r.mesh, patches, r.topology, pattern, bp, source);
    add_bake_seconds(r.bake.stats, bp.solve_seams, r.seconds);
    return r;
}

}   // namespace homotex
