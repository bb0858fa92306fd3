// MATH.md §2: the normal, the shape operator, and projection onto the level set.
#include "core/frame.h"

#include "core/error.h"

#include <cmath>

namespace homotex {

namespace {
// One Newton step of MATH.md §2 from the sample s at P. The tests are written without square
// roots and with one division (|r| < tol |g| h as r^2 < (tol h)^2 |g|^2; the step's length
// against h squared): this loop is most of a texel's time, and each square root or division
// would wait for the one before.
enum class Newton { converged, failed, moved };

struct NewtonLimits {
    double h, tol_h2, h2, max_dist2;
    NewtonLimits(double spacing, const ProjectOptions& opt)
        : h(spacing), tol_h2(opt.tolerance * opt.tolerance * spacing * spacing), h2(spacing * spacing)
    {
        const double m = opt.max_distance > 0 ? opt.max_distance : 4.0 * spacing;
        max_dist2 = m * m;
    }
};

inline Newton newton_step(const FieldSample& s, double iso, const NewtonLimits& lim, const Vec3& start, Vec3& P)
{
    const double g2 = s.grad.squaredNorm();
    if (!(g2 > 0) || !std::isfinite(g2)) return Newton::failed;
    const double r = s.value - iso;
    if (r * r < lim.tol_h2 * g2) return Newton::converged;
    const double k = -r / g2;
    Vec3 delta = k * s.grad;
    // Newton can overshoot where the gradient is small; never step more than a voxel.
    const double len2 = k * k * g2;
    if (len2 > lim.h2) delta *= lim.h / std::sqrt(len2);
    P += delta;
    return (P - start).squaredNorm() > lim.max_dist2 ? Newton::failed : Newton::moved;
}
}  // namespace

std::optional<Vec3> project_to_level(const Field& f, double iso, const Vec3& P0, const ProjectOptions& opt)
{
    const NewtonLimits lim(f.min_spacing(), opt);
    Vec3 P = P0;
    for (int step = 0; step <= opt.max_steps; ++step) {
        const Vec3 at = P;
        const Newton n = newton_step(f.value_gradient(P), iso, lim, P0, P);
        if (n == Newton::converged) return at;
        if (n == Newton::failed || step == opt.max_steps) return std::nullopt;
    }
    return std::nullopt;
}

namespace {
// T1 for the normal along v (any length, not zero): e - N (N . e) normalised, e the axis least
// aligned with v (the first of equals), written as (|v|^2 e - v_e v) / sqrt(|v|^2 (|v|^2 - v_e^2)),
// so it needs neither N nor |v| first, and in registers (writing one component of a vector in
// memory and reading it back stalls).
inline Vec3 first_tangent(const Vec3& v)
{
    const double ax = std::abs(v.x()), ay = std::abs(v.y()), az = std::abs(v.z());
    const int least = ay < ax ? (az < ay ? 2 : 1) : (az < ax ? 2 : 0);
    const double vl = v[least], v2 = v.squaredNorm();
    const Vec3 t(least == 0 ? v2 - vl * v.x() : -vl * v.x(), least == 1 ? v2 - vl * v.y() : -vl * v.y(), least == 2 ? v2 - vl * v.z() : -vl * v.z());
    return t * (1.0 / std::sqrt(v2 * (v2 - vl * vl)));
}
}  // namespace

void tangent_basis(const Vec3& N, Vec3& T1, Vec3& T2)
{
    T1 = first_tangent(N);
    T2 = N.cross(T1);
}

SurfaceFrame frame_from_sample(const Vec3& P, const FieldSample& s, Inside inside)
{
    const double g = s.grad.norm();
    HOMOTEX_CHECK(g > 0, "zero gradient at a surface point");
    const double sign = inside == Inside::greater ? 1.0 : -1.0;
    const double k = -sign / g;
    SurfaceFrame fr;
    fr.P = P;
    fr.N = k * s.grad;
    // (I - N N^T) H as H - N (N^T H): 18 products instead of a 3x3 by 3x3.
    const Eigen::RowVector3d NtH = fr.N.transpose() * s.hess;
    fr.W = k * (s.hess - fr.N * NtH);
    fr.T1 = first_tangent(s.grad);   // tangent_basis(N), not waiting for N
    fr.T2 = fr.N.cross(fr.T1);
    fr.orthonormal = true;
    fr.dN1 = fr.W * fr.T1;
    fr.dN2 = fr.W * fr.T2;
    return fr;
}

SurfaceFrame frame_from_tangents(const Vec3& P, const Vec3& Su, const Vec3& Sv, const Vec3& Nu, const Vec3& Nv)
{
    SurfaceFrame fr;
    fr.P = P;
    const Vec3 n = Su.cross(Sv);
    HOMOTEX_CHECK(n.norm() > 0, "degenerate tangents");
    fr.N = n.normalized();
    fr.T1 = Su;
    fr.T2 = Sv;
    fr.dN1 = Nu;
    fr.dN2 = Nv;
    // W on the tangent plane, from dN(Su) = Nu and dN(Sv) = Nv (zero along N).
    Eigen::Matrix<double, 3, 2> T, D;
    T << Su, Sv;
    D << Nu, Nv;
    const Eigen::Matrix<double, 2, 3> Tpinv = (T.transpose() * T).inverse() * T.transpose();
    fr.W = D * Tpinv;
    return fr;
}

std::optional<SurfaceFrame> LevelSet::frame_near(const Vec3& X, const ProjectOptions& opt) const
{
    // project_to_level's Newton steps, with the gradient alone for the first step and the full
    // sample afterwards, so the sample that shows convergence also gives the frame.
    const NewtonLimits lim(field.min_spacing(), opt);
    Vec3 P = X;
    for (int step = 0; step <= opt.max_steps; ++step) {
        FieldSample s = step == 0 ? field.value_gradient(P) : field.sample(P);
        const Vec3 at = P;
        const Newton n = newton_step(s, iso, lim, X, P);
        if (n == Newton::converged) {
            if (step == 0) s = field.sample(at);
            return frame_from_sample(at, s, inside);
        }
        if (n == Newton::failed || step == opt.max_steps) return std::nullopt;
    }
    return std::nullopt;
}

}  // namespace homotex
