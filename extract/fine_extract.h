// The level set extracted on a grid finer than the volume's (docs/extract.md, "Coarse grids"):
// where the grid is coarse for the surface (the paper's Figure 8 maps a pattern onto a 4x4x4
// volume), Marching Cubes on the voxels gives a faceted mesh whose silhouette and shading do not
// follow the smooth C2 field. The same field sampled K times finer along each axis does.
#pragma once

#include "core/frame.h"
#include "core/mesh.h"
#include "extract/decimate.h"
#include "extract/marching_cubes.h"

#include <functional>
#include <optional>
#include <string>

namespace homotex {

// Marching Cubes on ls's field sampled at K fine samples per voxel along each axis (K = 1: the
// voxels), every vertex refined along its fine edge onto the field's exact level set (regula
// falsi), normals from the gradient; closed by caps half a fine voxel outside the grid where the
// surface reaches the border (area-weighted normals there). Deterministic at any thread count.
// pad false: surfaces that reach the border stay open (MarchingCubesOptions::pad); source: the file
// a refusal for memory names (MarchingCubesOptions::source).
Mesh marching_cubes_fine(const LevelSet& ls, int K, bool pad = true, const std::function<void(double)>& progress = {},
                         const std::string& source = "the volume");

// Per fine-grid vertex of m, refined in place along the fine grid edge it lies on onto the zero of
// g (g(a) and g(b) of opposite signs at the edge's ends; Illinois regula falsi, 12 steps at most);
// vertices not strictly inside an edge of `fine` (the caps, the centre vertices) stay.
void refine_on_fine_edges(Mesh& m, const Volume& fine, const std::function<double(const Vec3&)>& g);

// Area-weighted vertex normals (the sum of the incident faces' cross products, normalised).
void area_weighted_normals(Mesh& m);

// The supersampling that `bake` and `extract` choose by default: the smallest K of 1, 2, 4, 8 at
// which the mesh's largest distance from the level set (surface_error: seven points a triangle)
// is at most `tolerance` world units, while the fine grid has at most `most_cells` cells; K = 1's
// mesh is `coarse` (already extracted). Returns K and, for K > 1, the fine mesh in `out`. Where
// not even K = 2 fits the budget, K = 1 unmeasured (distance.samples 0): scans of millions of
// voxels are fine for their surfaces, and the measure would cost a tenth of a second.
struct SupersampleChoice {
    int K = 1;
    SurfaceError distance;   // of the mesh chosen
    SurfaceError coarse;   // of K = 1's
};
SupersampleChoice choose_supersample(const Mesh& coarse, const LevelSet& ls, double tolerance, double most_cells, bool pad, Mesh& out,
                                     const std::function<void(double)>& progress = {}, const std::string& source = "the volume");

// Marching Cubes (mo) on ls's level set (v its volume) at K samples per voxel, or with no K the
// choice of choose_supersample: the smallest K of 1, 2, 4, 8 at which the mesh lies within a
// tenth of a voxel of the level set, the fine grid at most 2^24 cells. `choice` tells what was done.
Mesh extract_level_set(const Volume& v, const LevelSet& ls, const MarchingCubesOptions& mo, std::optional<int> K, SupersampleChoice& choice,
                       MarchingCubesStats* stats = nullptr);
// The supersampling and its reason in one line, for the summaries (`automatic`: no K was given).
std::string describe(const SupersampleChoice& c, bool automatic, double voxel);

}   // namespace homotex
