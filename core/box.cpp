// MATH.md §3 (exit wall, hit, wall coordinates) and §4 (Jacobian of the hit, R and S with the
// clamp); paper §3 Eq. 7-11 and its epsilon clamp where "the derivative of Hit is zero".
#include "core/box.h"

#include "core/error.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace homotex {

std::string wall_name(const WallHit& h)
{
    return std::string(h.sign > 0 ? "+" : "-") + "xyz"[h.axis];
}

WallHit wall_hit(const Box& box, const Vec3& P, const Vec3& N)
{
    if (!box.contains(P, 1e-9 * box.size().maxCoeff())) {
        std::ostringstream s;
        s << "point (" << P.transpose() << ") outside the box (" << box.lo.transpose() << ") - (" << box.hi.transpose() << ")";
        HOMOTEX_CHECK(false, s.str());
    }
    WallHit h;
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 3; ++j) {
        if (N[j] == 0) continue;
        const double lam = ((N[j] > 0 ? box.hi[j] : box.lo[j]) - P[j]) / N[j];
        if (lam < best) best = lam, h.axis = j, h.sign = N[j] > 0 ? 1 : -1;
    }
    HOMOTEX_CHECK(std::isfinite(best), "zero normal");
    h.lambda = std::max(0.0, best);
    h.a = h.axis == 0 ? 1 : 0;
    h.b = h.axis == 2 ? 1 : 2;
    h.hit = P + h.lambda * N;
    h.hit[h.axis] = h.sign > 0 ? box.hi[h.axis] : box.lo[h.axis];
    const Vec3 F = box.size();
    h.w = Vec2(std::clamp((h.hit[h.a] - box.lo[h.a]) / F[h.a], 0.0, 1.0),
               std::clamp((h.hit[h.b] - box.lo[h.b]) / F[h.b], 0.0, 1.0));
    return h;
}

WallRatios wall_ratios(const Box& box, const WallHit& h, const SurfaceFrame& fr, double density, double eps)
{
    // Orthonormalise the tangent pair (Gram-Schmidt), carrying dN along linearly; a volume's
    // frame comes orthonormal (tangent_basis) and is used as it is.
    Vec3 T1 = fr.T1, T2 = fr.T2, D1 = fr.dN1, D2 = fr.dN2;
    if (!fr.orthonormal) {
        const double n1 = T1.norm();
        HOMOTEX_CHECK(n1 > 0, "zero tangent");
        // (Multiplications by reciprocals: one division each instead of three or six.)
        const double i1 = 1.0 / n1;
        T1 *= i1;
        D1 *= i1;
        const double c = T1.dot(T2);
        T2 -= c * T1;
        D2 -= c * D1;
        const double n2 = T2.norm();
        HOMOTEX_CHECK(n2 > 1e-12 * n1, "parallel tangents");
        const double i2 = 1.0 / n2;
        T2 *= i2;
        D2 *= i2;
    }

    const int i = h.axis;
    const Vec3& N = fr.N;
    const double inv_Ni = 1.0 / N[i];
    auto dhit = [&](const Vec3& T, const Vec3& dN) {
        const double dlam = (-T[i] - h.lambda * dN[i]) * inv_Ni;
        return Vec3(T + dlam * N + h.lambda * dN);
    };
    const Vec3 H1 = dhit(T1, D1), H2 = dhit(T2, D2);
    WallRatios r;
    r.J << H1[h.a], H2[h.a], H1[h.b], H2[h.b];
    const double det = r.J.determinant();
    Eigen::Matrix2d adj;
    adj << r.J(1, 1), -r.J(0, 1), -r.J(1, 0), r.J(0, 0);
    const Vec3 F = box.size();
    for (int k = 0; k < 2; ++k) {
        const double na = adj.col(k).norm();   // |adj(J) e_k|
        const double den = std::max(std::abs(det), eps * na);
        if (std::abs(det) <= eps * na) r.clamped = true;
        const double Dlen = den > 0 ? na / den : 1.0 / eps;   // |D_k| = |J^-1 e_k| (orthonormal T)
        r.R[k] = den > 0 ? den / na : eps;                     // 1 / Dlen, not waiting for it
        r.S[k] = F[k == 0 ? h.a : h.b] * density * Dlen;
    }
    return r;
}

}  // namespace homotex
