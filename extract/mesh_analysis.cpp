#include "extract/mesh_analysis.h"

#include "core/error.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <vector>

namespace homotex {

namespace {
struct HalfEdge {
    std::uint32_t a, b;   // a < b
    std::uint32_t tri;
    bool forward;   // the triangle traverses a -> b
    bool operator<(const HalfEdge& o) const { return a != o.a ? a < o.a : b != o.b ? b < o.b : tri < o.tri; }
};

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;

int count_self_intersections(const Mesh& m)
{
    SurfaceMesh sm;
    std::vector<SurfaceMesh::Vertex_index> vs;
    vs.reserve(m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i)
        vs.push_back(sm.add_vertex(Kernel::Point_3(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2])));
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const auto f = sm.add_face(vs[m.indices[3 * t]], vs[m.indices[3 * t + 1]], vs[m.indices[3 * t + 2]]);
        if (f == SurfaceMesh::null_face()) return -1;
    }
    std::vector<std::pair<SurfaceMesh::Face_index, SurfaceMesh::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(sm, std::back_inserter(pairs));
    return int(pairs.size());
}
}   // namespace

MeshAnalysis analyze_mesh(const Mesh& m, bool check_self_intersections)
{
    MeshAnalysis r;
    r.vertices = m.vertex_count();
    r.triangles = m.triangle_count();
    const std::size_t F = r.triangles;
    std::vector<HalfEdge> he;
    he.reserve(3 * F);
    std::vector<std::uint8_t> used(r.vertices, 0);
    auto P = [&](std::uint32_t i) { return mesh_vertex(m, i); };
    for (std::uint32_t t = 0; t < F; ++t) {
        const std::uint32_t* v = &m.indices[3 * std::size_t(t)];
        for (int k = 0; k < 3; ++k) {
            HOMOTEX_CHECK(v[k] < r.vertices, "triangle " + std::to_string(t) + " uses vertex " + std::to_string(v[k]) + " of " + std::to_string(r.vertices));
            used[v[k]] = 1;
        }
        const Eigen::Vector3d a = P(v[0]), b = P(v[1]), c = P(v[2]);
        const Eigen::Vector3d n = (b - a).cross(c - a);
        r.area += 0.5 * n.norm();
        r.volume += a.dot(b.cross(c)) / 6.0;
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2] || n.norm() == 0) ++r.degenerate_triangles;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t x = v[k], y = v[(k + 1) % 3];
            if (x == y) continue;
            he.push_back({std::min(x, y), std::max(x, y), t, x < y});
        }
    }
    for (std::uint8_t u : used) r.unused_vertices += !u;
    std::sort(he.begin(), he.end());

    UnionFind tri_sets(F);
    auto same_edge = [&](std::size_t x, std::size_t y) { return he[x].a == he[y].a && he[x].b == he[y].b; };
    for (std::size_t start = 0, k = 1; start < he.size(); ++k) {
        if (k < he.size() && same_edge(k, start)) {
            tri_sets.unite(he[start].tri, he[k].tri);
            continue;
        }
        const std::size_t n = k - start;   // triangles on this edge
        ++r.edges;
        if (n == 1)
            ++r.boundary_edges;
        else if (n > 2)
            ++r.nonmanifold_edges;
        else if (he[start].forward == he[start + 1].forward)
            ++r.misoriented_edges;
        start = k;
    }
    std::vector<std::uint8_t> root(F, 0);
    for (std::uint32_t t = 0; t < F; ++t) root[tri_sets.find(t)] = 1;
    for (std::uint8_t x : root) r.components += x;

    // Vertex manifoldness: around each vertex, its triangles must form one fan (joined through
    // edges that contain the vertex). Count fans with a union-find over (vertex, triangle) pairs.
    {
        std::vector<std::pair<std::uint32_t, std::uint32_t>> vt;   // (vertex, triangle)
        vt.reserve(3 * F);
        for (std::uint32_t t = 0; t < F; ++t)
            for (int k = 0; k < 3; ++k) vt.emplace_back(m.indices[3 * std::size_t(t) + k], t);
        std::sort(vt.begin(), vt.end());
        vt.erase(std::unique(vt.begin(), vt.end()), vt.end());
        UnionFind fans(vt.size());
        auto slot = [&](std::uint32_t v, std::uint32_t t) { return std::uint32_t(std::lower_bound(vt.begin(), vt.end(), std::make_pair(v, t)) - vt.begin()); };
        for (std::size_t start = 0, k = 1; start < he.size(); ++k) {
            if (k < he.size() && same_edge(k, start)) {
                fans.unite(slot(he[start].a, he[start].tri), slot(he[k].a, he[k].tri));
                fans.unite(slot(he[start].b, he[start].tri), slot(he[k].b, he[k].tri));
                continue;
            }
            start = k;
        }
        std::vector<std::uint32_t> fans_at(r.vertices, 0);
        for (std::size_t i = 0; i < vt.size(); ++i)
            if (fans.find(std::uint32_t(i)) == i) ++fans_at[vt[i].first];
        for (std::uint32_t c : fans_at) r.nonmanifold_vertices += c > 1;
    }

    const long V = long(r.vertices - r.unused_vertices);
    r.euler = V - long(r.edges) + long(F);
    if (r.closed_manifold()) r.genus = (2 * long(r.components) - r.euler) / 2;
    if (check_self_intersections && r.nonmanifold_edges == 0 && r.nonmanifold_vertices == 0 && r.misoriented_edges == 0)
        r.self_intersections = count_self_intersections(m);
    return r;
}

std::string describe(const MeshAnalysis& a)
{
    std::ostringstream s;
    s << "vertices " << a.vertices << ", triangles " << a.triangles << ", components " << a.components << "\n";
    s << "boundary edges " << a.boundary_edges << ", non-manifold edges " << a.nonmanifold_edges << ", non-manifold vertices " << a.nonmanifold_vertices
      << ", misoriented edges " << a.misoriented_edges << ", degenerate triangles " << a.degenerate_triangles << "\n";
    s << "Euler characteristic " << a.euler << ", genus ";
    if (a.genus >= 0)
        s << a.genus;
    else
        s << "n/a (not closed and manifold)";
    s << ", self-intersections ";
    if (a.self_intersections >= 0)
        s << a.self_intersections;
    else
        s << "not checked";
    s << "\narea " << a.area << ", enclosed volume " << a.volume;
    return s.str();
}

}   // namespace homotex
