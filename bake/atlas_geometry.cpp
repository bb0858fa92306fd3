#include "bake/atlas_geometry.h"

#include "bake/atlas.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace homotex::atlas_detail {

bool overlap(const V2* a, const V2* b, double tol)
{
    for (int pass = 0; pass < 2; ++pass) {
        const V2* p = pass ? b : a;
        const V2* q = pass ? a : b;
        for (int k = 0; k < 3; ++k) {
            const V2 e = p[(k + 1) % 3] - p[k];
            const V2 n(e.y(), -e.x());   // outward for a counter-clockwise triangle
            const double len = n.norm();
            if (!(len > 0)) continue;
            const double off = n.dot(p[k]) / len;
            double qmin = std::numeric_limits<double>::max();
            for (int j = 0; j < 3; ++j) qmin = std::min(qmin, n.dot(q[j]) / len);
            if (qmin >= off - tol) return false;   // q lies beyond this edge of p
        }
    }
    return true;
}

bool separated(const V2* a, const V2* b, double d)
{
    const double d2 = d * d;
    // Boxes apart by more than d (with room for rounding): the triangles are, too.
    double gap2 = 0;
    for (int k = 0; k < 2; ++k) {
        const double alo = std::min({a[0][k], a[1][k], a[2][k]}), ahi = std::max({a[0][k], a[1][k], a[2][k]});
        const double blo = std::min({b[0][k], b[1][k], b[2][k]}), bhi = std::max({b[0][k], b[1][k], b[2][k]});
        const double gap = std::max({0.0, blo - ahi, alo - bhi});
        gap2 += gap * gap;
    }
    if (gap2 > d2 * (1 + 1e-9)) return true;
    double least = std::numeric_limits<double>::max();
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) {
            least = std::min({least, segment_distance2(a[i], b[k], b[(k + 1) % 3]), segment_distance2(b[i], a[k], a[(k + 1) % 3])});
            if (least < d2 * (1 - 1e-9)) return false;   // (the margin: the root of a square just below d2 may round to d)
        }
    return std::sqrt(least) >= d;
}

PlaneMap plane_map(const V3* P, const V2* Q)
{
    Eigen::Matrix2d E;
    E.col(0) = Q[1] - Q[0];
    E.col(1) = Q[2] - Q[0];
    Eigen::Matrix<double, 3, 2> F;
    F.col(0) = P[1] - P[0];
    F.col(1) = P[2] - P[0];
    PlaneMap pm;
    pm.o = P[0];
    pm.A = F * E.inverse();
    pm.n = F.col(0).cross(F.col(1)).normalized();
    return pm;
}

bool even_edges(const V3* P, const V2* q, double s, double stretch)
{
    for (int k = 0; k < 3; ++k) {
        const double l3 = (P[(k + 1) % 3] - P[k]).norm() * s, l2 = (q[(k + 1) % 3] - q[k]).norm();
        if (std::abs(l2 - l3) > stretch * std::max(l3, 0.5)) return false;
    }
    return true;
}

bool share_corner(const Mesh& m, std::size_t t, std::size_t u)
{
    for (std::size_t i = 0; i < 3; ++i)
        for (std::size_t j = 0; j < 3; ++j)
            if (m.indices[3 * t + i] == m.indices[3 * u + j]) return true;
    return false;
}

}   // namespace homotex::atlas_detail
