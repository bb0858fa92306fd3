// The OpenVDB module (core/vdb_module.h): the file's grids listed from their metadata, the chosen
// float or double grid read and densified over its active voxels' bounding box by OpenVDB's
// copyToDense, its linear transform turned into spacing, axes and origin. docs/cli.md, OpenVDB,
// says what is read and refused.
#include "core/vdb_module.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

namespace homotex {
namespace {

struct Failure {
    std::string problem;
};

std::string class_name(openvdb::GridClass c)
{
    switch (c) {
    case openvdb::GRID_LEVEL_SET: return "level set";
    case openvdb::GRID_FOG_VOLUME: return "fog volume";
    case openvdb::GRID_STAGGERED: return "staggered grid";
    default: return "grid";
    }
}

// "'density' (fog volume, float, 12345 active voxels)", as the error listing the grids says.
std::string describe(const openvdb::GridBase& g)
{
    std::ostringstream s;
    s << "'" << g.getName() << "' (" << class_name(g.getGridClass()) << ", " << g.valueType();
    if (const auto count = g.getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_VOXEL_COUNT)) s << ", " << count->value() << " active voxels";
    s << ")";
    return s.str();
}

bool scalar(const openvdb::GridBase& g) { return g.isType<openvdb::FloatGrid>() || g.isType<openvdb::DoubleGrid>(); }

template <class Grid>
void densify(const Grid& grid, const VdbGeometry& g, const VdbAllocate& allocate, const openvdb::CoordBBox& box)
{
    float* data = allocate(g);
    openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(box, data);
    openvdb::tools::copyToDense(grid, dense);   // (parallel over the tree's nodes; each voxel written once)
}

void read_vdb(const std::string& path, const std::string& wanted, const VdbAllocate& allocate)
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });

    // 1. The grids, from their metadata alone; the one asked for, or the only scalar one.
    openvdb::io::File file(path);
    file.open(false);   // (no delayed loading: the file is read now, while it is known to be there)
    const openvdb::GridPtrVecPtr grids = file.readAllGridMetadata();
    if (!grids || grids->empty()) throw Failure{"an OpenVDB file without grids"};
    std::string list;
    std::size_t scalars = 0;
    openvdb::GridBase::ConstPtr chosen;
    for (const openvdb::GridBase::Ptr& g : *grids) {
        list += (list.empty() ? "" : "; ") + describe(*g);
        if (scalar(*g)) ++scalars;
        if (wanted.empty() ? scalar(*g) : g->getName() == wanted) chosen = g;
    }
    if (!wanted.empty() && !chosen) throw Failure{"no grid '" + wanted + "' here; the grids are: " + list};
    if (wanted.empty() && scalars != 1)
        throw Failure{scalars == 0 ? "no float or double grid to read; the grids are: " + list
                                   : "holds " + std::to_string(scalars) + " float or double grids; choose one with --grid NAME: " + list};
    if (!scalar(*chosen))
        throw Failure{"grid " + describe(*chosen) + " holds " + chosen->valueType() +
                      " values: homotex reads float and double grids (a level set or a fog volume)"};

    // 2. The grid itself, and its geometry: the active voxels' bounding box with one voxel of
    //    background around it, under the grid's linear transform.
    const openvdb::GridBase::Ptr grid = file.readGrid(chosen->getName());
    const openvdb::math::Transform& t = grid->transform();
    if (!t.isLinear()) throw Failure{"grid '" + grid->getName() + "': its transform (" + t.mapType() + ") is not linear: homotex reads linear grids"};
    openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
    if (box.empty()) throw Failure{"grid '" + grid->getName() + "' has no active voxels"};
    box.expand(1);
    VdbGeometry g;
    const openvdb::Vec3d o = t.indexToWorld(openvdb::Vec3d(box.min().x(), box.min().y(), box.min().z()));
    for (int a = 0; a < 3; ++a) {
        g.dims[a] = std::int64_t(box.max()[a]) - std::int64_t(box.min()[a]) + 1;
        openvdb::Vec3d step(0, 0, 0);
        step[a] = 1;
        const openvdb::Vec3d d = t.indexToWorld(step) - t.indexToWorld(openvdb::Vec3d(0, 0, 0));
        g.spacing[a] = d.length();
        if (!(g.spacing[a] > 0) || !std::isfinite(g.spacing[a]))
            throw Failure{"grid '" + grid->getName() + "': its transform has a zero or invalid voxel size"};
        for (int r = 0; r < 3; ++r) g.axes[3 * a + r] = d[r] / g.spacing[a];
        g.origin[a] = o[a];
    }
    g.level_set = grid->getGridClass() == openvdb::GRID_LEVEL_SET;
    g.format = "OpenVDB " + class_name(grid->getGridClass()) + " '" + grid->getName() + "' (" + grid->valueType() + ", grid " +
        std::to_string(std::find(grids->begin(), grids->end(), chosen) - grids->begin() + 1) + " of " + std::to_string(grids->size()) + ")" +
        (g.level_set ? ", values negated: inside positive" : "");
    std::ostringstream orient;
    orient << "the grid's " << t.mapType() << " transform (voxel size " << g.spacing[0] << " x " << g.spacing[1] << " x " << g.spacing[2]
           << "); its world frame taken as the scanner's; the active voxels' bounding box and one voxel around it";
    g.orientation = orient.str();

    // 3. The values.
    if (const auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(grid))
        densify(*f, g, allocate, box);
    else
        densify(*openvdb::gridPtrCast<openvdb::DoubleGrid>(grid), g, allocate, box);
}

bool read_entry(const char* path, const char* grid, const VdbAllocate* allocate, std::string* error)
{
    try {
        read_vdb(path, grid ? grid : "", *allocate);
        return true;
    } catch (const Failure& e) {
        *error = e.problem;
    } catch (const openvdb::Exception& e) {
        // (OpenVDB's messages read "IoError: could not open file ..."; the part after the kind says what.)
        std::string what = e.what();
        if (const std::size_t at = what.find(": "); at != std::string::npos && at < 24) what = what.substr(at + 2);
        *error = "cannot read as OpenVDB: " + what;
    } catch (const std::bad_alloc&) {
        *error = "out of memory while reading the OpenVDB file";
    } catch (const std::ios_base::failure& e) {
        *error = std::string("cannot read as OpenVDB: ") + e.what();
    }
    return false;
}

const VdbModule api{vdb_module_abi, read_entry};

}   // namespace
}   // namespace homotex

extern "C" __attribute__((visibility("default"))) const homotex::VdbModule* homotex_vdb_api() { return &homotex::api; }
