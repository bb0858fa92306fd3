// homotex bake VOLUME -o OUT.glb|.gltf --pattern IMG --pattern-size L [...]: extract, decimate,
// bake the pattern into a texture atlas, export glTF, and report.
#include "bake/pipeline.h"
#include "cli/cavity_args.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "cli/view_args.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/timer.h"
#include "export/gltf_writer.h"
#include "extract/mesh_analysis.h"

#include <nlohmann/json.hpp>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <sys/resource.h>

namespace homotex::cli {

namespace {

struct BakeArgs {
    VolumeInput in;
    std::string out, pattern, report, camera, keep = "all", inside = "greater", mapping = "homotopy", up = "+z", units;
    std::string smooth = "auto";
    double pattern_size = 0, texel_size = 0, max_error = 0;
    std::optional<double> iso, join_blend;
    std::string copyright;
    std::size_t max_triangles = VolumeBakeOptions{}.max_triangles;
    int max_texture = BakeParams{}.max_texture, gutter = BakeParams{}.gutter, threads = 0;
    bool unlit = false, fix_edges = false, jpeg = false, no_seam_solve = false, center = false;
    SurfacesOption surfaces{"outer"};
    SupersampleOption extract_supersample;
    CavityArgs cavity;
};

nlohmann::ordered_json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

// The pattern, with the edge check of docs/mapping.md §6 (warned about, or reconciled with --fix-edges).
Image read_pattern(const BakeArgs& a, EdgeMismatch& em)
{
    PixelDepth depth;
    Image pattern = read_image(a.pattern, &depth);
    em = edge_mismatch(pattern);
    if (em.max > 1.0 / 255) {
        if (a.fix_edges) {
            pattern = reconcile_edges(pattern);
            std::printf("%s: bottom row and left column differed by up to %.3g (mean %.3g); reconciled (--fix-edges)\n", a.pattern.c_str(), em.max, em.mean);
        } else {
            std::fprintf(
                stderr,
                "homotex: warning: %s: bottom row and left column differ by up to %.3g (mean %.3g, of 1); the box edges will show it; --fix-edges reconciles them\n",
                a.pattern.c_str(), em.max, em.mean);
        }
    }
    return pattern;
}

// Bake parameters both inputs share; the stages' progress drawn by `bars`.
BakeParams bake_params(const BakeArgs& a, MappingKind kind, ProgressBars& bars)
{
    BakeParams bp;
    bp.pattern_size = a.pattern_size;
    bp.texel_size = a.texel_size;
    bp.max_texture = a.max_texture;
    bp.gutter = a.gutter;
    bp.mapping = kind;
    bp.solve_seams = !a.no_seam_solve;
    bp.progress = [&bars](const std::string& stage, double fr) { bars.update(stage, fr); };
    bp.warn = [](const std::string& m) { std::fprintf(stderr, "homotex: warning: %s\n", m.c_str()); };
    return bp;
}

// The parameters recorded in the asset's extras and the report, both inputs.
nlohmann::ordered_json common_params(const BakeArgs& a, const BakeResult& br, MappingKind kind, const std::string& units)
{
    nlohmann::ordered_json params;
    params["version"] = HOMOTEX_VERSION;
    params["source"] = a.in.path;
    params["pattern"] = a.pattern;
    params["pattern_size"] = a.pattern_size;
    params["texel_size"] = br.stats.texel_size;
    params["mapping"] = mapping_name(kind);
    params["fix_edges"] = a.fix_edges;
    params["max_texture"] = a.max_texture;
    params["gutter"] = a.gutter;
    params["units"] = units;
    params["up"] = a.up;
    params["center"] = a.center;
    return params;
}

// Writes the asset; an open surface (a boundary edge anywhere: patches with open sides, a
// surface left open at the grid's border) gets double-sided materials.
void write_asset(const BakeArgs& a, const BakeResult& br, const Mesh& surface, const nlohmann::ordered_json& params, GltfOptions g)
{
    const std::vector<std::int64_t> nb = edge_neighbours(surface);
    g.double_sided = std::find(nb.begin(), nb.end(), -1) != nb.end();
    if (a.center) {
        const Box b = mesh_bounds(surface);
        g.origin = 0.5 * (b.lo + b.hi);
    }
    g.generator = std::string("homotex ") + HOMOTEX_VERSION;
    // Named from the input: its file name without extensions, and the iso for a volume ("ch2 iso 35").
    g.name = name_stem(a.in.path);
    if (params.contains("iso")) {
        char iso[32];
        std::snprintf(iso, sizeof iso, " iso %.6g", params["iso"].get<double>());
        g.name += iso;
    }
    g.copyright = a.copyright;
    g.unlit = a.unlit;
    g.jpeg = a.jpeg;
    g.extras_json = nlohmann::ordered_json{{"homotex", params}}.dump();
    GltfAsset asset;
    asset.parts = br.parts;
    asset.textures = br.texels.pages;
    write_gltf(a.out, asset, g);
}

// Whether the bake kept the pattern's size (the report's area scale against SizeBounds), and if
// not, the likely cause and what to change. `smoothing` is null for patches.
struct SizeVerdict {
    bool held = false;
    std::string figures, cause;
};
SizeVerdict size_verdict(const BakeResult& br, MappingKind kind, const PatternSmoothing* smoothing)
{
    const SizeBounds b;
    const ScaleStats& s = br.stats.scale;
    SizeVerdict v;
    v.held = b.holds(s);
    std::ostringstream f;
    f.precision(3);
    f << "area scale p5 " << s.area_p5 << (s.area_p5 >= b.p5_min ? " >= " : " < ") << b.p5_min << ", median " << s.area_median
      << (std::abs(s.area_median - 1) <= b.median_tolerance ? " within " : " not within ") << b.median_tolerance << " of 1, p95 " << s.area_p95
      << (s.area_p95 <= b.p95_max ? " <= " : " > ") << b.p95_max;
    v.figures = f.str();
    if (v.held) return v;
    if (kind != MappingKind::homotopy)
        v.cause = std::string(mapping_name(kind)) + " is a baseline that does not keep the size; --mapping homotopy does";
    else if (smoothing && !smoothing->automatic)
        v.cause = "--pattern-smooth " + format_number(smoothing->choice.sigma) +
            " may leave the scanner's noise in the mapping's normal; --pattern-smooth auto measures the width";
    else if (smoothing)
        v.cause = "no smoothing width held the bounds: the surface is folded or thin at the scale of the pattern (a brain's sulci, a label map's thin parts; "
                  "docs/mapping.md, \"Where the size cannot hold\"); a smaller --pattern-size follows the folds more closely";
    else
        v.cause = "the patches' curvature changes within a pattern instance (small parts, tight joins); a smaller --pattern-size holds better";
    return v;
}

// The report's tool, inputs (`inputs` first, then the pattern's) and parameters, both inputs.
void report_start(nlohmann::ordered_json& r, const BakeArgs& a, nlohmann::ordered_json inputs, const Image& pattern, const EdgeMismatch& em,
                  const nlohmann::ordered_json& params, int threads)
{
    r["tool"] = std::string("homotex ") + HOMOTEX_VERSION;
    inputs["pattern"] = a.pattern;
    inputs["pattern_pixels"] = {pattern.width, pattern.height};
    inputs["pattern_channels"] = pattern.channels;
    inputs["pattern_edge_mismatch"] = {{"max", em.max}, {"mean", em.mean}};
    r["inputs"] = inputs;
    r["parameters"] = params;
    r["parameters"]["threads"] = threads;
    r["parameters"]["unlit"] = a.unlit;
    r["parameters"]["jpeg"] = a.jpeg;
}

// The report's atlas, density, seam, scale and size sections, both inputs.
void report_bake(nlohmann::ordered_json& r, const BakeResult& br, const SizeVerdict& size)
{
    nlohmann::ordered_json pages = nlohmann::ordered_json::array();
    for (const auto& [w, h] : br.atlas.pages) pages.push_back({w, h});
    r["atlas"] = {{"pages", pages},
                  {"charts", br.atlas.charts.size()},
                  {"utilization", br.stats.utilization},
                  {"inside_texels", br.texels.inside_texels},
                  {"gutter_texels", br.texels.gutter_texels},
                  {"planar_texels", br.texels.planar_texels},
                  {"max_projection", br.texels.max_move},
                  {"unfolded_edges", br.atlas.unfolded_edges},
                  {"seam_edges", br.atlas.seam_edges},
                  {"pattern_pixels_per_texel", br.stats.pattern_pixels_per_texel},
                  {"prefiltered_pattern", {br.stats.prefiltered_width, br.stats.prefiltered_height}}};
    r["texel_density"] = {{"min", br.stats.density_min},
                          {"p5", br.stats.density_p5},
                          {"median", br.stats.density_median},
                          {"p95", br.stats.density_p95},
                          {"max", br.stats.density_max}};
    auto seam_figures = [](const SeamFigures& f) {
        return nlohmann::ordered_json{{"edges", f.edges}, {"samples", f.samples}, {"median", f.median}, {"p99", f.p99}, {"max", f.max}};
    };
    const SeamSolveStats& ss = br.stats.seam_solve;
    r["seam_solve"] = {
        {"solved", ss.seam_edges > 0}, {"seam_edges", ss.seam_edges}, {"rows", ss.rows},     {"texels", ss.texels},
        {"changed", ss.changed},       {"held_at_bounds", ss.held},   {"rounds", ss.rounds},
    };
    r["seam_error_8bit"] = {{"edges", br.stats.seams.edges},
                            {"rim_edges_left_out", br.stats.seams.rim_edges},
                            {"samples", br.stats.seams.samples},
                            {"median", br.stats.seams.median},
                            {"p99", br.stats.seams.p99},
                            {"max", br.stats.seams.max},
                            {"chart_borders", seam_figures(br.stats.seams.borders)},
                            {"cracks_inside_charts", seam_figures(br.stats.seams.cracks)},
                            {"mip_1", seam_figures(br.stats.seams.levels[1])},
                            {"mip_2", seam_figures(br.stats.seams.levels[2])}};
    const ScaleStats& s = br.stats.scale;
    r["scale"] = {
        {"samples", s.count},
        {"area_p5", s.area_p5},
        {"area_median", s.area_median},
        {"area_p95", s.area_p95},
        {"anisotropy_median", s.aniso_median},
        {"anisotropy_p95", s.aniso_p95},
    };
    const SizeBounds b;
    r["size"] = {{"preserved", size.held},
                 {"bounds", {{"area_p5_min", b.p5_min}, {"area_median_tolerance", b.median_tolerance}, {"area_p95_max", b.p95_max}}},
                 {"figures", size.figures}};
    if (!size.held) r["size"]["cause"] = size.cause;
}

void write_report(const std::string& path, nlohmann::ordered_json& r, const std::map<std::string, double>& seconds)
{
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    r["peak_memory_mb"] = double(ru.ru_maxrss) / 1024.0;
    r["seconds"] = seconds;
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream o(tmp);
        o << r.dump(2) << "\n";
        if (!o) throw InputError(path, "cannot write");
    });
}

