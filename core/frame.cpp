// MATH.md §2: the normal, the shape operator, and projection onto the level set.
#include "core/frame.h"

#include "core/error.h"

#include <cmath>

namespace homotex {

std::optional<Vec3> project_to_level(const Field& f, double iso, const Vec3& P0, const ProjectOptions& opt)
{
    const double h = f.min_spacing();
    const double max_dist = opt.max_distance > 0 ? opt.max_distance : 4.0 * h;
    Vec3 P = P0;
    for (int step = 0; step <= opt.max_steps; ++step) {
        const FieldSample s = f.value_gradient(P);
        const double g2 = s.grad.squaredNorm();
        const double g = std::sqrt(g2);
        if (!(g > 0) || !std::isfinite(g)) return std::nullopt;
        const double r = s.value - iso;
        if (std::abs(r) < opt.tolerance * g * h) return P;
        if (step == opt.max_steps) break;
        Vec3 delta = -r * s.grad / g2;
        // Newton can overshoot where the gradient is small; never step more than a voxel.
        const double len = delta.norm();
        if (len > h) delta *= h / len;
        P += delta;
        if ((P - P0).norm() > max_dist) return std::nullopt;
    }
    return std::nullopt;
}

void tangent_basis(const Vec3& N, Vec3& T1, Vec3& T2)
{
    int least = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(N[a]) < std::abs(N[least])) least = a;
    const Vec3 e = Vec3::Unit(least);
    T1 = (e - N * N.dot(e)).normalized();
    T2 = N.cross(T1);
}

SurfaceFrame frame_from_sample(const Vec3& P, const FieldSample& s, Inside inside)
{
    const double g = s.grad.norm();
    HOMOTEX_CHECK(g > 0, "zero gradient at a surface point");
    const double sign = inside == Inside::greater ? 1.0 : -1.0;
    SurfaceFrame fr;
    fr.P = P;
    fr.N = outward_normal(s.grad, inside);
    const Mat3 Pt = Mat3::Identity() - fr.N * fr.N.transpose();
    fr.W = -sign * Pt * s.hess / g;
    tangent_basis(fr.N, fr.T1, fr.T2);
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
    const double h = field.min_spacing();
    const double max_dist = opt.max_distance > 0 ? opt.max_distance : 4.0 * h;
    Vec3 P = X;
    for (int step = 0; step <= opt.max_steps; ++step) {
        FieldSample s = step == 0 ? field.value_gradient(P) : field.sample(P);
        const double g2 = s.grad.squaredNorm();
        const double g = std::sqrt(g2);
        if (!(g > 0) || !std::isfinite(g)) return std::nullopt;
        const double r = s.value - iso;
        if (std::abs(r) < opt.tolerance * g * h) {
            if (step == 0) s = field.sample(P);
            return frame_from_sample(P, s, inside);
        }
        if (step == opt.max_steps) break;
        Vec3 delta = -r * s.grad / g2;
        const double len = delta.norm();
        if (len > h) delta *= h / len;
        P += delta;
        if ((P - X).norm() > max_dist) return std::nullopt;
    }
    return std::nullopt;
}

}  // namespace homotex
