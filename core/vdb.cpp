// OpenVDB through the module (core/vdb_module.h): the volume's checks and allocation on this side,
// OpenVDB's work on the other.
#include "core/error.h"
#include "core/huge_pages.h"
#include "core/module.h"
#include "core/vdb_module.h"
#include "core/volume_io.h"

#include <mutex>

#include <tbb/parallel_for.h>

namespace homotex {

namespace {

const VdbModule& vdb_module(const std::string& path)
{
    static std::once_flag once;
    static const VdbModule* module = nullptr;
    static std::string why;
    std::call_once(once, [] { module = static_cast<const VdbModule*>(load_module("libhomotex_vdb.so", "homotex_vdb_api", vdb_module_abi, &why)); });
    if (!module) throw InputError(path, "OpenVDB files need OpenVDB, whose module did not load: " + why);
    return *module;
}

}   // namespace

namespace detail {

Volume read_vdb(const std::string& path, const ReadOptions& opt)
{
    const VdbModule& m = vdb_module(path);
    Volume v;
    const VdbAllocate allocate = [&](const VdbGeometry& g) {
        const Vec3 spacing(g.spacing[0], g.spacing[1], g.spacing[2]);
        check_header(path, g.dims, spacing, opt);
        chosen_frame(path, 1, opt);
        v.nx = int(g.dims[0]), v.ny = int(g.dims[1]), v.nz = int(g.dims[2]);
        v.spacing = spacing;
        v.units = "unknown";   // (a VDB carries no units; bake's --units names them)
        v.axes = Eigen::Map<const Mat3>(g.axes);
        v.origin = v.axes.inverse() * Vec3(g.origin[0], g.origin[1], g.origin[2]);
        v.format = g.format;
        v.orientation = g.orientation;
        v.level_set = g.level_set;
        reserve_huge(v.data, v.size());
        v.data.resize(v.size());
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