// The summary's atlas, seam and timing lines, both inputs; `stages` are the two input-specific
// stages the timing line names (extract and decimate, or tessellate and joins).
void print_bake(const BakeArgs& a, const BakeResult& br, const std::string& units, std::map<std::string, double>& seconds, int threads,
                const std::array<const char*, 2>& stages, const SizeVerdict& size)
{
    std::printf("atlas: %zu page%s (", br.atlas.pages.size(), br.atlas.pages.size() > 1 ? "s" : "");
    for (std::size_t i = 0; i < br.atlas.pages.size(); ++i) std::printf("%s%dx%d", i ? ", " : "", br.atlas.pages[i][0], br.atlas.pages[i][1]);
    std::printf("), %zu charts, utilization %.3f, texel %.4g %s (%.1f per pattern instance)\n", br.atlas.charts.size(), br.stats.utilization,
                br.stats.texel_size, units == "unknown" ? "world units (mm assumed)" : units.c_str(), a.pattern_size / br.stats.texel_size);
    std::printf(
        "seams: median %.2f, p99 %.2f of 255 over %ld edges%s, p99 %.2f and %.2f at mip levels 1 and 2; scale: area %.3f / %.3f / %.3f (p5/median/p95), "
        "anisotropy %.3f median\n",
        br.stats.seams.median, br.stats.seams.p99, br.stats.seams.edges,
        br.stats.seams.rim_edges ? (" (" + std::to_string(br.stats.seams.rim_edges) + " on the caps' rims left out)").c_str() : "",
        br.stats.seams.levels[1].p99, br.stats.seams.levels[2].p99, br.stats.scale.area_p5, br.stats.scale.area_median, br.stats.scale.area_p95,
        br.stats.scale.aniso_median);
    if (size.held)
        std::printf("size preserved: %s\n", size.figures.c_str());
    else
        std::fprintf(stderr, "homotex: warning: the pattern's size is not preserved: %s; %s\n", size.figures.c_str(), size.cause.c_str());
    char seams[32] = "";
    if (seconds.count("seams")) std::snprintf(seams, sizeof seams, ", seams %.2f", seconds["seams"]);
    std::printf("wrote %s in %.2f s (%s %.2f, %s %.2f, atlas %.2f, bake %.2f%s) on %d thread%s\n", a.out.c_str(), seconds["total"], stages[0],
                seconds[stages[0]], stages[1], seconds[stages[1]], seconds["atlas"], seconds["bake"], seams, threads, threads > 1 ? "s" : "");
}

