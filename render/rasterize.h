// The mesh renderer: a software rasterizer for a baked asset (what `homotex render` draws), the
// image side of the consistency checks against the ray-caster.
//  - z-buffer at pixel centres, the top-left fill rule (no pixel drawn twice along a shared edge),
//    triangles clipped at the near plane;
//  - perspective-correct texture coordinates and normals;
//  - trilinear filtering: bilinear within a level of a box-filtered mip chain, the level from the
//    texture coordinates' screen derivatives (as OpenGL's LINEAR_MIPMAP_LINEAR);
//  - unlit or the ray-caster's headlight lambert (lambert_factor).
#pragma once

#include "core/camera.h"
#include "export/gltf_reader.h"
#include "render/raycast.h"

#include <functional>
#include <memory>
#include <vector>

namespace homotex {

// A texture and its mip chain: level 0 the image, each next level half the size (rounded down, at
// least 1) with every texel the mean of the 2x2 (at an odd edge 2x3 or 3x3) texels it covers.
class MipTexture {
public:
    explicit MipTexture(const Image& img);
    int levels() const { return int(levels_.size()); }
    const Image& level(int i) const { return levels_[std::size_t(i)]; }
    // glTF texture coordinates: (0,0) the top-left corner of the image, (1,1) the bottom-right;
    // clamped to the edge. `lod`: log2 of texels per pixel, clamped to the chain.
    Color sample(double u, double v, double lod) const;
    // Bilinear at one level.
    Color bilinear(int level, double u, double v) const;

private:
    std::vector<Image> levels_;
};

struct RasterOptions {
    Camera camera;
    int width = 512, height = 512;
    int samples = 1;   // sub-pixels per pixel along each axis (samples^2), averaged
    Shading shading = Shading::unlit;
    std::function<void(double)> progress;
};

struct RasterStats {
    long triangles = 0;   // drawn (after clipping, before the pixel test)
    long clipped = 0;   // triangles cut by the near plane
    long covered_pixels = 0;   // sub-pixels a triangle covers
};

// A scene ready to draw: its textures' mip chains built once (as a viewer does at load time).
// Holds a reference: the scene must outlive it.
class MeshRenderer {
public:
    explicit MeshRenderer(const GltfScene& scene);
    // Draws the scene: RGBA, colour averaged over the pixel's covered sub-pixels, alpha the
    // covered fraction. Tiles run in parallel with oneTBB; the bytes do not depend on the thread
    // count.
    Image draw(const RasterOptions& opt, RasterStats* stats = nullptr) const;

private:
    const GltfScene& scene_;
    std::vector<std::unique_ptr<MipTexture>> mips_;
};

// MeshRenderer(scene).draw(opt): one image.
Image rasterize(const GltfScene& scene, const RasterOptions& opt, RasterStats* stats = nullptr);

}   // namespace homotex
