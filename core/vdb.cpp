// OpenVDB through the module (core/vdb_module.h): the volume's checks and allocation on this side,
// OpenVDB's work on the other.
#include "core/error.h"
#include "core/module.h"
#include "core/vdb_module.h"
#include "core/volume_io.h"

#include <tbb/parallel_for.h>

namespace homotex {

namespace {

const VdbModule& vdb_module(const std::string& path)
{
    return module_table<VdbModule>(path, "libhomotex_vdb.so", "homotex_vdb_api", vdb_module_abi, "OpenVDB files need OpenVDB");
}

}   // namespace

namespace detail {

Volume read_vdb(const std::string& path, const ReadOptions& opt)
{
    const VdbModule& m = vdb_module(path);
    Volume v;
    const VdbAllocate allocate = [&](const VdbGeometry& g) {
        begin_volume(v, path, g.dims, Vec3(g.spacing[0], g.spacing[1], g.spacing[2]), opt);
        v.units = "unknown";   // (a VDB carries no units; bake's --units names them)
        v.axes = Eigen::Map<const Mat3>(g.axes);
        v.origin = v.axes.inverse() * Vec3(g.origin[0], g.origin[1], g.origin[2]);
        v.format = g.format;
        v.orientation = g.orientation;
        v.level_set = g.level_set;
        return v.data.data();
    };
    std::string error;
    if (!m.read(path.c_str(), opt.grid.c_str(), &allocate, &error)) throw InputError(path, error);
    // A level set is negative inside; homotex's object is where the values are greater.
    if (v.level_set)
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, v.data.size()), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) v.data[i] = 0.0f - v.data[i];
        });
    return v;
}

}   // namespace detail

}   // namespace homotex
