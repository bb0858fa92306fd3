// One chart's planar layout by least-squares conformal maps (CGAL Surface_mesh_parameterization):
// a connected set of triangles with the topology of a disk, flattened with the least angle
// distortion, then scaled to texels.
#pragma once

#include "core/mesh.h"

#include <Eigen/Dense>

#include <cstdint>
#include <vector>

namespace homotex {

// Lays out the triangles `tris` of m (edge-connected, one boundary loop, no vertex where the set
// pinches) in the plane: uv[3 t + k] for corner k of triangle t, in texels of size texel_size,
// counter-clockwise, scaled so that the most triangles keep their size to within `tolerance`
// (relative). Returns false (uv untouched) when CGAL cannot parameterize the set.
bool conformal_layout(const Mesh& m, const std::vector<std::uint32_t>& tris, double texel_size, double tolerance, std::vector<Eigen::Vector2d>& uv);

}   // namespace homotex
