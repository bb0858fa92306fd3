// glTF 2.0 output through tinygltf. glTF is metres with +Y up and +Z towards the viewer; volumes
// are in their file's units with the scanner's axes (NIfTI's RAS+: +x right, +y anterior, +z
// superior). The writer converts both, so a head is life-sized, upright and faces the viewer.
#pragma once

#include "core/mesh.h"
#include "core/volume.h"

#include <string>

namespace homotex {

struct GltfOptions {
    // World-to-glTF: glTF = to_gltf * (scale * axes * world). Default: scanner RAS+ to glTF
    // (x_gltf = -x (the subject's left is the viewer's right), y_gltf = z (superior up),
    // z_gltf = y (anterior towards the viewer)).
    Mat3 axes = Mat3::Identity();   // Volume::axes: grid frame to scanner frame
    Mat3 to_gltf = (Mat3() << -1, 0, 0, 0, 0, 1, 0, 1, 0).finished();
    double metres_per_unit = 1e-3;   // mm by default
    std::string generator = "homotex";
};

// Metres per world unit for a Volume's units ("mm" and "unknown" -> 1e-3, "m" -> 1, "um" -> 1e-6).
double metres_per_unit(const std::string& units);

// Writes an untextured mesh (POSITION with min/max, NORMAL, indices uint16 or uint32 as needed, one
// grey material: metallic 0, roughness 1) as binary .glb. Triangle winding is flipped when the
// transform mirrors, so faces stay counter-clockwise seen from outside. Written to a temporary file
// renamed when complete; throws InputError naming the file.
void write_glb(const std::string& path, const Mesh& m, const GltfOptions& opt);

}  // namespace homotex
