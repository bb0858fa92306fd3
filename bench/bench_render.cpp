// The paper's per-ray method against the bake, measured on the MRI head as the demo bakes it
// (--outer, largest component, undecimated, 12 mm skin pattern, 16 mm pattern smoothing):
//  - pattern evaluations per second (the paper's Table 1 measure: 2,353 to 3,122 per second on
//    its workstation): the mapping (frame from the smoothed field, box hit, homotopy, pattern
//    sample) at ray hits of the level set;
//  - rays per second and the frame time of ray-casting a 512x512 view (one ray per pixel) against
//    rasterizing the baked asset (one sample per pixel, textures already mip-mapped);
//  - how many frames pay back the bake: bake time / (ray-cast frame - raster frame).
// Not a test: numbers for README.md.
//
//   build/bench/bench_render [VOLUME] [ISO]     (default: ch2.nii.gz at iso 35)
#include "bake/bake.h"
#include "core/fill.h"
#include "core/smooth.h"
#include "core/surface_box.h"
#include "core/volume_io.h"
#include "extract/components.h"
#include "extract/marching_cubes.h"
#include "models/patterns.h"
#include "render/rasterize.h"
#include "render/raycast.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/info.h>
#include <oneapi/tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

using namespace homotex;

namespace {
double since(std::chrono::steady_clock::time_point t0) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
}   // namespace

int main(int argc, char** argv)
{
    const std::string path = argc > 1 ? argv[1] : std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const double iso = argc > 2 ? std::stod(argv[2]) : 35.0;
    const int all = tbb::info::default_concurrency();
    const Volume input = read_volume(path);
    auto t0 = std::chrono::steady_clock::now();
    const Volume v = fill_cavities(input, iso, Inside::greater);
    const Field f(v);
    const LevelSet ls{f, iso};
    MarchingCubesOptions mo;
    mo.iso = iso;
    const Mesh m = filter_components(marching_cubes(v, mo), parse_keep("largest"));
    const SurfaceBoxInfo sb = surface_box(ls, path);
    const Volume smooth = gaussian_smooth(v, 16);
    const Field sf(smooth);
    const Image skin = models::skin(512);
    BakeParams bp;
    bp.pattern_size = 12;
    bp.box = sb.box;
    bp.mapping_field = &sf;
    const BakeResult br = bake_surface(m, ls, skin, bp, path);
    const double bake_s = since(t0);
    std::printf("%s: %zu triangles; fill, extract, smooth and bake %.2f s at %d threads\n", path.c_str(), m.triangle_count(), bake_s, all);

    // The same view for both: the face, 512x512.
    const Mat3 R = (Mat3() << -1, 0, 0, 0, 0, 1, 0, 1, 0).finished() * input.axes;
    const Camera cam = orbit_camera(sb.surface, 0, 0, R.inverse() * Vec3::UnitY(), R.inverse() * Vec3::UnitZ());
    RaycastOptions ro;
    ro.camera = cam;
    ro.map.box = sb.box;
    ro.map.density = 1.0 / 12;
    ro.mapping_field = &sf;
    const Image pattern = prefilter_pattern(skin, pixel_footprint(cam, ro.height) / 12 * (skin.width - 1));

    // Hit points of the view, for the pattern evaluations alone.
    const ValueBlocks blocks(v);
    const CameraFrame cf = camera_frame(cam);
    std::vector<RayHit> hits;
    for (int y = 0; y < 512; y += 2)
        for (int x = 0; x < 512; x += 2) {
            const Vec3 d = ray_direction(cf, 512, 512, x + 0.5, y + 0.5);
            if (const auto span = grid_interval(v, cf.eye, d))
                if (const auto h = first_crossing(ls, blocks, cf.eye, d, (*span)[0], (*span)[1], 0.5 * f.min_spacing())) hits.push_back(*h);
        }

    GltfScene scene;
    scene.asset.parts = br.parts;
    scene.asset.textures = br.texels.pages;
    for (std::size_t i = 0; i < br.parts.size(); ++i) scene.texture_of.push_back(int(i)), scene.base_colour.push_back(Color{1, 1, 1, 1});
    const MeshRenderer renderer(scene);
    RasterOptions rr;
    rr.camera = cam;
    rr.samples = 1;

    for (const int threads : {1, all}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        std::vector<Color> out(hits.size());
        t0 = std::chrono::steady_clock::now();
        constexpr int rounds = 20;
        for (int k = 0; k < rounds; ++k)
            tbb::parallel_for(std::size_t(0), hits.size(), [&](std::size_t i) { out[i] = hit_colour(ls, &sf, ro.map, pattern, hits[i]); });
        const double pe = since(t0) / rounds;
        // Best of three frames each.
        double ray_s = 1e30, raster_s = 1e30;
        RaycastStats st;
        for (int k = 0; k < 3; ++k) {
            t0 = std::chrono::steady_clock::now();
            raycast(ls, pattern, ro, &st);
            ray_s = std::min(ray_s, since(t0));
            t0 = std::chrono::steady_clock::now();
            renderer.draw(rr);
            raster_s = std::min(raster_s, since(t0));
        }
        std::printf("%d thread%s: %.0f pattern evaluations/s (%zu in %.4f s); ray-cast 512x512 %.3f s (%.0f rays/s, %ld hits), raster %.4f s (%.1fx)", threads,
                    threads > 1 ? "s" : "", double(hits.size()) / pe, hits.size(), pe, ray_s, double(st.rays) / ray_s, st.hits, raster_s, ray_s / raster_s);
        if (threads == all) std::printf("; the bake (%.2f s) pays back after %.0f frames", bake_s, std::ceil(bake_s / (ray_s - raster_s)));
        std::printf("\n");
    }
}
