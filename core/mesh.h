// The triangle mesh that crosses stages (extract -> bake -> export). Plain arrays.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <vector>

namespace homotex {

// positions and normals: 3 floats per vertex (world units; unit normals, outward). uvs: 2 floats
// per vertex or empty. indices: 3 per triangle, counter-clockwise seen from outside.
struct Mesh {
    std::vector<float> positions;
    std::vector<float> normals;
    std::vector<float> uvs;
    std::vector<std::uint32_t> indices;

    std::size_t vertex_count() const { return positions.size() / 3; }
    std::size_t triangle_count() const { return indices.size() / 3; }
};

// Vertex v's position.
inline Eigen::Vector3d mesh_vertex(const Mesh& m, std::uint32_t v) { return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]}; }

// A mesh tessellated from Bezier patches (extract/tessellate.h), and for every triangle the patch
// it lies on and its corners' (u, v) there, so that a point of the triangle can be carried to its
// true place on the patch: (u, v) = sum_k b_k params[6 t + 2 k ..] for barycentric coordinates b.
struct PatchMesh {
    Mesh mesh;   // welded across joins; outward normals (averaged where patches meet)
    std::vector<std::uint32_t> patch;   // per triangle
    std::vector<float> params;   // 6 per triangle: (u, v) of each corner on its patch
    std::vector<std::array<int, 2>> segments;   // per patch: grid segments along u and v
    double max_error = 0;   // the largest deviation measured at the test points
};

}   // namespace homotex