// homotex bake PATCHES.bpt: orient and join the patches, tessellate them to --max-error, bake the
// texels at their true (u, v), export (bake_bezier). The options of the volume group are refused
// by name.
void bake_bezier_file(const BakeArgs& a, const CLI::App& volume_options, const Stopwatch& clock, MappingKind kind, GltfOptions g, int threads)
{
    for (const CLI::Option* o : volume_options.get_options())
        if (o->count()) throw InputError(a.in.path, o->get_name() + " applies to volumes, not to Bezier patches");
    Stopwatch read;
    EdgeMismatch em;
    const Image pattern = read_pattern(a, em);
    std::vector<BezierPatch> patches = read_bpt(a.in.path);
    const std::string units = a.units.empty() ? "unknown" : a.units;
    g.metres_per_unit = metres_per_unit(units, a.in.path);
    const double read_seconds = read.lap();

    ProgressBars bars;
    PatchBakeOptions po;
    po.bake = bake_params(a, kind, bars);
    po.max_error = a.max_error;
    po.join_blend = a.join_blend;
    PatchesBake pb = bake_bezier(patches, pattern, po, a.in.path);
    bars.done();
    std::map<std::string, double> seconds = pb.seconds;
    seconds["read"] = read_seconds;
    const PatchTopology& topo = pb.topology;
    const PatchMesh& pm = pb.mesh;
    const BakeResult& br = pb.bake;

    Stopwatch write;
    nlohmann::ordered_json params = common_params(a, br, kind, units);
    params["max_error"] = pb.max_error;
    params["join_blend"] = pb.join_blend;
    params["box"] = {{"lo", vec(pb.box.lo)}, {"hi", vec(pb.box.hi)}};
    params["surface_box"] = {{"lo", vec(pb.surface.lo)}, {"hi", vec(pb.surface.hi)}};
    write_asset(a, br, pm.mesh, params, g);
    seconds["write"] = write.lap();
    seconds["total"] = clock.seconds();

    const std::vector<std::size_t> creases = topo.creases();
    const SizeVerdict size = size_verdict(br, kind, nullptr);
    if (!a.report.empty()) {
        std::size_t exported = 0;
        for (const Mesh& p : br.parts) exported += p.vertex_count();
        const MeshAnalysis an = analyze_mesh(pm.mesh, false);
        nlohmann::ordered_json r;
        report_start(r, a, {{"patches", a.in.path}, {"patch_count", patches.size()}}, pattern, em, params, threads);
        nlohmann::ordered_json cr = nlohmann::ordered_json::array();
        for (std::size_t c : creases) {
            const PatchJoin& j = topo.joins[c];
            cr.push_back({{"patches", {j.a.patch + 1, j.b.patch + 1}}, {"max_angle_deg", j.max_angle}});
        }
        double smooth_max = 0;
        for (const PatchJoin& j : topo.joins)
            if (j.max_angle <= topo.crease_angle) smooth_max = std::max(smooth_max, j.max_angle);
        nlohmann::ordered_json flipped = nlohmann::ordered_json::array();
        for (int f : topo.flipped) flipped.push_back(f + 1);
        r["patches"] = {
            {"components", topo.components}, {"joins", topo.joins.size()},     {"smooth_joins_max_angle_deg", smooth_max}, {"creases", cr},
            {"poles", topo.poles.size()},    {"open_sides", topo.open.size()}, {"unorientable_joins", topo.unorientable},  {"flipped", flipped},
        };
        r["mesh"] = {
            {"triangles", pm.mesh.triangle_count()}, {"vertices", pm.mesh.vertex_count()},  {"exported_vertices", exported},
            {"chordal_error", pm.max_error},         {"boundary_edges", an.boundary_edges}, {"area", an.area},
        };
        report_bake(r, br, size);
        write_report(a.report, r, seconds);
    }
    std::printf("%s: %zu patches in %d connected set%s, %zu joins (%zu creases), %zu poles, %zu open sides; %zu triangles within %.3g\n", a.in.path.c_str(),
                patches.size(), topo.components, topo.components > 1 ? "s" : "", topo.joins.size(), creases.size(), topo.poles.size(), topo.open.size(),
                pm.mesh.triangle_count(), pm.max_error);
    for (std::size_t c : creases) {
        const PatchJoin& j = topo.joins[c];
        std::printf("crease: patches %d and %d meet with only C0 continuity (normals differ by up to %.2f degrees); the pattern has a seam there\n",
                    j.a.patch + 1, j.b.patch + 1, j.max_angle);
    }
    if (topo.unorientable)
        std::fprintf(stderr,
                     "homotex: warning: %s: %d joins run the same way on both sides even after reorienting (a one-sided set of patches); they are left open\n",
                     a.in.path.c_str(), topo.unorientable);
    print_bake(a, br, units, seconds, threads, {"tessellate", "joins"}, size);
}
// Everything about the command line that can be checked before work starts (throws InputError).
void check_bake_args(const BakeArgs& a, const CLI::App& sub)
{
    if (!(ends_with_ci(a.out, ".glb") || ends_with_ci(a.out, ".gltf"))) throw InputError(a.out, "bake writes .glb or .gltf");
    check_output_folder(a.out);
    if (!a.report.empty()) check_output_folder(a.report);
    if (!(a.pattern_size > 0)) throw InputError("--pattern-size", "must be positive");
    if (a.texel_size < 0) throw InputError("--texel-size", "must be positive");
    if (a.max_texture < 64 || a.max_texture > 16384) throw InputError("--max-texture", "must be in 64 .. 16384");
    if (a.gutter < 1 || a.gutter > 64) throw InputError("--gutter", "must be in 1 .. 64");
    parse_pattern_smooth(a.smooth);
    a.surfaces.outer();   // validates
    a.extract_supersample.given();   // validates
    if (a.cavity.given() && sub.count("--extract-supersample")) throw InputError("--extract-supersample", "the carved surface takes --supersample");
    if (a.max_error < 0) throw InputError("--max-error", "must be positive");
    if (a.threads < 0) throw InputError("--threads", "must be positive");
    if (a.join_blend && *a.join_blend < 0) throw InputError("--join-blend", "must be positive or 0");
    if (a.join_blend && !ends_with_ci(a.in.path, ".bpt")) throw InputError(a.in.path, "--join-blend applies to Bezier patches (.bpt), not to volumes");
    a.cavity.check();
    parse_inside(a.inside);   // validates
    parse_keep(a.keep);   // validates
}

