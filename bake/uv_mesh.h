// The baked mesh as it is exported: one part per atlas page, vertices split wherever a mesh vertex
// has more than one place in the atlas, texture coordinates in glTF's convention.
#pragma once

#include "bake/atlas.h"

#include <vector>

namespace homotex {

// Part p holds the triangles on page p (in mesh order), with positions and normals copied from m
// and uvs = page position / page size (u right, v down from the top row).
std::vector<Mesh> atlas_meshes(const Mesh& m, const Atlas& atlas);

}  // namespace homotex
