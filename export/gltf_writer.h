// glTF 2.0 output through tinygltf. glTF is metres with +Y up and +Z towards the viewer; volumes
// are in their file's units with the scanner's axes (NIfTI's RAS+: +x right, +y anterior, +z
// superior). The writer converts both, so a head is life-sized, upright and faces the viewer.
#pragma once

#include "core/camera.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/units.h"
#include "core/volume.h"

#include <optional>
#include <string>
#include <vector>

namespace homotex {

struct GltfOptions {
    // World-to-glTF: glTF = to_gltf * (scale * axes * world). Default: scanner RAS+ to glTF
    // (x_gltf = -x (the subject's left is the viewer's right), y_gltf = z (superior up),
    // z_gltf = y (anterior towards the viewer)).
    Mat3 axes = Mat3::Identity();   // Volume::axes: grid frame to scanner frame
    Mat3 to_gltf = (Mat3() << -1, 0, 0, 0, 0, 1, 0, 1, 0).finished();
    double metres_per_unit = 1e-3;   // mm by default
    Vec3 origin = Vec3::Zero();   // the world point that becomes glTF's origin (--center: the surface's centre)
    std::string generator = "homotex";
    bool unlit = false;   // adds KHR_materials_unlit
    bool jpeg = false;   // textures as JPEG instead of PNG
    bool double_sided = false;   // the surface is open (has a boundary): materials doubleSided, so viewers draw its inside
    std::optional<Camera> camera;   // world units and frame, like the mesh
    std::string extras_json;   // a JSON object for asset.extras (the parameters used), or empty; also the surface node's extras (Blender's custom properties)
    std::string name = "surface";   // the scene, node and mesh (materials: name + " atlas N")
    std::string copyright;   // asset.copyright, when given
    // asset.extras also gets "world_to_gltf": {"rotation": to_gltf * axes, 9 numbers row by row,
    // "metres_per_unit": ..., "origin": [x, y, z] (world units)}: glTF = metres_per_unit *
    // rotation * (world - origin), so readers (homotex render) can go back to world units.
};

// What a textured asset is made of: parts[i] is drawn with textures[i] (its uvs index that image);
// without textures, every part gets one grey material.
struct GltfAsset {
    std::vector<Mesh> parts;
    std::vector<Image> textures;
};

// The to_gltf rotation that puts scanner axis `up` ("+x", "-x", "+y", "-y", "+z", "-z") at glTF +Y;
// the forward axis (towards the viewer, glTF +Z) is +y for a z-up volume and +z otherwise. Throws
// InputError naming `what` for another name.
Mat3 up_rotation(const std::string& up, const std::string& what = "--up");

// Writes the asset as .glb (one binary file, textures inside) or .gltf (JSON beside a .bin and one
// image file per texture, named after the .gltf), chosen by the extension. POSITION with min/max,
// unit NORMAL, TEXCOORD_0 when the part has uvs, indices uint16 or uint32 as needed; materials
// metallic 0, roughness 1, textures sRGB baseColor with LINEAR / LINEAR_MIPMAP_LINEAR sampling and
// clamped edges. Triangle winding is flipped when the transform mirrors, so faces stay
// counter-clockwise seen from outside. Every file goes through a temporary name and is renamed when
// complete (the .gltf last); on failure nothing is left. Throws InputError naming the file.
void write_gltf(const std::string& path, const GltfAsset& asset, const GltfOptions& opt);

// An untextured mesh as .glb (write_gltf with one part).
void write_glb(const std::string& path, const Mesh& m, const GltfOptions& opt);

}   // namespace homotex
