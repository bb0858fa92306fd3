// Keeping some connected components of a mesh (the MRI head's skin without its sinuses, say).
#pragma once

#include "core/mesh.h"

#include <cstddef>
#include <string>

namespace homotex {

struct ComponentFilter {
    enum class Keep { all, largest, at_least } keep = Keep::all;
    std::size_t min_triangles = 0;   // for at_least: components with fewer triangles are dropped
};

// Parses "all", "largest" or a triangle count N (keep components of at least N triangles).
ComponentFilter parse_keep(const std::string& s, const std::string& what = "--keep");

struct ComponentReport {
    std::size_t components = 0, kept = 0;
    std::size_t triangles_dropped = 0;
};

// Components are vertex-connected sets of triangles. The kept triangles stay in their order and the
// used vertices are renumbered in their order, so the result is as deterministic as the input.
Mesh filter_components(const Mesh& m, const ComponentFilter& f, ComponentReport* report = nullptr);

}   // namespace homotex
