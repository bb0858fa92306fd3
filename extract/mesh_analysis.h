// What a mesh is, topologically and geometrically: used by the tests, the CLI and the reports.
#pragma once

#include "core/mesh.h"
#include "core/mesh_util.h"

#include <cstddef>
#include <string>

namespace homotex {

struct MeshAnalysis {
    std::size_t vertices = 0, triangles = 0, edges = 0;
    std::size_t components = 0;   // edge-connected components of triangles
    std::size_t boundary_edges = 0;   // edges with one triangle
    std::size_t nonmanifold_edges = 0;   // edges with three or more triangles
    std::size_t nonmanifold_vertices = 0;   // vertices whose triangles form more than one fan
    std::size_t misoriented_edges = 0;   // edges whose two triangles traverse it the same way
    std::size_t degenerate_triangles = 0;   // a repeated index or zero area
    std::size_t unused_vertices = 0;
    long euler = 0;   // V - E + F (over used vertices)
    long genus = -1;   // sum over components of (2 - chi_i) / 2; -1 unless closed and manifold
    int self_intersections = -1;   // pairs of intersecting triangles (CGAL); -1: not checked
    double area = 0;   // world units^2
    double volume = 0;   // signed, world units^3 (positive: outward orientation)

    bool closed_manifold() const { return boundary_edges == 0 && nonmanifold_edges == 0 && nonmanifold_vertices == 0 && misoriented_edges == 0; }
};

// Counts everything above. check_self_intersections runs CGAL's does_self_intersect /
// self_intersections on a Surface_mesh copy (only when the mesh is manifold; O(n log n)).
MeshAnalysis analyze_mesh(const Mesh& m, bool check_self_intersections = false);

// A few lines for humans ("vertices 1234, triangles ...").
std::string describe(const MeshAnalysis& a);

}   // namespace homotex
