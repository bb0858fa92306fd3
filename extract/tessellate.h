// Bezier patches to one triangle mesh within a chordal error: a grid per patch, counts shared
// across joins so that the mesh is welded there without cracks, poles collapsed to one vertex.
#pragma once

#include "core/mesh.h"
#include "extract/patch_joins.h"

#include <cstdint>
#include <string>
#include <vector>

namespace homotex {

struct TessellateOptions {
    double max_error = 0;   // world units a triangle may stray from its patch; > 0
    int max_segments = 512;   // most grid segments along either direction of a patch
};

// Tessellates the (oriented) patches. Every patch gets a uniform grid; the counts along sides that
// meet at a join are one count, the largest any of its patches needs. Error is measured as the
// distance between S(u, v) and the triangle's point at the same (u, v), at the midpoints of every
// grid edge and cell diagonal and at the cell centres, and counts grow until it is within max_error.
// Throws InputError naming `source` where max_segments is not enough.
PatchMesh tessellate(const std::vector<BezierPatch>& patches, const PatchTopology& topo, const TessellateOptions& opt, const std::string& source);

}   // namespace homotex
