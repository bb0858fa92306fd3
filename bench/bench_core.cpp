// Core throughput: B-spline samples (value + gradient + Hessian) and full mapping evaluations
// (projection onto the level set, frame, wall, J, S, homotopy, bilinear pattern lookup) per second,
// at 1 and at all threads, on the MRI head; and the field's batched evaluations as the baker asks
// for them (64 points 0.19 mm apart, a run of texels) in nanoseconds a point on 1 thread. Not a
// test: numbers for README.md.
//
//   build/bench/bench_core [VOLUME] [ISO]     (default: ch2.nii.gz at iso 35)
#include "core/mapping.h"
#include "core/surface_box.h"
#include "core/volume_io.h"
#include "models/patterns.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/info.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

using namespace homotex;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
}   // namespace

int main(int argc, char** argv)
{
    const std::string path = argc > 1 ? argv[1] : std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const double iso = argc > 2 ? std::stod(argv[2]) : 35.0;
    const Volume v = read_volume(path);
    const Field f(v);
    const LevelSet ls{f, iso};
    MappingParams p;
    p.box = surface_box(ls, path).box;
    p.density = 1.0 / 12;
    const Image pattern = models::skin(512);

    // Surface points: crossings of the sampled field along x rows, a deterministic set.
    std::vector<Vec3> pts;
    const Volume g = sample_field_at_voxels(v);
    for (int k = 0; k < v.nz; k += 2)
        for (int j = 0; j < v.ny; j += 2)
            for (int i = 0; i + 1 < v.nx; ++i)
                if ((g.at(i, j, k) >= iso) != (g.at(i + 1, j, k) >= iso)) pts.push_back(v.position(i, j, k) + Vec3(0.5 * v.spacing.x(), 0, 0));
    const std::size_t n = pts.size();
    std::printf("%s at iso %g: %zu surface points\n", path.c_str(), iso, n);

    {
        // Batches of 64 points along a line through every 64th surface point, 0.19 mm apart (the
        // head's texel size at 12 mm a pattern instance): the field's rows stay in the cache, as
        // they do for a chart's texels.
        const Field padded(v, 3);   // (as homotex bake makes it)
        constexpr std::size_t batch = 64;
        std::vector<Vec3> x(batch);
        std::vector<double> value(batch);
        std::vector<Vec3> grad(batch);
        std::vector<FieldSample> s(batch);
        double acc = 0, tv = 0, th = 0;
        long points = 0;
        for (std::size_t c = 0; c < n; c += batch) {
            for (std::size_t i = 0; i < batch; ++i) x[i] = pts[c] + double(i) * Vec3(0.19, 0.05, 0.03);
            auto t0 = std::chrono::steady_clock::now();
            for (int r = 0; r < 20; ++r) {
                padded.value_gradient(x, value, grad);
                acc += value[std::size_t(r)];
            }
            tv += seconds_since(t0);
            t0 = std::chrono::steady_clock::now();
            for (int r = 0; r < 20; ++r) {
                padded.sample(x, s);
                acc += s[std::size_t(r)].value;
            }
            th += seconds_since(t0);
            points += 20 * long(batch);
        }
        std::printf("1 thread, batches of %zu points 0.19 mm apart: value and gradient %.1f ns a point, with the Hessian %.1f ns (%g)\n", batch,
                    tv / double(points) * 1e9, th / double(points) * 1e9, acc);
    }

    const int max_threads = tbb::info::default_concurrency();
    for (int threads : {1, max_threads}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        std::atomic<double> sink{0};
        auto t0 = std::chrono::steady_clock::now();
        const int reps = 10;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n * reps, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
            double acc = 0;
            for (std::size_t i = r.begin(); i != r.end(); ++i) acc += f.sample(pts[i % n] + Vec3(0.1, 0.2, 0.3)).hess(0, 1);
            sink = sink + acc;
        });
        const double ts = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        std::atomic<long> mapped{0};
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
            long m = 0;
            double acc = 0;
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                const std::optional<SurfaceFrame> fr = ls.frame_near(pts[i]);
                if (!fr || !p.box.contains(fr->P)) continue;
                acc += shade_frame(*fr, p, pattern)[0];
                ++m;
            }
            mapped += m;
            sink = sink + acc;
        });
        const double tm = seconds_since(t0);
        std::printf("threads %d: field samples %.2f M/s | mapped points (project + frame + map + lookup) %.2f M/s (%ld mapped)\n", threads,
                    double(n) * reps / ts / 1e6, double(mapped) / tm / 1e6, long(mapped));
    }
    return 0;
}
