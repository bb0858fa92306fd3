// The baked mesh as it is exported: one part per atlas page, vertices split wherever a mesh vertex
// has more than one place in the atlas, texture coordinates in glTF's convention.
#pragma once

#include "bake/atlas.h"
#include "core/volume.h"

#include <cstdint>
#include <vector>

namespace homotex {

// Where a vertex's normal is more than 60 degrees from a face it belongs to (a crease: the cap
// that closes a surface at the grid's border meets the level set at about a right angle, and the
// decimater's cap vertices take the clamped field's gradient, which lies along the cap), that
// corner gets a normal of its own: the vertex's faces so far off are grouped by direction (each
// within 30 degrees of its group's first face, in triangle order), and each group's corners take
// its area-weighted mean. group[3 t + k]: corner k of triangle t's group (0: the vertex's normal);
// normal[3 (3 t + k) ..]: that corner's normal where group > 0.
constexpr double crease_cosine = 0.5;   // cos 60 degrees
constexpr double cluster_cosine = 0.866;   // cos 30 degrees
struct CreaseNormals {
    std::vector<std::uint8_t> group;
    std::vector<float> normal;
};
CreaseNormals crease_normals(const Mesh& m);

// Part p holds the triangles on page p (in mesh order), with positions and normals copied from m
// (split at creases: crease_normals) and uvs = page position / page size (u right, v down from the
// top row).
std::vector<Mesh> atlas_meshes(const Mesh& m, const Atlas& atlas);

}   // namespace homotex
