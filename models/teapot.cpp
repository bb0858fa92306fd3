#include "models/teapot.h"

#include "core/error.h"
#include "extract/mesh_analysis.h"
#include "extract/patch_joins.h"
#include "extract/tessellate.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

namespace homotex::models {

extern const char* const teapot_bpt;   // teapot_data.cpp, generated from teapot.bpt

std::vector<BezierPatch> utah_teapot()
{
    std::istringstream in(teapot_bpt);
    return parse_bpt(in, "models/teapot.bpt");
}

namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

// Triangles near one another, with what a far point sees of them: their area vector (sum of
// n dA, outward) at their area-weighted centroid, within `radius` of it.
struct Cluster {
    std::vector<std::uint32_t> triangles;
    Vec3 centroid = Vec3::Zero(), area = Vec3::Zero();
    double radius = 0;
    std::vector<std::size_t> children;   // finer clusters (a patch's blocks), or none
};

// Solid angle of triangle (a, b, c) seen from the origin, signed positive where the origin is on
// the side its counter-clockwise normal points away from (van Oosterom and Strackee 1983).
double solid_angle(const Vec3& a, const Vec3& b, const Vec3& c)
{
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    return 2 * std::atan2(num, den);
}

}   // namespace

Volume patch_distance_volume(std::vector<BezierPatch> patches, int n, DistanceVolumeStats* stats)
{
    HOMOTEX_CHECK(n >= 16 && !patches.empty(), "patch_distance_volume needs 16 samples and a patch");
    const Box cb = control_box(patches);
    const PatchTopology topo = orient_patches(patches, 1e-7 * cb.size().norm());

    constexpr int margin = 4;   // voxels on every side
    // Cubic voxels over the bounds of the tessellation (the control points' box can be larger),
    // tessellated again within a tenth of that voxel.
    TessellateOptions to;
    to.max_error = cb.size().maxCoeff() / (n - 1 - 2 * margin) / 10;
    const double h = mesh_bounds(tessellate(patches, topo, to, "patches").mesh).size().maxCoeff() / (n - 1 - 2 * margin);
    to.max_error = h / 10;
    const PatchMesh pm = tessellate(patches, topo, to, "patches");
    const Mesh& m = pm.mesh;
    const Box sb = mesh_bounds(m);
    const Vec3 &slo = sb.lo, &shi = sb.hi;
    Volume vol;
    vol.spacing = Vec3::Constant(h);
    vol.origin = slo - Vec3::Constant(margin * h);
    vol.units = "unknown";
    int dims[3];
    for (int k = 0; k < 3; ++k) dims[k] = int(std::ceil((shi[k] - slo[k]) / h - 1e-9)) + 1 + 2 * margin;
    vol.nx = dims[0], vol.ny = dims[1], vol.nz = dims[2];
    vol.data.assign(vol.size(), 0.f);

    // Distance: CGAL's AABB tree over the tessellation.
    auto corner = [&](std::uint32_t t, int k) {
        const std::uint32_t v = m.indices[3 * std::size_t(t) + std::size_t(k)];
        return Vec3(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    };
    std::vector<Triangle> tris;
    tris.reserve(m.triangle_count());
    for (std::uint32_t t = 0; t < m.triangle_count(); ++t) {
        const Vec3 a = corner(t, 0), b = corner(t, 1), c = corner(t, 2);
        tris.emplace_back(K::Point_3(a.x(), a.y(), a.z()), K::Point_3(b.x(), b.y(), b.z()), K::Point_3(c.x(), c.y(), c.z()));
    }
    Tree tree(tris.cbegin(), tris.cend());
    tree.accelerate_distance_queries();

    // Clusters for the winding number: a patch, and blocks of 4 x 4 grid cells in it.
    std::vector<Cluster> clusters;
    std::vector<std::size_t> roots;
    {
        std::map<std::array<std::uint32_t, 3>, std::vector<std::uint32_t>> blocks;
        for (std::uint32_t t = 0; t < m.triangle_count(); ++t) {
            const float* q = &pm.params[6 * std::size_t(t)];
            const std::uint32_t p = pm.patch[t];
            const double u = (q[0] + q[2] + q[4]) / 3, v = (q[1] + q[3] + q[5]) / 3;
            const auto bi = std::uint32_t(u * pm.segments[p][0] / 4), bj = std::uint32_t(v * pm.segments[p][1] / 4);
            blocks[{p, bi, bj}].push_back(t);
        }
        auto finish = [&](Cluster& c) {
            double total = 0;
            for (std::uint32_t t : c.triangles) {
                const Vec3 a = corner(t, 0), b = corner(t, 1), d = corner(t, 2);
                const Vec3 n2 = (b - a).cross(d - a);
                c.area += 0.5 * n2;
                c.centroid += 0.5 * n2.norm() * (a + b + d) / 3;
                total += 0.5 * n2.norm();
            }
            c.centroid = total > 0 ? Vec3(c.centroid / total) : corner(c.triangles[0], 0);
            for (std::uint32_t t : c.triangles)
                for (int k = 0; k < 3; ++k) c.radius = std::max(c.radius, (corner(t, k) - c.centroid).norm());
        };
        std::uint32_t current = UINT32_MAX;
        for (auto& [key, list] : blocks) {
            if (key[0] != current) {
                current = key[0];
                roots.push_back(clusters.size());
                clusters.emplace_back();
            }
            Cluster b;
            b.triangles = list;
            finish(b);
            Cluster& root = clusters[roots.back()];
            root.triangles.insert(root.triangles.end(), list.begin(), list.end());
            root.children.push_back(clusters.size());   // where b goes
            clusters.push_back(std::move(b));
        }
        for (std::size_t r : roots) finish(clusters[r]);
    }
    // A cluster counts as a dipole beyond 3 of its radii.
    auto winding = [&](const Vec3& x) {
        double w = 0;
        auto dipole = [&](const Cluster& c) {
            const Vec3 d = c.centroid - x;
            const double l = d.norm();
            return c.area.dot(d) / (l * l * l);
        };
        auto exact = [&](const Cluster& c) {
            double s = 0;
            for (std::uint32_t t : c.triangles) s += solid_angle(corner(t, 0) - x, corner(t, 1) - x, corner(t, 2) - x);
            return s;
        };
        for (std::size_t r : roots) {
            const Cluster& c = clusters[r];
            if ((c.centroid - x).norm() > 3 * c.radius) {
                w += dipole(c);
                continue;
            }
            for (std::size_t b : c.children) {
                const Cluster& cb = clusters[b];
                w += (cb.centroid - x).norm() > 3 * cb.radius ? dipole(cb) : exact(cb);
            }
        }
        return w / (4 * std::numbers::pi);
    };

    std::vector<long> inside(std::size_t(vol.nz), 0), ambiguous(std::size_t(vol.nz), 0);
    tbb::parallel_for(0, vol.nz, [&](int k) {
        for (int j = 0; j < vol.ny; ++j)
            for (int i = 0; i < vol.nx; ++i) {
                const Vec3 x = vol.position(i, j, k);
                const double d = std::sqrt(tree.squared_distance(K::Point_3(x.x(), x.y(), x.z())));
                const double w = winding(x);
                if (w >= 0.5) ++inside[std::size_t(k)];
                if (w >= 0.25 && w <= 0.75) ++ambiguous[std::size_t(k)];
                vol.data[vol.index(i, j, k)] = float(w >= 0.5 ? d : -d);
            }
    });
    if (stats) {
        stats->triangles = m.triangle_count();
        stats->chordal_error = pm.max_error;
        stats->spacing = h;
        for (int k = 0; k < vol.nz; ++k) stats->inside += inside[std::size_t(k)], stats->ambiguous += ambiguous[std::size_t(k)];
    }
    return vol;
}

}   // namespace homotex::models
