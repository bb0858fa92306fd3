// The OpenVDB module's interface: .vdb files are read by libhomotex_vdb.so through Debian's
// libopenvdb, loaded by core/vdb.cpp with core/module.h the first time a .vdb is read. Linked into
// homotex, OpenVDB and its libraries cost every command 48 ms of start-up (docs/measurements.md,
// 2026-12-22, session 21).
//
// As with DICOM, the module knows the file and nothing of homotex's volumes: it picks the grid,
// works out its geometry and densifies its values into the buffer core/vdb.cpp allocates after
// its checks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace homotex {

// The dense block read from a grid: its active voxels' bounding box (one voxel of background
// added around it), in the grid's world frame: sample (i, j, k) at origin + i * spacing[0] *
// axis(0) + ..., the axes unit columns of `axes` (column-major: axes[3 * a + r]).
struct VdbGeometry {
    std::int64_t dims[3] = {0, 0, 0};
    double spacing[3] = {1, 1, 1};
    double axes[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double origin[3] = {0, 0, 0};
    bool level_set = false;   // the grid's class: a signed distance, negative inside
    // For info and the report: "OpenVDB level set 'ball' (float, 1 of 2 grids)", and the transform.
    std::string format, orientation;
};

// Called once with the geometry, before anything is densified: checks the size, allocates
// dims[0] * dims[1] * dims[2] floats (x fastest) and returns them. May throw (an InputError: the
// module lets it pass, holding nothing).
using VdbAllocate = std::function<float*(const VdbGeometry&)>;

// What the module exports under the C name "homotex_vdb_api". read returns false with *error set
// (ready to follow "PATH: "). `grid`: the grid's name, or empty for the file's only scalar grid.
struct VdbModule {
    std::size_t abi;
    bool (*read)(const char* path, const char* grid, const VdbAllocate* allocate, std::string* error);
};

constexpr std::size_t vdb_module_abi = (sizeof(VdbGeometry) * 1000 + sizeof(std::string)) * 1000 + sizeof(VdbAllocate);

}   // namespace homotex
