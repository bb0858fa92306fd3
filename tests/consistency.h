// The texel-level consistency checks between a baked asset and the ray-caster, shared by the model
// tests (test_render) and the MRI head's (test_cli).
#pragma once

#include "core/camera.h"
#include "core/mapping.h"
#include "export/gltf_reader.h"

#include <vector>

namespace homotex::test {

struct Consistency {
    // 8-bit differences, the largest of R, G, B, one per check that could be made.
    std::vector<double> texel_vs_ray;   // a texel against the ray-caster at its surface point
    std::vector<double> ray_vs_texture;   // a ray's hit against the texture at the mesh's nearest point
    int texels_tried = 0, rays_tried = 0;
};

// Texel side: texels whose centre lies inside a random triangle of the asset are carried to space
// by the triangle (as the baker does) and projected onto the level set (mapping_frame); a ray
// from half a voxel outside that point, along the inward normal, finds the level set with the
// ray-caster's crossing search and is coloured by its hit_colour. Ray side: rays through random
// pixels of `cam` (256x256) hit the level set; the texture is sampled bilinearly (level 0, as a
// viewer magnifies) at the nearest point of the mesh. `pattern`: the pattern as the bake sampled
// it (bake_pattern).
Consistency check_consistency(const GltfScene& asset, const LevelSet& ls, const Field* mapping_field, const MappingParams& map, const Image& pattern,
                              const Camera& cam, int n, std::uint64_t seed = 1);

double percentile_of(std::vector<double> v, double p);

}   // namespace homotex::test
