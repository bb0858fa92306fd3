// docs/mapping.md §3-7 composed: the mapping on a ball, through the analytic frame and through the volume
// path, and the statistics of §7 for the method and its two baselines.
#include "core/mapping.h"
#include "core/smooth_choice.h"
#include "core/mapping_analysis.h"
#include "core/surface_box.h"
#include "models/patterns.h"
#include "models/volumes.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using namespace homotex;

namespace {
const Vec3 kC(50, 50, 50);

// The analytic ball of radius r about kC: the frame nearest any point.
FrameAt analytic_ball(double r)
{
    return [r](const Vec3& X) -> std::optional<SurfaceFrame> { return test::ball_frame(kC, r, X - kC); };
}

ScaleStats stats_over_ball(const FrameAt& at, MappingKind kind, double size, int n = 6000)
{
    MappingParams p;
    p.box = Box{Vec3(0, 0, 0), Vec3(100, 100, 100)};
    p.density = 1 / size;
    p.kind = kind;
    std::vector<ScaleSample> s;
    for (const Vec3& d : fibonacci_sphere(n)) {
        const std::optional<SurfaceFrame> fr = at(kC + 30 * d);
        REQUIRE(fr);
        if (auto m = measure_scale(at, *fr, p, 1e-3 * size)) s.push_back(*m);
    }
    return summarize(s);
}

void print(const char* what, const ScaleStats& s)
{
    std::printf("%-28s area p5 %.3f median %.3f p95 %.3f | anisotropy median %.3f p95 %.3f (n=%d)\n", what, s.area_p5, s.area_median, s.area_p95,
                s.aniso_median, s.aniso_p95, s.count);
}
}   // namespace

// docs/mapping.md §7's reference figures (an independent implementation; 2 decimals): size, area p5/median/p95,
// anisotropy median/p95. Tolerances: 0.01 on area (rounding and sampling), 0.01 on the anisotropy
// median and 0.03 on its p95 (a tail statistic over a different point set).
struct Row {
    double size, p5, med, p95, an_med, an_p95;
};
const Row kTable[] = {{5, 0.89, 1.02, 1.13, 1.21, 1.60}, {2, 0.97, 1.01, 1.09, 1.12, 1.51}, {1, 0.98, 1.00, 1.05, 1.11, 1.47}};

void check_row(const Row& r, const ScaleStats& s)
{
    CHECK(s.count > 5900);
    CHECK(s.area_p5 == Approx(r.p5).margin(0.01));
    CHECK(s.area_median == Approx(r.med).margin(0.01));
    CHECK(s.area_p95 == Approx(r.p95).margin(0.01));
    CHECK(s.aniso_median == Approx(r.an_med).margin(0.01));
    CHECK(s.aniso_p95 == Approx(r.an_p95).margin(0.03));
}

TEST_CASE("docs/mapping.md §7 ball statistics, analytic frame", "[mapping][stats]")
{
    for (const Row& r : kTable) {
        const ScaleStats s = stats_over_ball(analytic_ball(30), MappingKind::homotopy, r.size);
        print(("analytic, size " + std::to_string(r.size)).c_str(), s);
        check_row(r, s);
    }
}

TEST_CASE("docs/mapping.md §7 ball statistics through the volume path, the baselines do worse", "[mapping][stats]")
{
    const models::VolumeModel m = models::ball(101);
    const Field f(m.volume);
    const LevelSet ls{f, m.iso};
    const FrameAt at = [&](const Vec3& X) { return ls.frame_near(X); };
    ScaleStats five;
    for (const Row& r : kTable) {
        const ScaleStats s = stats_over_ball(at, MappingKind::homotopy, r.size);
        print(("volume, size " + std::to_string(r.size)).c_str(), s);
        check_row(r, s);
        if (r.size == 5) five = s;
    }
    const ScaleStats env = stats_over_ball(at, MappingKind::envmap, 5);
    const ScaleStats tri = stats_over_ball(at, MappingKind::triplanar, 5);
    print("envmap, size 5", env);
    print("triplanar, size 5", tri);
    // Environment mapping ignores R: the pattern is the wall's size, not the requested one, and
    // its scale spreads far wider than the method's.
    CHECK(env.area_median > 1.5);
    CHECK(std::log(env.area_p95 / env.area_p5) > 2 * std::log(five.area_p95 / five.area_p5));
    // Triplanar is world-scale only where a face looks straight down an axis: it shrinks elsewhere.
    CHECK(tri.area_median < 0.95);
    CHECK(tri.area_p95 - tri.area_p5 > 0.15);
    CHECK(std::abs(five.area_median - 1) < std::abs(tri.area_median - 1));
}

TEST_CASE("the volume path agrees with the analytic ball, point by point", "[mapping]")
{
    const models::VolumeModel m = models::ball(101);
    const Field f(m.volume);
    const LevelSet ls{f, m.iso};
    MappingParams p;
    p.box = Box{Vec3(0, 0, 0), Vec3(100, 100, 100)};
    p.density = 0.2;
    const FrameAt ana = analytic_ball(29.9889);
    int compared = 0;
    for (const Vec3& d : fibonacci_sphere(2000)) {
        const std::optional<SurfaceFrame> v = ls.frame_near(kC + 30 * d);
        REQUIRE(v);
        const SurfaceFrame a = *ana(v->P);
        const MapResult mv = map_frame(*v, p), ma = map_frame(a, p);
        if (wall_name(mv.hit) != wall_name(ma.hit)) continue;   // on a box edge the walls may differ
        CHECK((mv.S - ma.S).norm() < 2e-3 * ma.S.norm());
        CHECK((mv.hit.w - ma.hit.w).norm() < 1e-4);
        ++compared;
    }
    CHECK(compared > 1990);
}

