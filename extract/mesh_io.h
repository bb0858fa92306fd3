// Writing and reading meshes as PLY or OBJ (by extension) through OpenMesh's IO.
#pragma once

#include "core/mesh.h"

#include <string>

namespace homotex {

// Positions, normals and triangles; binary PLY for .ply, text OBJ for .obj. Written to a temporary
// file renamed when complete. Throws InputError naming the file.
void write_mesh_file(const std::string& path, const Mesh& m);

// Reads .ply, .obj, .off or .stl (triangulated on reading). Throws InputError naming the file.
Mesh read_mesh_file(const std::string& path);

}   // namespace homotex