// The pipeline's options from the command line (the cavity image read already, or empty).
VolumeBakeOptions volume_options(const BakeArgs& a, MappingKind kind, ProgressBars& bars, const Image& cavity)
{
    VolumeBakeOptions vo;
    vo.bake = bake_params(a, kind, bars);
    vo.iso = a.iso;
    vo.inside = parse_inside(a.inside);
    vo.outer = a.surfaces.outer();
    vo.keep = parse_keep(a.keep);
    vo.extract_supersample = a.extract_supersample.given();
    vo.max_triangles = a.max_triangles;
    vo.max_error = a.max_error;
    vo.pattern_smooth = parse_pattern_smooth(a.smooth);
    if (a.cavity.given()) {
        vo.cavity.image = &cavity;
        vo.cavity.spec = a.cavity.spec();
        vo.cavity.supersample = a.cavity.supersample;
    }
    return vo;
}

// The parameters recorded in the asset and the report for a volume: the shared ones and the
// volume's own (iso, smoothing and its rule, surfaces, extraction, carving, box).
nlohmann::ordered_json volume_params(const BakeArgs& a, const VolumeBake& vb, MappingKind kind, const std::string& units, const std::string& supersample_rule)
{
    const PatternSmoothing& smoothing = *vb.smoothing;
    nlohmann::ordered_json params = common_params(a, vb.bake, kind, units);
    params["iso"] = vb.iso;
    params["inside"] = a.inside;
    params["pattern_smooth"] = smoothing.choice.sigma;
    params["pattern_smooth_rule"] = smoothing.automatic ? "auto: " + smoothing.choice.reason : std::string("given");
    auto edges = [](SmoothEdges e) { return e == SmoothEdges::continued ? "continued" : "clamped"; };
    params["pattern_smooth_edges"] = edges(smoothing.choice.edges);
    if (smoothing.automatic) {
        nlohmann::ordered_json tried = nlohmann::ordered_json::array();
        for (const SmoothCandidate& c : smoothing.choice.tried)
            tried.push_back({{"sigma", c.sigma},
                             {"edges", edges(c.edges)},
                             {"samples", c.scale.count},
                             {"area_p5", c.scale.area_p5},
                             {"area_median", c.scale.area_median},
                             {"area_p95", c.scale.area_p95}});
        params["pattern_smooth_tried"] = tried;
    }
    params["surfaces"] = a.surfaces.outer() ? "outer" : "all";
    if (!a.cavity.given()) {
        params["extract_supersample"] = vb.supersampling.K;
        params["extract_supersample_rule"] = supersample_rule;
    }
    params["keep"] = a.keep;
    params["max_triangles"] = a.max_triangles;
    if (a.cavity.given()) {
        params["cavity"] = a.cavity.image;
        params["cavity_mode"] = a.cavity.mode;
        if (a.cavity.mode == "depth")
            params["cavity_depth"] = a.cavity.depth;
        else
            params["cavity_range"] = {vb.cavity.lo, vb.cavity.hi};
        params["supersample"] = a.cavity.supersample;
    }
    params["box"] = {{"lo", vec(vb.box.box.lo)}, {"hi", vec(vb.box.box.hi)}};
    params["surface_box"] = {{"lo", vec(vb.box.surface.lo)}, {"hi", vec(vb.box.surface.hi)}};   // what --view frames
    return params;
}

