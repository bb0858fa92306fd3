// The C2 cubic B-spline field over a Volume (docs/mapping.md §1): value, gradient and Hessian in world
// units from one pass over the 4x4x4 neighbourhood, samples clamped to the nearest edge sample
// outside the grid.
#pragma once

#include "core/volume.h"

#include <functional>
#include <span>
#include <vector>

namespace homotex {

struct FieldSample {
    double value = 0;
    Vec3 grad = Vec3::Zero();   // world units: value per world unit
    Mat3 hess = Mat3::Zero();   // symmetric, value per world unit squared
};

// Cubic B-spline weights for tau in [0,1) from sample 1 of a 4-sample run (docs/mapping.md §1 table):
// w[0..3], first derivatives d[0..3] and second derivatives dd[0..3] with respect to tau.
struct BSplineWeights {
    double w[4], d[4], dd[4];
};
BSplineWeights bspline_weights(double tau);

struct FieldRows;   // (internal: where an evaluation reads its samples)

// A view of a Volume as a continuous field. Holds a reference: the Volume must outlive it.
class Field {
public:
    explicit Field(const Volume& v);
    // The same field, evaluated from a copy of v's samples with the edge samples repeated `pad`
    // times beyond every face (what the clamp reads there): points up to pad - 1 samples outside
    // the grid are evaluated from whole rows in memory, not through clamped indices, with the
    // same bits as Field(v). Costs the copy (v's size and a few per cent); pad >= 0.
    Field(const Volume& v, int pad);
    // The padding bake and raycast give the level set's field: the caps that close the surface
    // half a voxel outside the grid, and the Newton steps and ray hits near them, read whole rows.
    static constexpr int surface_pad = 3;

    // Value, gradient and Hessian at world position x. Thread-safe (const, no state).
    FieldSample sample(const Vec3& x) const;
    // Value alone (cheaper; 64 multiply-adds).
    double value(const Vec3& x) const;
    // Value and gradient without the Hessian (s.hess is left zero).
    FieldSample value_gradient(const Vec3& x) const;
    // The same for many points: out[i] is sample(x[i]), value[i] and grad[i] are
    // value_gradient(x[i])'s, bit for bit. Faster than one call a point: the evaluations of two
    // points run interleaved, so each hides the other's latency (in the two halves of AVX-512
    // registers where the processor has them).
    void sample(std::span<const Vec3> x, std::span<FieldSample> out) const;
    void value_gradient(std::span<const Vec3> x, std::span<double> value, std::span<Vec3> grad) const;

    const Volume& volume() const { return v_; }
    double min_spacing() const { return v_.spacing.minCoeff(); }

private:
    FieldRows rows() const;
    const Volume& v_;
    Vec3 inv_spacing_;
    int pad_ = 0;
    std::vector<float> padded_;   // with pad_ > 0: v_'s samples, padded as above
};

// The field's value at every sample position, (V[-1] + 4 V[0] + V[1]) / 6 along each axis with
// edge clamping (x, then y, then z, each pass rounded to float): the grid Marching Cubes runs on,
// so the mesh and the ray-caster see one surface. oneTBB-parallel over slabs of slices.
Volume sample_field_at_voxels(const Volume& v);

// The same values a slice at a time, without a copy of the volume: for each k in [k0, k1) in
// turn, f(k, G) with G the nx * ny values of sample_field_at_voxels(v) in slice k, bit for bit
// (valid during the call). Keeps three slices filtered along x and y, so a slab costs its own
// slices and the two beside it.
void for_field_slices_at_voxels(const Volume& v, int k0, int k1, const std::function<void(int k, const float* G)>& f);

}   // namespace homotex
