// The nearest point of a mesh to a point of space (CGAL's AABB tree), and what a viewer shows
// there: the texture sampled bilinearly at the point's texture coordinates. The ray-to-texture
// side of the consistency checks.
#pragma once

#include "core/mesh.h"
#include "core/pattern.h"
#include "core/box.h"

#include <memory>
#include <vector>

namespace homotex {

struct MeshPoint {
    std::size_t part = 0, triangle = 0;
    Vec3 bary = Vec3::Zero();   // barycentric coordinates of the nearest point in that triangle
    Vec3 point = Vec3::Zero();
    double distance = 0;
};

class MeshProbe {
public:
    // Holds references: the parts must outlive the probe.
    explicit MeshProbe(const std::vector<Mesh>& parts);
    ~MeshProbe();
    MeshProbe(const MeshProbe&) = delete;
    MeshProbe& operator=(const MeshProbe&) = delete;

    // The nearest point over all parts' triangles (ties: the tree's choice, deterministic).
    MeshPoint nearest(const Vec3& p) const;
    // Texture coordinates at a mesh point (the part must have uvs).
    Vec2 uv(const MeshPoint& m) const;

private:
    struct Tree;
    const std::vector<Mesh>& parts_;
    std::unique_ptr<Tree> tree_;
};

}   // namespace homotex