// homotex bake VOLUME: read, bake_volume, write the asset, report and print.
void bake_volume_file(const BakeArgs& a, const Stopwatch& clock, MappingKind kind, GltfOptions g, int threads)
{
    // Read.
    Stopwatch read;
    EdgeMismatch em;
    const Image pattern = read_pattern(a, em);
    const Image cavity = a.cavity.given() ? read_image(a.cavity.image) : Image{};
    const Volume input = a.in.read();
    const std::string units = a.units.empty() ? input.units : a.units;
    g.axes = input.axes;
    g.metres_per_unit = metres_per_unit(units, a.in.path);
    const double read_seconds = read.lap();

    // Bake.
    ProgressBars bars;
    const VolumeBakeOptions vo = volume_options(a, kind, bars, cavity);
    const VolumeBake vb = bake_volume(input, pattern, vo, a.in.path);
    bars.done();
    std::map<std::string, double> seconds = vb.seconds;
    seconds["read"] = read_seconds + seconds["fill"];   // the fill is read's part, as the report has always had it
    seconds.erase("fill");
    const BakeResult& br = vb.bake;
    const Mesh& mesh = vb.mesh;
    const PatternSmoothing& smoothing = *vb.smoothing;
    const double iso = vb.iso;
    const VolumeStats& st = vb.stats;
    const std::string supersample_rule = a.cavity.given() ? std::string() : describe(vb.supersampling, !vo.extract_supersample, input.spacing.minCoeff());

    // Write.
    Stopwatch write;
    const nlohmann::ordered_json params = volume_params(a, vb, kind, units, supersample_rule);
    write_asset(a, br, mesh, params, g);
    seconds["write"] = write.lap();
    seconds["total"] = clock.seconds();
    std::size_t exported = 0;
    for (const Mesh& p : br.parts) exported += p.vertex_count();

    const SizeVerdict size = size_verdict(br, kind, &smoothing);
    if (!a.report.empty()) {
        const MeshAnalysis an = analyze_mesh(mesh, false);
        nlohmann::ordered_json r;
        report_start(r, a,
                     {{"volume", a.in.path},
                      {"format", input.format},
                      {"orientation", input.orientation},
                      {"dims", {input.nx, input.ny, input.nz}},
                      {"spacing", vec(input.spacing)},
                      {"units", input.units}},
                     pattern, em, params, threads);
        r["mesh"] = {{"filled_samples", vb.fill.filled},
                     {"air_level", vb.fill.air_level},
                     {"extracted_triangles", vb.extracted},
                     {"components", vb.components.components},
                     {"components_kept", vb.components.kept},
                     {"triangles", mesh.triangle_count()},
                     {"vertices", mesh.vertex_count()},
                     {"exported_vertices", exported},
                     {"closed_manifold", an.closed_manifold()},
                     {"genus", an.genus},
                     {"area", an.area},
                     {"decimation_error_max", vb.decimation.error.max},
                     {"decimation_error_mean", vb.decimation.error.mean}};
        if (a.cavity.given())
            r["carve"] = {{"grid", {vb.carve.dims[0], vb.carve.dims[1], vb.carve.dims[2]}},
                          {"spacing", vec(vb.carve.spacing)},
                          {"field_samples", vb.carve.samples},
                          {"undecided_samples", vb.carve.undecided_samples}};
        report_bake(r, br, size);
        write_report(a.report, r, seconds);
    }
    std::printf("%s: %s, %zu triangles extracted, %zu kept of %zu components, %zu after decimation\n", a.in.path.c_str(),
                iso_label(iso, bool(a.iso), st).c_str(), vb.extracted, vb.components.kept, vb.components.components, mesh.triangle_count());
    if (!a.cavity.given()) std::printf("%s\n", supersample_rule.c_str());
    std::printf("%s\n", smoothing.describe(units).c_str());
    print_bake(a, br, units, seconds, threads, {"extract", "decimate"}, size);
}
}   // namespace

