// Marching Cubes on the B-spline field (docs/mapping.md §1-2): the grid of the field's values at the
// voxels is triangulated, then every vertex is moved onto the field's exact level set.
#pragma once

#include "core/frame.h"
#include "core/mesh.h"

#include <functional>
#include <string>

namespace homotex {

struct MarchingCubesOptions {
    double iso = 0;
    Inside inside = Inside::greater;   // the object: {f >= iso} or {f <= iso}
    // Pad the grid with one layer of outside samples, so a surface that reaches the border is
    // closed by a cap half a voxel outside the grid (normal: the boundary plane's). false: such
    // surfaces stay open.
    bool pad = true;
    // Move vertices onto the exact level set (docs/mapping.md §2) and take normals from the gradient.
    // false: the bare pass, vertices at the grid's linear crossings and no normals (cap_vertices
    // is not counted then).
    bool project = true;
    // Where the grid's values come from. Empty: the volume's B-spline field at its voxels. Set:
    // plane(k, out) writes plane k (0 .. nz - 1) of the grid, nx * ny values with x fastest,
    // relative to the surface (>= 0 inside, < 0 outside; iso and inside are not used). The volume
    // then gives only the grid's dims, origin and spacing (its data may be empty), and project
    // must be false. Called from worker threads, each plane possibly more than once: it must be
    // thread-safe and return the same values every time.
    std::function<void(int k, float* out)> planes;
    // Progress callback: fraction done in [0,1]; called from the calling thread only.
    std::function<void(double)> progress;
    // The file a refusal for memory names: the mesh's arrays are checked against the memory
    // available (core/memory.h) as every chunk of slabs is reserved and before the chunks are
    // joined, so a surface too large for the machine ends in "FILE: needs ... for the surface's
    // mesh" instead of the out-of-memory killer.
    std::string source = "the volume";
};

struct MarchingCubesStats {
    std::size_t cells_crossed = 0;
    std::size_t center_vertices = 0;   // loops that needed a vertex of their own (see mc_tables.h)
    std::size_t projection_failures = 0;   // edge vertices whose root search did not converge
    std::size_t cap_vertices = 0;   // vertices on the padding's cap (not projected)
};

// Triangulates {f = iso} of the volume's B-spline field f.
//  - Values equal to iso count as inside (the rule that decides every tie, so no tie leaves a hole);
//    a crossing is kept at least 1e-4 of an edge from either sample, so ties make no coincident
//    vertices.
//  - Each edge vertex is moved along its edge onto the exact level set of f (the bracketed root of
//    f - iso: f equals the grid at the samples), so projection never folds the mesh. Loops that
//    need a centre vertex (mc_tables.h; about 3 in 10^4 vertices on the MRI head) get the mean of
//    their loop, which is near but not on the level set.
//  - Ambiguous faces are decided by the asymptotic decider on the face's own four values; each
//    edge's vertex is created once (slab-local indexing, no hash map).
//  - Output: closed (with pad), 2-manifold, triangles counter-clockwise seen from outside, unit
//    outward normals. Vertex order and triangle order depend only on the input: the bytes are the
//    same at any thread count.
// Runs in parallel over z slabs with oneTBB (limit threads with tbb::global_control).
Mesh marching_cubes(const Volume& v, const MarchingCubesOptions& opt, MarchingCubesStats* stats = nullptr);

}   // namespace homotex
