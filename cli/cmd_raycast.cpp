// homotex raycast VOLUME -o OUT.png --pattern IMG --pattern-size L [...]: the reference image,
// the pattern evaluated per ray (docs/mapping.md §9) with the mapping the baker uses.
#include "cli/cavity_args.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "cli/view_args.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/memory.h"
#include "core/fill.h"
#include "core/surface_box.h"
#include "core/timer.h"
#include "export/gltf_writer.h"
#include "render/raycast.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <cstdio>
#include <optional>

namespace homotex::cli {

namespace {
struct RaycastArgs {
    VolumeInput in;
    ViewArgs view;
    std::string out, pattern, inside = "greater", mapping = "homotopy", shading = "unlit", mode = "surface", up = "+z";
    std::string smooth = "auto";
    double pattern_size = 0, paint_width = 0, paint_depth = 0, pattern_filter = 0;
    std::optional<double> iso;
    int samples = default_view_samples, threads = 0;
    bool fix_edges = false;
    SurfacesOption surfaces{"outer"};
    CavityArgs cavity;
};
}   // namespace

void add_raycast(CLI::App& app)
{
    auto a = std::make_shared<RaycastArgs>();
    CLI::App* sub = app.add_subcommand("raycast", "Ray-cast the volume with the pattern evaluated per ray: the reference a baked asset is checked against");
    a->in.add_options(sub);
    sub->add_option("-o,--output", a->out, "Output image (PNG: RGBA, alpha = coverage)")->required();
    sub->add_option("--pattern", a->pattern, "Pattern image")->required();
    sub->add_option("--pattern-size", a->pattern_size, "World units one pattern instance spans")->required();
    sub->add_option("--iso", a->iso, "Iso value (default: the suggestion of `homotex info`)");
    sub->add_option("--inside", a->inside, "Which side is the object: greater ({f >= iso}) or less")->capture_default_str();
    a->surfaces.add_options(sub);
    a->view.add_options(sub);
    sub->add_option("--samples", a->samples, "Rays per pixel along each axis (samples^2 per pixel)")->capture_default_str();
    sub->add_option("--shading", a->shading, "unlit or lambert (a headlight)")->capture_default_str();
    sub->add_option("--mode", a->mode, "surface (first crossing of the level set) or paint (volume painting through a transfer function)")
        ->capture_default_str();
    sub->add_option("--mapping", a->mapping, "homotopy (the paper), envmap or triplanar (baselines)")->capture_default_str();
    sub->add_option(
           "--pattern-smooth", a->smooth,
           "Take the mapping's normal and curvature from the volume smoothed by a Gaussian of this sigma (world units; 0: none), or auto: the smallest width that keeps the pattern's size, as bake")
        ->capture_default_str();
    sub->add_flag("--fix-edges", a->fix_edges, "Reconcile the pattern's bottom row and left column first, as bake");
    sub->add_option("--pattern-filter", a->pattern_filter,
                    "World units the pattern is averaged over before sampling (default: one pixel at the target's distance; a bake's is 2.5 texels)");
    sub->add_option("--paint-width", a->paint_width, "paint: value units over which opacity ramps from 0 at iso to full (default: a tenth of the value range)");
    sub->add_option("--paint-depth", a->paint_depth, "paint: world units of full-opacity material that reach 95% opacity (default: one voxel)");
    a->cavity.add_options(sub);
    sub->add_option("--up", a->up, "The scanner axis that is up for --view (+x, -x, +y, -y, +z, -z), as bake --up")->capture_default_str();
    sub->add_option("--threads", a->threads, "Threads (default: all cores); output is identical at any count");
    sub->callback([a] {
        check_output_folder(a->out);
        if (!(a->pattern_size > 0)) throw InputError("--pattern-size", "must be positive");
        if (a->samples < 1 || a->samples > 16) throw InputError("--samples", "must be in 1 .. 16");
        parse_pattern_smooth(a->smooth);
        if (a->pattern_filter < 0) throw InputError("--pattern-filter", "must be positive");
        if (a->paint_width < 0) throw InputError("--paint-width", "must be positive");
        if (a->paint_depth < 0) throw InputError("--paint-depth", "must be positive");
        if (a->threads < 0) throw InputError("--threads", "must be positive");
        a->cavity.check();
        const Inside inside = parse_inside(a->inside);
        RaycastOptions ro;
        ro.map.kind = parse_mapping(a->mapping);
        ro.shading = parse_shading(a->shading);
        ro.mode = parse_ray_mode(a->mode);
        const auto [w, h] = a->view.image_size();
        ro.width = w, ro.height = h;
        ro.samples = a->samples;
        const Mat3 to_gltf = up_rotation(a->up);
        const int threads = a->threads ? a->threads : tbb::info::default_concurrency();
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        const Stopwatch clock;

        Image pattern = read_image(a->pattern);
        if (a->fix_edges && edge_mismatch(pattern).max > 1.0 / 255) pattern = reconcile_edges(pattern);
        const Image cavity = a->cavity.given() ? read_image(a->cavity.image) : Image{};
        const Volume input = a->in.read();
        const std::optional<double> smooth = parse_pattern_smooth(a->smooth);
        check_memory(a->in.path, working_copies_bytes(input, a->surfaces.outer(), Field::surface_pad, smoothing_copies(smooth)),
                     "the volume's working copies (fill, field, smoothing)");
        const VolumeStats st = volume_stats(input, {});
        const double iso = chosen_iso(a->in.path, a->iso, st);
        check_iso_in_range(a->in.path, iso, st);
        std::optional<Volume> filled;
        if (a->surfaces.outer()) filled = fill_outer(a->in.path, input, iso, inside);
        const Volume& v = filled ? *filled : input;
        // (Padded, as bake makes it: the ray steps and hits at the grid's faces and just beyond
        // them are evaluated from whole rows, not through clamped indices.)
        const Field f(v, Field::surface_pad);
        const LevelSet ls{f, iso, inside};
        const SurfaceBoxInfo sb = surface_box(ls, a->in.path);
        MappingParams smooth_map;
        smooth_map.box = sb.box;
        smooth_map.density = 1 / a->pattern_size;
        smooth_map.kind = ro.map.kind;
        const PatternSmoothing smoothing(smooth, v, ls, smooth_map);
        // --view's frame: glTF's +Y (up) and +Z (towards the viewer) taken back to the grid's frame.
        const Mat3 R = to_gltf * input.axes;
        ro.camera = a->view.resolve(sb.surface, R.inverse() * Vec3::UnitY(), R.inverse() * Vec3::UnitZ());
        ro.map.box = sb.box;
        ro.map.density = 1 / a->pattern_size;
        ro.mapping_field = smoothing.field();
        ro.paint.width = a->paint_width;
        ro.paint.depth = a->paint_depth;
        std::optional<CarvedField> carved;
        if (a->cavity.given()) {
            if (ro.mode != RayMode::surface) throw InputError("--cavity", "ray-casts in --mode surface only");
            CavityParams cp = a->cavity.params(iso, inside, st);
            cp.map = ro.map;
            cp.mapping_field = ro.mapping_field;
            carved.emplace(ls, cavity, cp);
            ro.carved = &*carved;
            // Half a voxel of the bake's fine grid: the carved walls are as fine as that grid.
            ro.step = 0.5 * f.min_spacing() / a->cavity.supersample;
        }
        // The pattern averaged over one pixel's footprint at the target's distance, or as told.
        const double filter = a->pattern_filter > 0 ? a->pattern_filter : pixel_footprint(ro.camera, ro.height);
        const double ppx = filter / a->pattern_size * (pattern.width - 1);
        const Image filtered = prefilter_pattern(pattern, ppx);
        RaycastStats rs;
        Image img;
        {
            Progress bar("raycast");
            ro.progress = [&](double fr) { bar.update(fr); };
            const Stopwatch ray_clock;
            img = raycast(ls, filtered, ro, &rs);
            bar.finish();
            const double s = ray_clock.seconds();
            std::printf("%s: %s, %dx%d, %ld rays, %ld hit (%.1f%%), %ld pattern evaluations; %.2f s (%.0f rays/s) on %d thread%s\n", a->in.path.c_str(),
                        iso_label(iso, bool(a->iso), st).c_str(), w, h, rs.rays, rs.hits, 100.0 * double(rs.hits) / double(std::max(1L, rs.rays)),
                        rs.pattern_evaluations, s, double(rs.rays) / s, threads, threads > 1 ? "s" : "");
        }
        std::printf("%s\n", smoothing.describe(input.units).c_str());
        write_image(a->out, img);
        const double total = clock.seconds();
        std::printf("wrote %s in %.2f s; camera eye=%g,%g,%g:target=%g,%g,%g:up=%g,%g,%g:fov=%g\n", a->out.c_str(), total, ro.camera.eye.x(), ro.camera.eye.y(),
                    ro.camera.eye.z(), ro.camera.target.x(), ro.camera.target.y(), ro.camera.target.z(), ro.camera.up.x(), ro.camera.up.y(), ro.camera.up.z(),
                    ro.camera.yfov_deg);
    });
}

}   // namespace homotex::cli
