// The default box of docs/mapping.md §3: the bounding box of the level set, grown by one voxel.
#pragma once

#include "core/box.h"

namespace homotex {

struct SurfaceBoxInfo {
    Box box;   // grown by one voxel on every side
    Box surface;   // the level set's own bounds (before growing), clipped to the grid
    long crossing_edges = 0;   // grid edges where the sampled field crosses iso
};

// Finds the grid edges where the field (sampled at the voxels, docs/mapping.md §1) crosses iso, takes
// those nearest each side of the grid, projects them onto the level set and pushes each outwards
// along the surface until the surface's extreme in that direction is reached. Throws InputError
// naming `source` when no edge crosses iso (the surface is empty).
SurfaceBoxInfo surface_box(const LevelSet& ls, const std::string& source);

}   // namespace homotex
