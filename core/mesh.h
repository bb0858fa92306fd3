// The triangle mesh that crosses stages (extract -> bake -> export). Plain arrays.
#pragma once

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

}  // namespace homotex