TEST_CASE("shade_frame samples the pattern at map_frame's uv, triplanar blends three projections", "[mapping]")
{
    const Image ramp = models::ramp(256);
    MappingParams p;
    p.box = Box{Vec3(0, 0, 0), Vec3(100, 100, 100)};
    p.density = 0.2;
    const FrameAt ana = analytic_ball(30);
    for (const Vec3& d : fibonacci_sphere(50)) {
        const SurfaceFrame fr = *ana(kC + d);
        const MapResult m = map_frame(fr, p);
        const Color c = shade_frame(fr, p, ramp);
        CHECK(c[0] == Approx(m.uv[0]).margin(1e-5));
        CHECK(c[1] == Approx(m.uv[1]).margin(1e-5));
    }
    p.kind = MappingKind::triplanar;
    p.triplanar_sharpness = 1;
    const SurfaceFrame fr = *ana(kC + Vec3(1, 1, 1));   // equal weights on all three axes
    const Color c = shade_frame(fr, p, ramp);
    double r = 0;
    for (int axis = 0; axis < 3; ++axis) r += triplanar_uv(fr.P, axis, p.density)[0] / 3;
    CHECK(c[0] == Approx(r).margin(1e-5));
}

TEST_CASE("measure_scale sees the slope on the measured point's side of a fold of the mirrored tiling", "[mapping][stats]")
{
    // The plane z = 50 under the wall z = 100 of the box [0, 100]^3: S = 100 / 7 on both wall axes,
    // level 2 of the 1:3 homotopy (K = 6 units of Su = S / 6 instances), |dh/dw| = S everywhere
    // but at the turning points, so the area scale and the anisotropy are 1 exactly.
    MappingParams p;
    p.box = Box{Vec3(0, 0, 0), Vec3(100, 100, 100)};
    p.density = 1.0 / 7;
    const FrameAt plane = [](const Vec3& X) -> std::optional<SurfaceFrame> {
        SurfaceFrame f;
        f.P = Vec3(X.x(), X.y(), 50);
        f.orthonormal = true;
        return f;
    };
    const double Su = 100.0 / 7 / 6, a = 1 / Su, b = a * (1 + (Su - 1) / 2);
    const double step = 0.05;
    // Within a step of the turns at u = a and u = b of unit 0 and of the reversal where unit 1
    // begins, on either side; y = 40 is far from any turn in py.
    for (const double fold : {100 * a / 6, 100 * b / 6, 100.0 / 6})
        for (const double off : {-0.7, -0.3, 0.3, 0.7}) {
            const double x = fold + off * step;
            INFO("x " << x << " (a turn at " << fold << ")");
            const std::optional<ScaleSample> s = measure_scale(plane, *plane(Vec3(x, 40, 0)), p, step);
            REQUIRE(s);
            CHECK(s->area == Approx(1).epsilon(1e-9));
            CHECK(s->anisotropy == Approx(1).epsilon(1e-9));
        }
}

TEST_CASE("the smoothing width, chosen: the ball needs no smoothing, a noisy ball gets the smallest width that holds the bounds", "[mapping]")
{
    // The ball of docs/mapping.md §7 at 5 units per instance: the volume itself holds (p5 0.89, p95 1.13).
    const models::VolumeModel ball = models::ball(101);
    const Field f(ball.volume);
    const LevelSet ls{f, 0, Inside::greater};
    SmoothChoiceOptions o;
    o.map.box = Box{Vec3::Constant(0), Vec3::Constant(100)};
    o.map.density = 1.0 / 5;
    const SmoothChoice c = choose_pattern_smooth(ball.volume, ls, o);
    INFO(c.reason);
    CHECK(c.holds);
    CHECK(c.sigma == 0);
    REQUIRE(c.tried.size() == 1);
    CHECK(c.tried[0].scale.count > 1500);
    CHECK(c.tried[0].scale.area_p5 == Approx(0.89).margin(0.02));
    CHECK(!c.smoothed);
    // The same ball with noise of a fifth of a voxel on every sample: the volume itself no longer
    // holds, a wider Gaussian does, and no narrower width tried held.
    Volume noisy = ball.volume;
    models::SplitMix64 rng(5);
    for (float& x : noisy.data) x += float(0.4 * (rng.uniform() - 0.5));
    const Field fn(noisy);
    const LevelSet lsn{fn, 0, Inside::greater};
    const SmoothChoice n = choose_pattern_smooth(noisy, lsn, o);
    INFO(n.reason);
    CHECK(n.holds);
    CHECK(n.sigma > 0);
    REQUIRE(n.smoothed);
    for (const SmoothCandidate& t : n.tried) {
        INFO("sigma " << t.sigma << ": " << t.scale.area_p5 << " / " << t.scale.area_median << " / " << t.scale.area_p95);
        if (t.sigma < n.sigma) CHECK(!o.bounds.holds(t.scale));
    }
    // The chosen width's own sample held.
    bool chosen_held = false;
    for (const SmoothCandidate& t : n.tried) chosen_held |= t.sigma == n.sigma && o.bounds.holds(t.scale);
    CHECK(chosen_held);
}
