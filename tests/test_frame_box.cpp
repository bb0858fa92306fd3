// docs/mapping.md §2-4: the surface frame, projection, the box hit, J and S against closed forms.
#include "core/box.h"
#include "core/frame.h"
#include "core/mapping_analysis.h"
#include "core/surface_box.h"
#include "models/volumes.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace homotex;

using test::ball_frame;

TEST_CASE("projection lands on the level set and the frame of a sampled ball is (I - NN^T)/r", "[frame]")
{
    const models::VolumeModel m = models::ball(101);
    const Field f(m.volume);
    const LevelSet ls{f, m.iso};
    const Vec3 c(50, 50, 50);
    double worst_W = 0, worst_N = 0;
    for (const Vec3& d : fibonacci_sphere(200)) {
        const std::optional<SurfaceFrame> fr = ls.frame_near(c + 31.5 * d);
        REQUIRE(fr);
        const FieldSample s = f.sample(fr->P);
        CHECK(std::abs(s.value - m.iso) < 1e-6 * s.grad.norm() * 1.0);
        const double r = (fr->P - c).norm();
        CHECK(r == Approx(30).margin(0.02));   // the spline approximates: the level set sits ~0.01 inside
        const Vec3 N = (fr->P - c) / r;
        const Mat3 W = (Mat3::Identity() - N * N.transpose()) / r;
        worst_N = std::max(worst_N, (fr->N - N).norm());
        worst_W = std::max(worst_W, (fr->W - W).norm() * r);   // relative to |W| ~ 1/r
        CHECK(std::abs(fr->T1.norm() - 1) < 1e-12);
        CHECK(std::abs(fr->T1.dot(fr->T2)) < 1e-12);
        CHECK(std::abs(fr->T1.dot(fr->N)) < 1e-12);
        CHECK((fr->dN1 - fr->W * fr->T1).norm() < 1e-15);
    }
    CHECK(worst_N < 1e-3);
    CHECK(worst_W < 0.02);
}

TEST_CASE("{f <= iso} flips the normal and the shape operator", "[frame]")
{
    FieldSample s;
    s.grad = Vec3(0, 0, -2);
    s.hess = Mat3::Identity();
    const SurfaceFrame a = frame_from_sample(Vec3::Zero(), s, Inside::greater);
    const SurfaceFrame b = frame_from_sample(Vec3::Zero(), s, Inside::less);
    CHECK((a.N - Vec3(0, 0, 1)).norm() < 1e-15);
    CHECK((b.N + a.N).norm() < 1e-15);
    CHECK((b.W + a.W).norm() < 1e-15);
}

TEST_CASE("exit wall, hit and wall coordinates", "[box]")
{
    Box box{Vec3(0, 0, 0), Vec3(10, 20, 40)};
    const WallHit h = wall_hit(box, Vec3(5, 10, 20), Vec3(0.6, 0, 0.8));
    // lambda_x = 5/0.6 = 8.33, lambda_z = 20/0.8 = 25: x exits first.
    CHECK(h.axis == 0);
    CHECK(h.sign == 1);
    CHECK(wall_name(h) == "+x");
    CHECK(h.a == 1);
    CHECK(h.b == 2);
    CHECK(h.lambda == Approx(5 / 0.6));
    CHECK(h.hit.x() == 10);
    CHECK(h.w[0] == Approx(0.5));
    CHECK(h.w[1] == Approx((20 + 0.8 * 5 / 0.6) / 40));
    const WallHit g = wall_hit(box, Vec3(5, 10, 20), Vec3(0, -1, 0));
    CHECK(wall_name(g) == "-y");
    CHECK(g.a == 0);
    CHECK(g.b == 2);
    CHECK(g.hit.y() == 0);
    const WallHit z = wall_hit(box, Vec3(5, 10, 39), Vec3(0, 0, 1));
    CHECK(wall_name(z) == "+z");
    CHECK(z.a == 0);
    CHECK(z.b == 1);
}

TEST_CASE("on a tilted plane J is the oblique projection and S_a = F_a density sqrt(1 - N_a^2)", "[box]")
{
    const Box box{Vec3(-50, -50, -50), Vec3(50, 50, 50)};
    const double density = 0.25;
    for (const Vec3& n : {Vec3(0.3, 0.2, 0.9), Vec3(-0.5, 0.1, -0.7), Vec3(0.9, 0.3, -0.2), Vec3(0.1, -0.95, 0.2)}) {
        SurfaceFrame fr;
        fr.P = Vec3(3, -4, 5);
        fr.N = n.normalized();
        fr.W = Mat3::Zero();
        tangent_basis(fr.N, fr.T1, fr.T2);
        const WallHit h = wall_hit(box, fr.P, fr.N);
        const WallRatios r = wall_ratios(box, h, fr, density);
        CHECK_FALSE(r.clamped);
        for (int k = 0; k < 2; ++k) {
            const int ax = k == 0 ? h.a : h.b;
            const double D = std::sqrt(1 - fr.N[ax] * fr.N[ax]);
            CHECK(r.S[k] == Approx(100 * density * D).epsilon(1e-12));
            CHECK(r.R[k] == Approx(1 / D).epsilon(1e-12));
        }
        // J's columns: the hit of T moves by T - (T_i / N_i) N, a vector in the wall.
        const Vec3 H1 = fr.T1 - fr.T1[h.axis] / fr.N[h.axis] * fr.N;
        CHECK(r.J(0, 0) == Approx(H1[h.a]).margin(1e-12));
        CHECK(r.J(1, 0) == Approx(H1[h.b]).margin(1e-12));
    }
}

