#include "bake/chart_param.h"

#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace homotex {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = SurfaceMesh::Vertex_index;
namespace SMP = CGAL::Surface_mesh_parameterization;
}   // namespace

bool conformal_layout(const Mesh& m, const std::vector<std::uint32_t>& tris, double texel_size, double tolerance, std::vector<Eigen::Vector2d>& uv)
{
    if (tris.empty()) return false;
    SurfaceMesh sm;
    std::unordered_map<std::uint32_t, VertexIndex> local;
    std::vector<VertexIndex> corner(3 * tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * std::size_t(tris[i]) + std::size_t(k)];
            auto [it, fresh] = local.try_emplace(v);
            if (fresh) it->second = sm.add_vertex(Kernel::Point_3(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]));
            corner[3 * i + std::size_t(k)] = it->second;
        }
    for (std::size_t i = 0; i < tris.size(); ++i)
        if (sm.add_face(corner[3 * i], corner[3 * i + 1], corner[3 * i + 2]) == SurfaceMesh::null_face()) return false;
    const auto border = CGAL::Polygon_mesh_processing::longest_border(sm).first;
    if (border == SurfaceMesh::null_halfedge()) return false;
    auto uvmap = sm.add_property_map<VertexIndex, Kernel::Point_2>("v:uv").first;
    if (SMP::parameterize(sm, SMP::LSCM_parameterizer_3<SurfaceMesh>(), border, uvmap) != SMP::OK) return false;

    // Scale: where the most triangles keep their size to within `tolerance` (a window over the
    // sorted log scales of the triangles, area in space over area in the plane).
    std::vector<double> scale;
    scale.reserve(tris.size());
    double orientation = 0;
    for (std::size_t i = 0; i < tris.size(); ++i) {
        const Kernel::Point_2 a = uvmap[corner[3 * i]], b = uvmap[corner[3 * i + 1]], c = uvmap[corner[3 * i + 2]];
        const double plane = 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
        const Kernel::Point_3 &p = sm.point(corner[3 * i]), &q = sm.point(corner[3 * i + 1]), &r = sm.point(corner[3 * i + 2]);
        const double space = 0.5 * std::sqrt(CGAL::cross_product(q - p, r - p).squared_length());
        orientation += plane;
        if (plane != 0 && space > 0) scale.push_back(0.5 * std::log(space / std::abs(plane)));
    }
    if (scale.empty()) return false;
    std::sort(scale.begin(), scale.end());
    const double width = 2 * std::log1p(tolerance);
    std::size_t best = 0, best_n = 0;
    for (std::size_t i = 0, j = 0; i < scale.size(); ++i) {
        while (j < scale.size() && scale[j] <= scale[i] + width) ++j;
        if (j - i > best_n) {
            best_n = j - i;
            best = i;
        }
    }
    const double s = std::exp(scale[best] + 0.5 * width) / texel_size;
    const double flip = orientation < 0 ? -1 : 1;   // counter-clockwise in the plane
    for (std::size_t i = 0; i < tris.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            const Kernel::Point_2 p = uvmap[corner[3 * i + std::size_t(k)]];
            uv[3 * std::size_t(tris[i]) + std::size_t(k)] = Eigen::Vector2d(s * p.x(), flip * s * p.y());
        }
    return true;
}

}   // namespace homotex
