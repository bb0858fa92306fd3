// Utilities over the Mesh of core/mesh.h that more than one stage uses.
#pragma once

#include "core/box.h"
#include "core/mesh.h"

#include <cstddef>
#include <numeric>
#include <vector>

namespace homotex {

// The bounds of the mesh's vertices (lo above hi for a mesh without vertices).
Box mesh_bounds(const Mesh& m);

// Disjoint sets over 0 .. n-1 with path halving; each set is represented by its lowest member, so
// the representatives do not depend on the order of the unions.
struct UnionFind {
    std::vector<std::size_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), std::size_t(0)); }
    std::size_t find(std::size_t x)
    {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(std::size_t a, std::size_t b)
    {
        a = find(a), b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

}   // namespace homotex
