// Decimation of an extracted surface with OpenMesh's quadric decimater, constrained to stay on the
// level set of the field it came from.
#pragma once

#include "core/frame.h"
#include "core/mesh.h"

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace homotex {

struct DecimateOptions {
    std::size_t max_triangles = 0;   // target triangle count; 0: use ratio
    double ratio = 0;   // target = ratio * triangles, in (0, 1]; 0 with max_triangles 0: no decimation
    double max_error = 0;   // world units: no collapse may put the surface farther from the
        // level set than this (0: half the smallest voxel spacing)
    double max_normal_deviation = 60;   // degrees: a collapse may not turn a face's normal more
    // The fraction of the collapses done, now and then, and 1 at the end; called from worker
    // threads, one at a time. The result does not depend on it.
    std::function<void(double)> progress;
    // The file a refusal for memory names: the decimater's working memory is estimated (about 128
    // bytes an input triangle) and checked against what is available before it starts.
    std::string source = "the mesh";
};

// What the decimater keeps the surface close to. estimate(x): a cheap distance from x to the
// surface, world units, checked at sample points of every face a collapse changes; measured(x):
// the distance reported afterwards (may be more careful); normal(x): the outward normal for a
// kept vertex, or nothing to take the faces' area-weighted normal.
class SurfaceDistance {
public:
    virtual ~SurfaceDistance() = default;
    virtual double estimate(const Vec3& x) const = 0;
    // The same estimate given the gradient's norm near x (the decimater passes the smallest of the
    // face's corners', from gradient_norm), where that makes it cheaper; by default estimate(x).
    virtual double estimate_with(const Vec3& x, double gradient_norm) const
    {
        (void)gradient_norm;
        return estimate(x);
    }
    // The gradient's norm at a vertex for estimate_with, or 0 where there is none to give.
    virtual double gradient_norm(const Vec3&) const { return 0; }
    virtual double measured(const Vec3& x) const { return estimate(x); }
    virtual std::optional<Vec3> normal(const Vec3& x) const = 0;
    virtual double spacing() const = 0;   // the default max_error is half of this
};

// The distance to a level set: |f - iso| / |grad f| (points outside the grid, on the padding's
// caps, count as 0), or with the gradient's norm given, |f - iso| / that (the value alone costs
// half as much; the corners' gradient stands for the face's); measured by the walk onto the level
// set where that estimate is over a tenth of a voxel; normals from the gradient.
class LevelSetDistance : public SurfaceDistance {
public:
    explicit LevelSetDistance(const LevelSet& ls) : ls_(ls) {}
    double estimate(const Vec3& x) const override;
    double estimate_with(const Vec3& x, double gradient_norm) const override;
    double gradient_norm(const Vec3& x) const override;
    double measured(const Vec3& x) const override;
    std::optional<Vec3> normal(const Vec3& x) const override;
    double spacing() const override { return ls_.field.min_spacing(); }

private:
    const LevelSet& ls_;
};

// Distance of the surface from the level set, sampled over every triangle (its vertices, edge
// midpoints, centroid and the three points halfway from the centroid to the vertices), world
// units: |f - iso| / |grad f| where that is under a tenth of a voxel, else the length of the
// Newton walk onto the level set. Points outside the grid (the padding's caps) count as 0.
struct SurfaceError {
    double max = 0, mean = 0;
    std::size_t samples = 0;
};
SurfaceError surface_error(const Mesh& m, const LevelSet& ls);
SurfaceError surface_error(const Mesh& m, const SurfaceDistance& d);

struct DecimateReport {
    std::size_t triangles_before = 0, triangles_after = 0;
    SurfaceError error;
    bool reached_target = true;   // false when the error bound stopped the decimater first
};

// Halfedge collapses in quadric-error order (OpenMesh ModQuadric), each allowed only if the
// faces it changes keep every sample point within max_error of the level set and no face normal
// turns by more than max_normal_deviation. OpenMesh's link condition keeps a closed 2-manifold
// closed and manifold. Kept vertices do not move, so they stay on the level set. Normals are taken
// again from the field's gradient. Meshes of 200,000 triangles or more are decimated in slabs side
// by side (oneTBB), their seams collapsed afterwards; the same result at any thread count.
Mesh decimate(const Mesh& m, const LevelSet& ls, const DecimateOptions& opt, DecimateReport* report = nullptr);
// The same against any surface (a carved one: extract/carve.h).
Mesh decimate(const Mesh& m, const SurfaceDistance& d, const DecimateOptions& opt, DecimateReport* report = nullptr);

}   // namespace homotex
