// The carved surface as real geometry (docs/mapping.md §8): Marching Cubes on the carved field g sampled
// on a grid `supersample` times finer than the volume, so a pattern finer than the voxels still
// carves (the paper's Figure 8). g is evaluated only where the surface's field cannot decide its
// sign (ValueBlocks over the volume), and the fine grid is streamed plane by plane through
// Marching Cubes: memory grows with the surface, not with the fine grid.
#pragma once

#include "core/cavity.h"
#include "core/mesh.h"
#include "extract/decimate.h"

#include <array>
#include <functional>
#include <string>

namespace homotex {

struct CarveOptions {
    int supersample = 2;   // fine samples per voxel along each axis, 1 .. 8
    std::function<void(double)> progress;   // from the calling thread only
    std::string source = "the volume";   // the file a refusal for memory names (MarchingCubesOptions::source)
};

struct CarveStats {
    std::array<int, 3> dims{0, 0, 0};   // the fine grid
    Vec3 spacing = Vec3::Zero();   // its spacing, world units
    long samples = 0;   // fine samples whose field value was taken
    long undecided_samples = 0;   // of those, where the field alone did not decide g (walked onto the level set; the pattern within the zone)
};

// Extracts {g = 0}: closed by caps half a fine voxel outside the grid where the solid reaches the
// border, 2-manifold, counter-clockwise from outside, with area-weighted vertex normals. Vertices
// lie on the fine grid's edges, at g's linear crossing refined to g's own zero on the edge
// (regula falsi). Deterministic at any thread count.
Mesh extract_carved(const CarvedField& g, const CarveOptions& opt, CarveStats* stats = nullptr);

// What the decimater keeps a carved surface close to: |g| itself in depth mode (world units; where
// the pattern varies fast g is steeper than a distance, so |g| overstates the distance and the
// cavity walls are kept), |g| (HI - LO) / |grad f| in intensity mode; 0 outside the grid (the caps);
// normals area-weighted. spacing(): the fine grid's.
class CarvedDistance : public SurfaceDistance {
public:
    CarvedDistance(const CarvedField& g, int supersample) : g_(g), k_(supersample) {}
    double estimate(const Vec3& x) const override;
    std::optional<Vec3> normal(const Vec3&) const override { return std::nullopt; }
    double spacing() const override { return g_.surface().field.min_spacing() / k_; }

private:
    const CarvedField& g_;
    int k_;
};

}   // namespace homotex
