// Marching Cubes throughput, not a test: the core pass (cases, vertices, triangles on the field's
// grid, no projection, no normals) and the full extract (plus projection onto the level set and normals), in
// voxels/s and triangles/s, at 1 and 2 threads. Prints one line per run; bench/compare_mc.py runs
// VTK and scikit-image on the same volume and iso and puts the lines side by side.
//
//   build/bench/bench_extract VOLUME ISO [REPEATS]
#include "core/volume_io.h"
#include "extract/marching_cubes.h"

#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

using namespace homotex;

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: bench_extract VOLUME ISO [REPEATS]\n");
        return 2;
    }
    const Volume v = read_volume(argv[1]);
    const double iso = std::stod(argv[2]);
    const int repeats = argc > 3 ? std::stoi(argv[3]) : 5;
    const double voxels = double(v.size());
    for (int threads : {1, 2}) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        for (bool project : {false, true}) {
            MarchingCubesOptions o;
            o.iso = iso;
            o.project = project;
            double best = 1e30;
            std::size_t tris = 0;
            for (int r = 0; r < repeats; ++r) {
                const auto t0 = std::chrono::steady_clock::now();
                const Mesh m = marching_cubes(v, o);
                best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                tris = m.triangle_count();
            }
            std::printf("homotex %-13s threads %d: %.3f s  %.1f Mvoxels/s  %.2f Mtriangles/s  (%zu triangles, best of %d)\n",
                        project ? "full extract" : "core MC pass", threads, best, voxels / best / 1e6, double(tris) / best / 1e6, tris, repeats);
        }
    }
    return 0;
}