TEST_CASE("on an analytic ball S is the central projection's closed form", "[box]")
{
    // Hit = c + (d / N_i) N, so with rho = |(H_a, H_b, d)|: |D_a| = (r / rho) sqrt(1 - (H_a / rho)^2).
    const Vec3 c(50, 50, 50);
    const double r = 30, d = 50, density = 0.2;
    const Box box{Vec3(0, 0, 0), Vec3(100, 100, 100)};
    for (const Vec3& n : fibonacci_sphere(500)) {
        const SurfaceFrame fr = ball_frame(c, r, n);
        const WallHit h = wall_hit(box, fr.P, fr.N);
        const WallRatios q = wall_ratios(box, h, fr, density);
        const double Ha = h.hit[h.a] - c[h.a], Hb = h.hit[h.b] - c[h.b];
        const double rho = std::sqrt(Ha * Ha + Hb * Hb + d * d);
        CHECK(q.S[0] == Approx(100 * density * r / rho * std::sqrt(1 - Ha * Ha / (rho * rho))).epsilon(1e-9));
        CHECK(q.S[1] == Approx(100 * density * r / rho * std::sqrt(1 - Hb * Hb / (rho * rho))).epsilon(1e-9));
        CHECK(h.lambda == Approx(d / std::abs(fr.N[h.axis]) - r).epsilon(1e-12));
    }
}

TEST_CASE("patch tangents that are not orthonormal give the same S as an orthonormal pair", "[box]")
{
    const Vec3 c(0, 0, 0);
    const Box box{Vec3(-40, -40, -40), Vec3(40, 40, 40)};
    const SurfaceFrame o = ball_frame(c, 20, Vec3(0.3, 0.5, 0.8));
    SurfaceFrame p = o;
    p.T1 = 2.0 * o.T1 + 0.7 * o.T2;
    p.T2 = -0.4 * o.T1 + 1.5 * o.T2;
    p.dN1 = 2.0 * o.dN1 + 0.7 * o.dN2;
    p.dN2 = -0.4 * o.dN1 + 1.5 * o.dN2;
    const WallHit h = wall_hit(box, o.P, o.N);
    const WallRatios a = wall_ratios(box, h, o, 0.5), b = wall_ratios(box, h, p, 0.5);
    CHECK(a.S[0] == Approx(b.S[0]).epsilon(1e-12));
    CHECK(a.S[1] == Approx(b.S[1]).epsilon(1e-12));
}

TEST_CASE("the clamp bounds S where the focal point lies on the wall", "[box]")
{
    // A concave sphere (normal pointing to its centre) whose centre is on the wall: dHit = 0.
    const Box box{Vec3(-10, -10, -10), Vec3(10, 10, 10)};
    SurfaceFrame fr;
    fr.N = Vec3(0, 0, 1);
    fr.P = Vec3(0, 0, 5);
    fr.W = -(Mat3::Identity() - fr.N * fr.N.transpose()) / 5.0;   // radius 5, centre at z = 10
    tangent_basis(fr.N, fr.T1, fr.T2);
    fr.dN1 = fr.W * fr.T1;
    fr.dN2 = fr.W * fr.T2;
    const WallHit h = wall_hit(box, fr.P, fr.N);
    const WallRatios q = wall_ratios(box, h, fr, 1.0, 1e-3);
    CHECK(q.clamped);
    CHECK(std::isfinite(q.S[0]));
    CHECK(q.S[0] == Approx(20 * 1.0 / 1e-3).epsilon(1e-9));
}

TEST_CASE("the default box is the level set's bounds grown by one voxel", "[box]")
{
    const models::VolumeModel m = models::ball(101);
    const Field f(m.volume);
    const SurfaceBoxInfo b = surface_box(LevelSet{f, m.iso}, "ball");
    // The spline's level set of the distance field sits 1/(3r) inside the radius: 29.9889.
    for (int a = 0; a < 3; ++a) {
        CHECK(b.surface.lo[a] == Approx(50 - 29.9889).margin(2e-3));
        CHECK(b.surface.hi[a] == Approx(50 + 29.9889).margin(2e-3));
        CHECK(b.box.lo[a] == Approx(b.surface.lo[a] - 1).margin(1e-12));
        CHECK(b.box.hi[a] == Approx(b.surface.hi[a] + 1).margin(1e-12));
    }
    // Every grid edge of the field at the voxels whose ends lie on two sides of iso, counted here
    // over the whole grid at once (surface_box streams it in slabs).
    const Volume g = sample_field_at_voxels(m.volume);
    long crossing = 0;
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i) {
                const bool in = g.at(i, j, k) >= m.iso;
                crossing += i + 1 < g.nx && (g.at(i + 1, j, k) >= m.iso) != in;
                crossing += j + 1 < g.ny && (g.at(i, j + 1, k) >= m.iso) != in;
                crossing += k + 1 < g.nz && (g.at(i, j, k + 1) >= m.iso) != in;
            }
    CHECK(crossing > 1000);
    CHECK(b.crossing_edges == crossing);
    Volume empty = m.volume;
    for (float& x : empty.data) x = -1;
    const Field fe(empty);
    CHECK_THROWS_WITH(surface_box(LevelSet{fe, 0.0}, "empty.nii"), Catch::StartsWith("empty.nii: no surface at iso 0"));
}
