// homotex render ASSET.glb -o OUT.png [...]: a preview of a baked asset from the software
// rasterizer, in the same camera terms as raycast and bake --camera.
#include "cli/commands.h"
#include "cli/progress.h"
#include "cli/view_args.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/timer.h"
#include "export/gltf_reader.h"
#include "render/rasterize.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>

#include <cstdio>

namespace homotex::cli {

namespace {
struct RenderArgs {
    std::string in, out, shading = "unlit";
    ViewArgs view;
    int samples = default_view_samples, threads = 0;
};
}   // namespace

void add_render(CLI::App& app)
{
    auto a = std::make_shared<RenderArgs>();
    CLI::App* sub = app.add_subcommand("render", "Draw a .glb/.gltf asset with the software rasterizer (previews; the image side of the consistency checks)");
    sub->add_option("asset", a->in, "The asset (.glb or .gltf)")->required();
    sub->add_option("-o,--output", a->out, "Output image (PNG: RGBA, alpha = coverage)")->required();
    a->view.add_options(sub);
    sub->add_option("--samples", a->samples, "Sub-pixels per pixel along each axis (samples^2 per pixel)")->capture_default_str();
    sub->add_option("--shading", a->shading, "unlit or lambert (a headlight)")->capture_default_str();
    sub->add_option("--threads", a->threads, "Threads (default: all cores); output is identical at any count");
    sub->callback([a] {
        check_output_folder(a->out);
        if (a->samples < 1 || a->samples > 16) throw InputError("--samples", "must be in 1 .. 16");
        if (a->threads < 0) throw InputError("--threads", "must be positive");
        RasterOptions ro;
        ro.shading = parse_shading(a->shading);
        const auto [w, h] = a->view.image_size();
        ro.width = w, ro.height = h;
        ro.samples = a->samples;
        const int threads = a->threads ? a->threads : tbb::info::default_concurrency();
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        const Stopwatch clock;
        const GltfScene scene = read_gltf(a->in);
        std::size_t triangles = 0;
        for (const Mesh& m : scene.asset.parts) triangles += m.triangle_count();
        // Camera terms: the volume's world units and axes when the asset says how it was made
        // (homotex's extras), else glTF's metres with +Y up and +Z towards the viewer.
        if (!a->view.given() && scene.camera) {
            ro.camera = *scene.camera;
        } else {
            Box frame;
            if (scene.surface_box) {
                frame = *scene.surface_box;
            } else {
                frame.lo = Vec3::Constant(std::numeric_limits<double>::max()), frame.hi = -frame.lo;
                for (const Mesh& m : scene.asset.parts)
                    for (std::size_t i = 0; i < m.vertex_count(); ++i) {
                        const Vec3 p(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
                        frame.lo = frame.lo.cwiseMin(p), frame.hi = frame.hi.cwiseMax(p);
                    }
            }
            const Mat3 Ri = scene.world_frame ? Mat3(scene.world_to_gltf.inverse()) : Mat3::Identity();
            ro.camera = a->view.resolve(frame, Ri * Vec3::UnitY(), Ri * Vec3::UnitZ());
        }
        RasterStats rs;
        Image img;
        {
            Progress bar("render");
            ro.progress = [&](double fr) { bar.update(fr); };
            const Stopwatch raster_clock;
            img = rasterize(scene, ro, &rs);
            bar.finish();
            const double s = raster_clock.seconds();
            std::printf("%s: %zu triangles in %zu part%s, %ld drawn (%ld clipped), %dx%d at %dx%d samples; %.3f s on %d thread%s\n", a->in.c_str(), triangles,
                        scene.asset.parts.size(), scene.asset.parts.size() > 1 ? "s" : "", rs.triangles, rs.clipped, w, h, a->samples, a->samples, s, threads,
                        threads > 1 ? "s" : "");
        }
        write_image(a->out, img);
        const double total = clock.seconds();
        std::printf("wrote %s in %.2f s (%s); camera eye=%g,%g,%g:target=%g,%g,%g:up=%g,%g,%g:fov=%g\n", a->out.c_str(), total,
                    scene.world_frame ? "world units" : "glTF metres", ro.camera.eye.x(), ro.camera.eye.y(), ro.camera.eye.z(), ro.camera.target.x(),
                    ro.camera.target.y(), ro.camera.target.z(), ro.camera.up.x(), ro.camera.up.y(), ro.camera.up.z(), ro.camera.yfov_deg);
    });
}

}   // namespace homotex::cli
