// homotex extract VOLUME -o OUT.ply|.obj|.glb [--iso V] [--surfaces outer|all] [--keep ...] [--max-triangles N | --decimate R] ...
#include "cli/commands.h"
#include "cli/progress.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/memory.h"
#include "extract/components.h"
#include "extract/decimate.h"
#include "extract/marching_cubes.h"
#include "extract/mesh_analysis.h"
#include "extract/mesh_io.h"
#include "export/gltf_writer.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <cstdio>
#include <optional>
#include <sstream>

namespace homotex::cli {

namespace {
struct ExtractArgs {
    VolumeInput in;
    std::string out, keep = "all", inside = "greater";
    std::optional<double> iso;
    std::size_t max_triangles = 0;
    double ratio = 0, max_error = 0;
    bool open_boundary = false, self_intersections = false;
    SurfacesOption surfaces{"all"};
    SupersampleOption supersample;
    int threads = 0;
};
}   // namespace

void add_extract(CLI::App& app)
{
    auto a = std::make_shared<ExtractArgs>();
    CLI::App* sub = app.add_subcommand("extract", "Extract the iso-surface with Marching Cubes on the B-spline field, optionally decimated");
    a->in.add_options(sub);
    sub->add_option("-o,--output", a->out, "Output mesh: .ply (binary), .obj, or .glb (metres, +Y up: the scanner's superior axis)")->required();
    sub->add_option("--iso", a->iso, "Iso value (default: the suggestion of `homotex info`)");
    sub->add_option("--inside", a->inside, "Which side is the object: greater ({f >= iso}) or less")->capture_default_str();
    a->surfaces.add_options(sub);
    a->supersample.add_options(sub);
    sub->add_option("--keep", a->keep, "Components to keep: all, largest, or a minimum triangle count")->capture_default_str();
    sub->add_option("--max-triangles", a->max_triangles, "Decimate to at most this many triangles");
    sub->add_option("--decimate", a->ratio, "Decimate to this fraction of the triangles, in (0, 1]");
    sub->add_option("--max-error", a->max_error, "World units the decimated surface may stray from the level set (default: half a voxel)");
    sub->add_flag("--open-boundary", a->open_boundary, "Leave surfaces that reach the grid's border open (default: closed by caps)");
    sub->add_flag("--check-self-intersections", a->self_intersections, "Count intersecting triangle pairs (CGAL; slow on large meshes)");
    sub->add_option("--threads", a->threads, "Threads (default: all cores); output is identical at any count");
    sub->callback([a] {
        if (!(ends_with_ci(a->out, ".ply") || ends_with_ci(a->out, ".obj") || ends_with_ci(a->out, ".glb")))
            throw InputError(a->out, "extract writes .ply, .obj or .glb");
        const Inside inside = parse_inside(a->inside);
        if (a->ratio < 0 || a->ratio > 1) throw InputError("--decimate", "must be in (0, 1]");
        if (a->max_error < 0) throw InputError("--max-error", "must be positive");
        if (a->threads < 0) throw InputError("--threads", "must be positive");
        const ComponentFilter keep = parse_keep(a->keep);
        const int threads = a->threads ? a->threads : tbb::info::default_concurrency();
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));

        Volume v = a->in.read();
        check_memory(a->in.path, working_copies_bytes(v, a->surfaces.outer(), 0, 0), "the outer fill's copy of the volume");
        const VolumeStats st = volume_stats(v, {});
        const double iso = chosen_iso(a->in.path, a->iso, st);
        check_iso_in_range(a->in.path, iso, st);
        if (a->surfaces.outer()) v = fill_outer(a->in.path, v, iso, inside);
        MarchingCubesOptions mo;
        mo.iso = iso;
        mo.inside = inside;
        mo.pad = !a->open_boundary;
        mo.source = a->in.path;
        Progress bar("extract");
        mo.progress = [&](double f) { bar.update(f); };
        MarchingCubesStats ms;
        a->supersample.given();   // validates
        const Field f(v);
        const LevelSet ls{f, iso, mo.inside};
        SupersampleChoice sc;
        Mesh mesh = extract_level_set(v, ls, mo, a->supersample.given(), sc, &ms);
        bar.finish();
        const double t_mc = bar.seconds();
        if (mesh.triangle_count() == 0) {
            std::ostringstream s;
            s << "no surface at iso " << iso << " (data range " << st.min << " .. " << st.max << ")";
            throw InputError(a->in.path, s.str());
        }
        ComponentReport cr;
        mesh = filter_components(mesh, keep, &cr);
        std::printf("%s: %s, %zu components, kept %zu (%zu triangles dropped); Marching Cubes %.2f s on %d thread%s\n", a->in.path.c_str(),
                    iso_label(iso, bool(a->iso), st).c_str(), cr.components, cr.kept, cr.triangles_dropped, t_mc, threads, threads > 1 ? "s" : "");
        std::printf("%s\n", describe(sc, !a->supersample.given(), v.spacing.minCoeff()).c_str());
        if (a->max_triangles || a->ratio > 0) {
            DecimateOptions d;
            d.max_triangles = a->max_triangles;
            d.ratio = a->ratio;
            d.max_error = a->max_error;
            d.source = a->in.path;
            Progress dbar("decimate");
            d.progress = [&dbar](double fr) { dbar.update(fr); };
            DecimateReport dr;
            mesh = decimate(mesh, ls, d, &dr);
            dbar.finish();
            std::printf("decimated %zu -> %zu triangles in %.2f s%s; distance to the level set: max %.4g, mean %.4g %s (%zu samples)\n", dr.triangles_before,
                        dr.triangles_after, dbar.seconds(), dr.reached_target ? "" : " (the error bound stopped it before the target)", dr.error.max,
                        dr.error.mean, v.units == "unknown" ? "world units" : v.units.c_str(), dr.error.samples);
        }
        const MeshAnalysis an = analyze_mesh(mesh, a->self_intersections);
        std::printf("%s\n", describe(an).c_str());
        if (ends_with_ci(a->out, ".glb")) {
            GltfOptions g;
            g.axes = v.axes;
            g.metres_per_unit = metres_per_unit(v.units);
            g.generator = std::string("homotex ") + HOMOTEX_VERSION + " (extract)";
            g.double_sided = an.boundary_edges > 0;
            write_glb(a->out, mesh, g);
        } else {
            write_mesh_file(a->out, mesh);
        }
        std::printf("wrote %s\n", a->out.c_str());
    });
}

}   // namespace homotex::cli
