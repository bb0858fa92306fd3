#include "core/mesh_util.h"

namespace homotex {

Box mesh_bounds(const Mesh& m)
{
    Box b{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const Vec3 p = mesh_vertex(m, std::uint32_t(v));
        b.lo = b.lo.cwiseMin(p), b.hi = b.hi.cwiseMax(p);
    }
    return b;
}

}   // namespace homotex
