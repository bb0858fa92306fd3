// Plane geometry the atlas's chart builders share (conformal disks, unfolding): triangles laid out
// in a chart's plane, their maps back to space, and a grid that finds a chart's triangles near a
// new one. Internal to bake/.
#pragma once

#include "core/mesh.h"

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace homotex::atlas_detail {

using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

// Interiors of two counter-clockwise triangles overlap by more than tol (separating axes).
bool overlap(const V2* a, const V2* b, double tol);

// Whether two triangles that do not overlap are at least `d` apart: yes where their boxes are; no
// as soon as a corner of one comes closer than d to an edge of the other; else the root of the least
// squared corner-edge distance against d (one root for the eighteen pairs: the root of the least
// square is the least root).
bool separated(const V2* a, const V2* b, double d);

// The affine map from a laid-out triangle to its place in space: X(q) = o + A (q - q0).
struct PlaneMap {
    V3 o;
    Eigen::Matrix<double, 3, 2> A;
    V3 n;
    V3 operator()(const V2& q, const V2& q0) const { return o + A * (q - q0); }
};
PlaneMap plane_map(const V3* P, const V2* Q);

// Whether a triangle with corners P in space (world units) and q in the plane (texels; s texels
// per world unit) keeps the length of every edge to within `stretch` (below half a texel: within
// `stretch` of half a texel, where float page corners dominate anyway).
bool even_edges(const V3* P, const V2* q, double s, double stretch);

// Whether triangles t and u of m have a corner in common.
bool share_corner(const Mesh& m, std::size_t t, std::size_t u);

// A laid-out triangle's bounds in the plane.
inline Eigen::AlignedBox2d plane_box(const V2* q) { return {q[0].cwiseMin(q[1]).cwiseMin(q[2]), q[0].cwiseMax(q[1]).cwiseMax(q[2])}; }

// Triangles laid out in one chart, bucketed in 16-texel cells by their bounds grown by `reach`,
// so that the ones within `reach` of a new triangle are found without looking at the rest.
struct PlaneGrid {
    double reach = 0;
    std::vector<Eigen::AlignedBox2d> boxes;   // per slot
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
    std::vector<std::uint32_t> stamp;   // per slot: the last query that saw it
    std::uint32_t query = 0;
    static constexpr double cell = 16;

    void clear()
    {
        boxes.clear();
        cells.clear();
        stamp.clear();
        query = 0;
    }
    template <class F>
    static void for_cells(const Eigen::AlignedBox2d& box, double pad, F&& f)
    {
        for (auto cx = std::int64_t(std::floor((box.min().x() - pad) / cell)); cx <= std::int64_t(std::floor((box.max().x() + pad) / cell)); ++cx)
            for (auto cy = std::int64_t(std::floor((box.min().y() - pad) / cell)); cy <= std::int64_t(std::floor((box.max().y() + pad) / cell)); ++cy)
                f((cx << 32) ^ (cy & 0xffffffff));
    }
    // The next slot, for a triangle with these bounds.
    std::uint32_t add(const Eigen::AlignedBox2d& box)
    {
        const auto slot = std::uint32_t(boxes.size());
        boxes.push_back(box);
        stamp.push_back(0);
        for_cells(box, reach, [&](std::int64_t c) { cells[c].push_back(slot); });
        return slot;
    }
    // f(slot) once for every slot whose bounds come within `reach` of `box`, until f returns false.
    // Returns whether no call returned false.
    template <class F>
    bool near(const Eigen::AlignedBox2d& box, F&& f)
    {
        ++query;
        bool go = true;
        for_cells(box, 0, [&](std::int64_t c) {
            if (!go) return;
            const auto it = cells.find(c);
            if (it == cells.end()) return;
            for (const std::uint32_t s : it->second) {
                if (stamp[s] == query) continue;
                stamp[s] = query;
                if (boxes[s].exteriorDistance(box) >= reach) continue;
                if (!f(s)) {
                    go = false;
                    return;
                }
            }
        });
        return go;
    }
};

}   // namespace homotex::atlas_detail
