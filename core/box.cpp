// docs/mapping.md §3 (exit wall, hit, wall coordinates) and §4 (Jacobian of the hit, R and S with the
// clamp); paper §3 Eq. 7-11 and its epsilon clamp where "the derivative of Hit is zero".
#include "core/box.h"

#include "core/error.h"
#include "core/mapping_kernel.h"

#include <cmath>
#include <sstream>

namespace homotex {

std::string wall_name(const WallHit& h) { return std::string(h.sign > 0 ? "+" : "-") + "xyz"[h.axis]; }

WallHit wall_hit(const Box& box, const Vec3& P, const Vec3& N)
{
    if (!box.contains(P, 1e-9 * box.size().maxCoeff())) {
        std::ostringstream s;
        s << "point (" << P.transpose() << ") outside the box (" << box.lo.transpose() << ") - (" << box.hi.transpose() << ")";
        HOMOTEX_CHECK(false, s.str());
    }
    const double lo[3] = {box.lo.x(), box.lo.y(), box.lo.z()}, hi[3] = {box.hi.x(), box.hi.y(), box.hi.z()};
    const double p[3] = {P.x(), P.y(), P.z()}, n[3] = {N.x(), N.y(), N.z()};
    kernel::WallOut<double> o;
    kernel::wall(lo, hi, p, n, o);
    HOMOTEX_CHECK(std::isfinite(o.best), "zero normal");
    WallHit h;
    h.axis = int(o.axis);
    h.sign = int(o.sign);
    h.lambda = o.lambda;
    h.a = h.axis == 0 ? 1 : 0;
    h.b = h.axis == 2 ? 1 : 2;
    h.hit = Vec3(o.hit[0], o.hit[1], o.hit[2]);
    h.w = Vec2(o.w[0], o.w[1]);
    return h;
}

void orthonormal_tangents(const SurfaceFrame& fr, Vec3& T1, Vec3& T2, Vec3& D1, Vec3& D2)
{
    // Orthonormalise the tangent pair (Gram-Schmidt), carrying dN along linearly; a volume's
    // frame comes orthonormal (tangent_basis) and is used as it is.
    T1 = fr.T1, T2 = fr.T2, D1 = fr.dN1, D2 = fr.dN2;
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
}

WallRatios wall_ratios(const Box& box, const WallHit& h, const SurfaceFrame& fr, double density, double eps)
{
    Vec3 T1, T2, D1, D2;
    orthonormal_tangents(fr, T1, T2, D1, D2);
    const double lo[3] = {box.lo.x(), box.lo.y(), box.lo.z()}, hi[3] = {box.hi.x(), box.hi.y(), box.hi.z()};
    kernel::WallOut<double> o;
    o.axis = h.axis;
    o.sign = h.sign;
    o.lambda = h.lambda;
    const double N[3] = {fr.N.x(), fr.N.y(), fr.N.z()};
    const double t1[3] = {T1.x(), T1.y(), T1.z()}, t2[3] = {T2.x(), T2.y(), T2.z()};
    const double d1[3] = {D1.x(), D1.y(), D1.z()}, d2[3] = {D2.x(), D2.y(), D2.z()};
    kernel::RatiosOut<double> q;
    kernel::ratios(lo, hi, o, N, t1, t2, d1, d2, density, eps, q);
    WallRatios r;
    r.J << q.J[0][0], q.J[0][1], q.J[1][0], q.J[1][1];
    r.R = Vec2(q.R[0], q.R[1]);
    r.S = Vec2(q.S[0], q.S[1]);
    r.clamped = q.clamped;
    return r;
}

}   // namespace homotex
