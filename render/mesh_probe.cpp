#include "render/mesh_probe.h"

#include "core/error.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

namespace homotex {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
// Each primitive is a triangle with its (part, triangle) id.
struct Item {
    Triangle tri;
    std::size_t part, index;
};
using Iterator = std::vector<Item>::const_iterator;
struct Primitive {
    using Id = Iterator;
    using Point = K::Point_3;
    using Datum = K::Triangle_3;
    Primitive() = default;
    explicit Primitive(Iterator it) : it_(it) {}
    const Datum& datum() const { return it_->tri; }
    Id id() const { return it_; }
    Point reference_point() const { return it_->tri.vertex(0); }
    Iterator it_;
};
using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

Point point(const Mesh& m, std::uint32_t v) { return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]}; }
}   // namespace

struct MeshProbe::Tree {
    std::vector<Item> items;
    homotex::Tree tree;
};

MeshProbe::MeshProbe(const std::vector<Mesh>& parts) : parts_(parts), tree_(std::make_unique<Tree>())
{
    for (std::size_t p = 0; p < parts.size(); ++p) {
        const Mesh& m = parts[p];
        for (std::size_t t = 0; t < m.triangle_count(); ++t) {
            const Triangle tri(point(m, m.indices[3 * t]), point(m, m.indices[3 * t + 1]), point(m, m.indices[3 * t + 2]));
            if (tri.is_degenerate()) continue;
            tree_->items.push_back({tri, p, t});
        }
    }
    HOMOTEX_CHECK(!tree_->items.empty(), "a probe needs triangles");
    tree_->tree.insert(tree_->items.cbegin(), tree_->items.cend());
    tree_->tree.build();
    tree_->tree.accelerate_distance_queries();
}

MeshProbe::~MeshProbe() = default;

MeshPoint MeshProbe::nearest(const Vec3& p) const
{
    const auto [q, it] = tree_->tree.closest_point_and_primitive(Point(p.x(), p.y(), p.z()));
    MeshPoint r;
    r.part = it->part, r.triangle = it->index;
    r.point = Vec3(q.x(), q.y(), q.z());
    r.distance = (r.point - p).norm();
    // Barycentric coordinates of q in the triangle (it lies in its plane).
    const Triangle& t = it->tri;
    const Vec3 a(t[0].x(), t[0].y(), t[0].z()), b(t[1].x(), t[1].y(), t[1].z()), c(t[2].x(), t[2].y(), t[2].z());
    const Vec3 e0 = b - a, e1 = c - a, d = r.point - a;
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = d.dot(e0), d21 = d.dot(e1);
    const double den = d00 * d11 - d01 * d01;
    const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
    r.bary = Vec3(1 - v - w, v, w);
    return r;
}

Vec2 MeshProbe::uv(const MeshPoint& m) const
{
    const Mesh& mesh = parts_[m.part];
    HOMOTEX_CHECK(mesh.uvs.size() == 2 * mesh.vertex_count(), "part without uvs");
    Vec2 r = Vec2::Zero();
    for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = mesh.indices[3 * m.triangle + std::size_t(k)];
        r += m.bary[k] * Vec2(mesh.uvs[2 * v], mesh.uvs[2 * v + 1]);
    }
    return r;
}

}   // namespace homotex