void add_bake(CLI::App& app)
{
    auto a = std::make_shared<BakeArgs>();
    CLI::App* sub = app.add_subcommand("bake", "Extract the iso-surface, bake the pattern into a texture atlas at one size everywhere, write glTF");
    // The options that only a volume takes, in a group of their own: a .bpt input refuses each of
    // them by name (bake_bezier_file).
    CLI::Option_group* volume = sub->add_option_group("Volume inputs", "Options for volumes only (a .bpt input refuses them)");
    a->in.add_options(sub, volume);
    sub->add_option("-o,--output", a->out, "Output: .glb (one file) or .gltf (with .bin and images beside it)")->required();
    sub->add_option("--pattern", a->pattern, "Pattern image (PNG, JPEG, TIFF, EXR; 8-bit, 16-bit or float)")->required();
    sub->add_option("--pattern-size", a->pattern_size, "World units one pattern instance spans (the volume's units, usually mm)")->required();
    volume->add_option("--iso", a->iso, "Iso value (default: the suggestion of `homotex info`)");
    volume->add_option("--inside", a->inside, "Which side is the object: greater ({f >= iso}) or less")->capture_default_str();
    a->surfaces.add_options(volume);
    a->extract_supersample.add_options(volume);
    volume->add_option("--keep", a->keep, "Components to keep: all, largest, or a minimum triangle count")->capture_default_str();
    volume->add_option("--max-triangles", a->max_triangles, "Decimate to at most this many triangles (0: no decimation)")->capture_default_str();
    sub->add_option(
        "--max-error", a->max_error,
        "World units the decimated surface may stray from the level set (default: half a voxel; carved: from the carved surface, half a fine voxel); for .bpt the chordal error of the tessellation (default: 0.1% of the control points' bounding-box diagonal)");
    sub->add_option(
        "--texel-size", a->texel_size,
        "World units per texel (default: the size that fills one --max-texture page, between " + format_number(defaults::texels_per_instance_least) +
            " texels per pattern instance and one texel per pattern pixel; raised with a warning past " + std::to_string(defaults::auto_max_pages) + " pages)");
    sub->add_option("--max-texture", a->max_texture, "Largest atlas page side, texels")->capture_default_str();
    sub->add_option("--gutter", a->gutter, "Texels evaluated around every chart (bilinear filtering, mip levels)")->capture_default_str();
    sub->add_option("--mapping", a->mapping, "homotopy (the paper), envmap or triplanar (baselines)")->capture_default_str();
    volume
        ->add_option(
            "--pattern-smooth", a->smooth,
            "Take the mapping's normal and curvature from the volume smoothed by a Gaussian of this sigma (world units; 0: none), or auto: the smallest width at which the pattern keeps its size")
        ->capture_default_str();
    sub->add_flag("--fix-edges", a->fix_edges, "Reconcile the pattern's bottom row and left column before baking (docs/mapping.md §6)");
    sub->add_flag("--unlit", a->unlit, "Add KHR_materials_unlit: viewers show the texture without lighting");
    sub->add_flag("--jpeg", a->jpeg, "Store the atlas as JPEG instead of PNG");
    sub->add_option("--copyright", a->copyright, "The asset's copyright notice (glTF asset.copyright)");
    sub->add_flag("--center", a->center,
                  "Put the centre of the surface's bounding box at glTF's origin (the offset is recorded in asset.extras.world_to_gltf.origin)");
    sub->add_flag(
        "--no-seam-solve", a->no_seam_solve,
        "Keep the evaluated texels as they are: no seam solve (by default the texels bilinear lookups read along the seams are moved so both sides agree: docs/bake.md, \"Seams\")");
    sub->add_option("--up", a->up, "The scanner axis that becomes glTF +Y (+x, -x, +y, -y, +z, -z)")->capture_default_str();
    sub->add_option("--units", a->units, "The input's units, overriding a volume file's: mm, cm, m, um or in (.bpt files have none: mm unless given)");
    sub->add_option("--camera", a->camera, "Add a camera: eye=x,y,z:target=x,y,z[:up=x,y,z][:fov=deg] (world units)");
    sub->add_option(
        "--join-blend", a->join_blend,
        "Bezier patches: world units over which the curvature the mapping sees is blended across smooth joins, so the pattern does not step there (default: half the pattern size; 0: none)");
    a->cavity.add_options(volume);
    sub->add_option("--report", a->report, "Write the bake report (JSON) here");
    sub->add_option("--threads", a->threads, "Threads (default: all cores); output is identical at any count");
    sub->get_option("volume")->description("Volume file (.nii, .nii.gz, .hdr, .nrrd, .nhdr, or raw with --raw-dims), or Bezier patches (.bpt)");
    sub->callback([a, sub, volume] {
        const Stopwatch clock;
        check_bake_args(*a, *sub);
        const MappingKind kind = parse_mapping(a->mapping);
        GltfOptions g;
        g.to_gltf = up_rotation(a->up);
        if (!a->units.empty()) metres_per_unit(a->units);   // validates
        if (!a->camera.empty()) g.camera = parse_camera(a->camera);
        const int threads = a->threads ? a->threads : tbb::info::default_concurrency();
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        if (ends_with_ci(a->in.path, ".bpt"))
            bake_bezier_file(*a, *volume, clock, kind, g, threads);
        else
            bake_volume_file(*a, clock, kind, g, threads);
    });
}

}   // namespace homotex::cli
