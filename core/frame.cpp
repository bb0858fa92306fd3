// docs/mapping.md §2: the normal, the shape operator, and projection onto the level set.
#include "core/frame.h"

#include "core/error.h"
#include "core/mapping_kernel.h"

#include <cmath>
#include <string>

namespace homotex {

namespace {
// One Newton step of docs/mapping.md §2 from the sample s at P. The tests are written without square
// roots and with one division (|r| < tol |g| h as r^2 < (tol h)^2 |g|^2; the step's length
// against h squared): this loop is most of a texel's time, and each square root or division
// would wait for the one before.
enum class Newton { converged, failed, moved };

struct NewtonLimits {
    double h, tol_h2, h2, max_dist2;
    NewtonLimits() = default;   // (unset: the batch's array is filled before use, not zeroed first)
    NewtonLimits(double spacing, const ProjectOptions& opt) : h(spacing), tol_h2(opt.tolerance * opt.tolerance * spacing * spacing), h2(spacing * spacing)
    {
        const double m = opt.max_distance > 0 ? opt.max_distance : 4.0 * spacing;
        max_dist2 = m * m;
    }
};

inline Newton newton_step(double value, const Vec3& grad, double iso, const NewtonLimits& lim, const Vec3& start, Vec3& P)
{
    const double g2 = grad.squaredNorm();
    if (!(g2 > 0) || !std::isfinite(g2)) return Newton::failed;
    const double r = value - iso;
    if (r * r < lim.tol_h2 * g2) return Newton::converged;
    const double k = -r / g2;
    Vec3 delta = k * grad;
    // Newton can overshoot where the gradient is small; never step more than a voxel.
    const double len2 = k * k * g2;
    if (len2 > lim.h2) delta *= lim.h / std::sqrt(len2);
    P += delta;
    return (P - start).squaredNorm() > lim.max_dist2 ? Newton::failed : Newton::moved;
}
}   // namespace

std::optional<Vec3> project_to_level(const Field& f, double iso, const Vec3& P0, const ProjectOptions& opt)
{
    const ProjectOptions* po = &opt;
    std::optional<Vec3> P;
    project_to_level(f, iso, std::span(&P0, 1), std::span(&po, 1), std::span(&P, 1));
    return P;
}

void project_to_level(const Field& f, double iso, std::span<const Vec3> P0, std::span<const ProjectOptions* const> opt, std::span<std::optional<Vec3>> out)
{
    constexpr std::size_t most = project_batch_most;
    const std::size_t n = P0.size();
    HOMOTEX_CHECK(n <= most && opt.size() == n && out.size() == n, "project_to_level: " + std::to_string(n) + " points");
    // (Plain arrays, not FieldSamples: those would be zeroed first, Hessian and all.)
    NewtonLimits lim[most];
    Vec3 P[most], at[most], grad[most];
    double value[most];
    std::size_t active[most], live = 0;
    for (std::size_t l = 0; l < n; ++l) {
        lim[l] = NewtonLimits(f.min_spacing(), *opt[l]);
        P[l] = P0[l];
        out[l].reset();
        active[live++] = l;
    }
    // Step by step for all points still moving: first every point's field sample (independent of
    // each other: one batch, its evaluations interleaved), then every point's Newton step.
    for (int step = 0; live > 0; ++step) {
        for (std::size_t k = 0; k < live; ++k) at[k] = P[active[k]];
        f.value_gradient(std::span<const Vec3>(at, live), std::span(value, live), std::span(grad, live));
        std::size_t still = 0;
        for (std::size_t k = 0; k < live; ++k) {
            const std::size_t l = active[k];
            const Newton r = newton_step(value[k], grad[k], iso, lim[l], P0[l], P[l]);
            if (r == Newton::converged)
                out[l] = at[k];
            else if (r == Newton::moved && step < opt[l]->max_steps)
                active[still++] = l;
        }
        live = still;
    }
}

int beyond_face(const Volume& v, const Vec3& x)
{
    const Vec3 lo = v.lo(), hi = v.hi();
    int face = -1;
    double most = 0;
    for (int a = 0; a < 3; ++a) {
        const double below = (lo[a] - x[a]) / v.spacing[a], above = (x[a] - hi[a]) / v.spacing[a];
        if (below > most) most = below, face = 2 * a;
        if (above > most) most = above, face = 2 * a + 1;
    }
    return face;
}

SurfaceFrame face_frame(int face)
{
    SurfaceFrame f;
    f.N = Vec3::Zero();
    f.N[face / 2] = face % 2 ? 1 : -1;
    tangent_basis(f.N, f.T1, f.T2);
    f.orthonormal = true;
    return f;
}

void tangent_basis(const Vec3& N, Vec3& T1, Vec3& T2)
{
    const double n[3] = {N.x(), N.y(), N.z()};
    double t[3];
    kernel::first_tangent(n, t);
    T1 = Vec3(t[0], t[1], t[2]);
    T2 = N.cross(T1);
}

SurfaceFrame frame_from_sample(const Vec3& P, const FieldSample& s, Inside inside)
{
    const double g[3] = {s.grad.x(), s.grad.y(), s.grad.z()};
    HOMOTEX_CHECK(kernel::squared_norm(g) > 0, "zero gradient at a surface point");
    double H[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) H[i][j] = s.hess(i, j);
    kernel::FrameOut<double> o;
    kernel::frame(g, H, inside == Inside::greater ? 1.0 : -1.0, o);
    SurfaceFrame fr;
    fr.P = P;
    fr.N = Vec3(o.N[0], o.N[1], o.N[2]);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) fr.W(i, j) = o.W[i][j];
    fr.T1 = Vec3(o.T1[0], o.T1[1], o.T1[2]);
    fr.T2 = Vec3(o.T2[0], o.T2[1], o.T2[2]);
    fr.dN1 = Vec3(o.dN1[0], o.dN1[1], o.dN1[2]);
    fr.dN2 = Vec3(o.dN2[0], o.dN2[1], o.dN2[2]);
    fr.orthonormal = true;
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

std::optional<SurfaceSample> LevelSet::sample_near(const Vec3& X, const ProjectOptions& opt) const
{
    // project_to_level's Newton steps, with the gradient alone for the first step and the full
    // sample afterwards, so the sample that shows convergence also gives the frame.
    const NewtonLimits lim(field.min_spacing(), opt);
    Vec3 P = X;
    for (int step = 0; step <= opt.max_steps; ++step) {
        FieldSample s = step == 0 ? field.value_gradient(P) : field.sample(P);
        const Vec3 at = P;
        const Newton n = newton_step(s.value, s.grad, iso, lim, X, P);
        if (n == Newton::converged) {
            if (step == 0) s = field.sample(at);
            return SurfaceSample{at, s};
        }
        if (n == Newton::failed || step == opt.max_steps) return std::nullopt;
    }
    return std::nullopt;
}

std::optional<SurfaceFrame> LevelSet::frame_near(const Vec3& X, const ProjectOptions& opt) const
{
    const std::optional<SurfaceSample> q = sample_near(X, opt);
    if (!q) return std::nullopt;
    return frame_from_sample(q->P, q->s, inside);
}

}   // namespace homotex
