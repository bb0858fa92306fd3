// glTF 2.0 input through tinygltf, images decoded by libspng / libjpeg-turbo (core/image.h): what `homotex render` draws.
// Reads any triangle asset (ours or another tool's) and, when the asset carries homotex's
// extras.world_to_gltf, takes it back to the volume's world units and frame.
#pragma once

#include "core/box.h"
#include "core/camera.h"
#include "core/pattern.h"
#include "export/gltf_writer.h"

#include <optional>
#include <string>

namespace homotex {

struct GltfScene {
    // parts[i] is textured with textures[texture_of[i]] (-1: untextured, drawn in base_colour[i]).
    GltfAsset asset;
    std::vector<int> texture_of;
    std::vector<Color> base_colour;
    std::optional<Camera> camera;   // the first camera node of the scene, if any
    bool world_frame = false;   // true: positions, normals and camera are in world units (extras.world_to_gltf)
    Mat3 world_to_gltf = Mat3::Identity();   // rotation, when world_frame
    double metres_per_unit = 1;
    Vec3 origin = Vec3::Zero();   // the world point at glTF's origin, when world_frame
    std::optional<Box> surface_box;   // extras.homotex.parameters' surface_box (what --view frames), world units
};

// Reads .glb or .gltf: every TRIANGLES primitive of the default scene's mesh nodes, node
// transforms applied, POSITION (required), NORMAL and TEXCOORD_0 (float, or normalized integers),
// indices of any unsigned type (or none), the baseColorTexture's image. Throws InputError naming
// the file for anything it cannot read (with tinygltf's, libspng's or libjpeg-turbo's message),
// and an image of more than max_pixels pixels (core/image.h) before its pixels are allocated.
GltfScene read_gltf(const std::string& path, std::size_t max_pixels = max_image_pixels);

}   // namespace homotex
