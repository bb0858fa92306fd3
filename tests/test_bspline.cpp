// docs/mapping.md §1: the C2 cubic B-spline field.
#include "core/bspline.h"
#include "core/smooth.h"
#include "models/volumes.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numeric>
#include <utility>
#include <vector>

using namespace homotex;

namespace {
Volume make_volume(int nx, int ny, int nz, Vec3 spacing, Vec3 origin, double (*f)(const Vec3&))
{
    Volume v;
    v.nx = nx, v.ny = ny, v.nz = nz;
    v.spacing = spacing;
    v.origin = origin;
    v.data.resize(v.size());
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) v.data[v.index(i, j, k)] = float(f(v.position(i, j, k)));
    return v;
}
double linear(const Vec3& x) { return 2.0 + 0.5 * x.x() - 0.25 * x.y() + 0.125 * x.z(); }
double smooth(const Vec3& x) { return std::sin(0.3 * x.x()) * std::cos(0.2 * x.y()) + 0.1 * x.z() * x.x() - 0.05 * x.y() * x.y(); }
}   // namespace

TEST_CASE("B-spline weights sum to 1 and their derivatives to 0", "[bspline]")
{
    for (double t = 0; t < 1; t += 0.0625) {
        const BSplineWeights b = bspline_weights(t);
        CHECK(b.w[0] + b.w[1] + b.w[2] + b.w[3] == Approx(1.0).margin(1e-15));
        CHECK(b.d[0] + b.d[1] + b.d[2] + b.d[3] == Approx(0.0).margin(1e-15));
        CHECK(b.dd[0] + b.dd[1] + b.dd[2] + b.dd[3] == Approx(0.0).margin(1e-15));
        // First moment: the weights reproduce linear functions (sum (k-1) w_k = t).
        CHECK(-b.w[0] + b.w[2] + 2 * b.w[3] == Approx(t).margin(1e-15));
        for (int k = 0; k < 4; ++k) CHECK(b.w[k] >= 0);
    }
    // At a sample the spline is (1, 4, 1) / 6.
    const BSplineWeights b0 = bspline_weights(0);
    CHECK(b0.w[0] == Approx(1.0 / 6));
    CHECK(b0.w[1] == Approx(4.0 / 6));
    CHECK(b0.w[2] == Approx(1.0 / 6));
    CHECK(b0.w[3] == 0);
}

TEST_CASE("linear fields are reproduced exactly with exact gradient and zero Hessian", "[bspline]")
{
    // Anisotropic spacing and an offset origin, so world units are exercised.
    const Volume v = make_volume(12, 10, 9, Vec3(0.7, 1.3, 2.1), Vec3(-3, 5, 1), linear);
    const Field f(v);
    for (double a = 0.13; a < 1; a += 0.17) {
        // Stay two samples from the edge: the clamp breaks linearity there, by design.
        const Vec3 x = v.origin + Vec3(2 + 7 * a, 2 + 5 * (1 - a), 2 + 4 * a * a).cwiseProduct(v.spacing);
        const FieldSample s = f.sample(x);
        CHECK(s.value == Approx(linear(x)).margin(1e-5));
        CHECK(f.value(x) == Approx(s.value).margin(1e-12));
        CHECK(s.grad.x() == Approx(0.5).margin(1e-5));
        CHECK(s.grad.y() == Approx(-0.25).margin(1e-5));
        CHECK(s.grad.z() == Approx(0.125).margin(1e-5));
        CHECK(s.hess.cwiseAbs().maxCoeff() < 1e-5);
    }
}

TEST_CASE("gradient and Hessian agree with central differences of the value", "[bspline]")
{
    const Volume v = make_volume(20, 18, 16, Vec3(1.0, 0.8, 1.25), Vec3(0.5, -1, 2), smooth);
    const Field f(v);
    const double h = 1e-4;
    for (double a = 0.05; a < 1; a += 0.11) {
        const Vec3 x = v.origin + Vec3(3 + 13 * a, 3 + 11 * a * a, 3 + 9 * (1 - a)).cwiseProduct(v.spacing);
        const FieldSample s = f.sample(x);
        for (int i = 0; i < 3; ++i) {
            const Vec3 e = Vec3::Unit(i) * h;
            CHECK(s.grad[i] == Approx((f.value(x + e) - f.value(x - e)) / (2 * h)).margin(1e-6));
            const FieldSample sp = f.sample(x + e), sm = f.sample(x - e);
            for (int j = 0; j < 3; ++j) CHECK(s.hess(i, j) == Approx((sp.grad[j] - sm.grad[j]) / (2 * h)).margin(1e-5));
        }
        CHECK((s.hess - s.hess.transpose()).norm() < 1e-12);
    }
}

TEST_CASE("value, gradient and Hessian are continuous across cell boundaries", "[bspline]")
{
    // White noise: the hardest case, every neighbourhood differs.
    const Volume v = models::noise(12, 99).volume;
    const Field f(v);
    const double d = 1e-9;
    double worst_v = 0, worst_g = 0, worst_h = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (int c = 2; c < 10; ++c) {
            Vec3 x(4.37, 5.61, 6.23);
            x[axis] = c;   // a cell boundary on this axis (origin 0, spacing 1)
            const Vec3 e = Vec3::Unit(axis) * d;
            const FieldSample a = f.sample(x - e), b = f.sample(x + e);
            worst_v = std::max(worst_v, std::abs(a.value - b.value));
            worst_g = std::max(worst_g, (a.grad - b.grad).norm());
            worst_h = std::max(worst_h, (a.hess - b.hess).norm());
        }
    // Values are O(100) and Hessian entries O(100): jumps must be at the level of the step.
    CHECK(worst_v < 1e-5);
    CHECK(worst_g < 1e-5);
    CHECK(worst_h < 1e-4);
    // The third derivative jumps (the Hessian is only C0): a check that the test can see a jump.
    const Vec3 x(5, 5.5, 5.5);
    const Vec3 e(1e-3, 0, 0);
    const double left = (f.sample(x - e).hess(0, 0) - f.sample(x - 2 * e).hess(0, 0)) / 1e-3;
    const double right = (f.sample(x + 2 * e).hess(0, 0) - f.sample(x + e).hess(0, 0)) / 1e-3;
    CHECK(std::abs(left - right) > 1.0);
}

TEST_CASE("the field at the samples is (V[-1] + 4V[0] + V[1]) / 6 per axis, clamped at the edges", "[bspline]")
{
    const Volume v = models::noise(9, 5).volume;
    const Field f(v);
    const Volume g = sample_field_at_voxels(v);
    for (int k = 0; k < v.nz; ++k)
        for (int j = 0; j < v.ny; ++j)
            for (int i = 0; i < v.nx; ++i) CHECK(g.at(i, j, k) == Approx(f.value(v.position(i, j, k))).margin(1e-4));
    // Streamed a slice at a time over any range of slices: the same bits, each slice once, in order.
    const std::size_t slice = std::size_t(v.nx) * std::size_t(v.ny);
    for (const auto& [k0, k1] : std::vector<std::pair<int, int>>{{0, 9}, {3, 4}, {0, 1}, {8, 9}, {2, 7}}) {
        std::vector<int> seen;
        for_field_slices_at_voxels(v, k0, k1, [&](int k, const float* G) {
            seen.push_back(k);
            CHECK(std::memcmp(G, &g.data[std::size_t(k) * slice], slice * sizeof(float)) == 0);
        });
        std::vector<int> want(std::size_t(k1 - k0));
        std::iota(want.begin(), want.end(), k0);
        CHECK(seen == want);
    }
    // Outside the grid the samples are clamped: the field is constant beyond the last sample
    // along a line through a corner region.
    CHECK(f.value(Vec3(-5, 4, 4)) == Approx(f.value(Vec3(-1, 4, 4))).margin(1e-9));
}

TEST_CASE("a batch of points gets what each point gets alone, bit for bit, inside the grid and at its border", "[bspline]")
{
    const Volume v = make_volume(11, 9, 8, Vec3(0.7, 1.3, 2.1), Vec3(-3, 5, 1), smooth);
    const Field f(v);
    // 21 points (more than one chunk of 16, odd counts of inside points in both), some wholly
    // inside, some whose neighbourhood is clamped at a face or beyond the grid.
    std::vector<Vec3> x;
    for (int i = 0; i < 21; ++i) {
        const double a = 0.37 * i - std::floor(0.37 * i);
        const Vec3 u = i % 3 == 2 ? Vec3(-1.5 + 13 * a, 8.2 * (1 - a), 7.9 * a)   // up to beyond the grid
                                  : Vec3(2 + 6 * a, 2 + 4 * (1 - a), 2 + 3 * a * a);   // the 4x4x4 samples all inside
        x.push_back(v.origin + u.cwiseProduct(v.spacing));
    }
    for (const std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(2), std::size_t(7), x.size()}) {
        std::vector<FieldSample> s(n);
        std::vector<double> value(n);
        std::vector<Vec3> grad(n);
        f.sample(std::span(x.data(), n), std::span(s));
        f.value_gradient(std::span(x.data(), n), std::span(value), std::span(grad));
        for (std::size_t i = 0; i < n; ++i) {
            const FieldSample one = f.sample(x[i]), vg = f.value_gradient(x[i]);
            CHECK(s[i].value == one.value);
            CHECK(s[i].grad == one.grad);
            CHECK(s[i].hess == one.hess);
            CHECK(value[i] == vg.value);
            CHECK(grad[i] == vg.grad);
            CHECK(vg.value == one.value);   // (the same sums, fewer of them)
        }
    }
}

TEST_CASE("a field over padded rows gets the bits of the plain field, inside the grid, within the padding and beyond it", "[bspline]")
{
    const Volume v = make_volume(11, 9, 8, Vec3(0.7, 1.3, 2.1), Vec3(-3, 5, 1), smooth);
    const Field plain(v);
    for (const int pad : {0, 1, 3}) {
        const Field padded(v, pad);
        // Points on a lattice from 6 samples before the grid to 6 beyond it on every axis: wholly
        // inside, within the padding (read from whole rows) and beyond it (clamped indices).
        std::vector<Vec3> x;
        for (double a = -6.3; a < 17; a += 1.37)
            for (double b = -6.1; b < 15; b += 2.11)
                for (double c = -5.7; c < 14; c += 1.93) x.push_back(v.origin + Vec3(a, b, c).cwiseProduct(v.spacing));
        REQUIRE(x.size() > 1000);
        std::vector<FieldSample> s(x.size());
        std::vector<double> value(x.size());
        std::vector<Vec3> grad(x.size());
        padded.sample(std::span(x), std::span(s));
        padded.value_gradient(std::span(x), std::span(value), std::span(grad));
        long differ = 0;
        for (std::size_t i = 0; i < x.size(); ++i) {
            const FieldSample one = plain.sample(x[i]), vg = plain.value_gradient(x[i]);
            const bool same = s[i].value == one.value && s[i].grad == one.grad && s[i].hess == one.hess && value[i] == vg.value && grad[i] == vg.grad &&
                padded.sample(x[i]).hess == one.hess && padded.value(x[i]) == plain.value(x[i]);
            differ += same ? 0 : 1;
        }
        CHECK(differ == 0);
    }
}

TEST_CASE("gaussian_smooth keeps a linear field, at every k-th sample, with the edge samples repeated beyond every face", "[bspline]")
{
    const Volume v = make_volume(40, 30, 20, Vec3(1, 1.5, 2), Vec3(-3, 5, 1), linear);
    const Volume s = gaussian_smooth(v, 4);
    // sigma / spacing = 4, 2.67, 2 samples: every 2nd sample kept along x, every one along y and z;
    // then 3 more beyond every face.
    CHECK(s.nx == 20 + 6);
    CHECK(s.ny == 30 + 6);
    CHECK(s.nz == 20 + 6);
    CHECK(s.spacing == Vec3(2, 1.5, 2));
    CHECK((s.origin - (v.origin - 3 * s.spacing)).norm() < 1e-12);
    for (int k = 0; k < s.nz; ++k)
        for (int j = 0; j < s.ny; ++j)
            for (int t = 0; t < 3; ++t) {
                CHECK(s.at(t, j, k) == s.at(3, j, k));
                CHECK(s.at(s.nx - 1 - t, j, k) == s.at(s.nx - 4, j, k));
                CHECK(s.at(j % s.nx, t, k) == s.at(j % s.nx, 3, k));
                CHECK(s.at(j % s.nx, j, t) == s.at(j % s.nx, j, 3));
            }
    // A symmetric kernel keeps a linear field where it is not cut off by the edges (3 sigma = 12,
    // 8 and 6 samples), and the B-spline over the kept samples reproduces it.
    const Field f(s);
    for (double a = 0; a <= 1; a += 0.125) {
        const Vec3 x = v.origin + Vec3(15 + 9 * a, 10 + 9 * (1 - a), 8 + 3 * a).cwiseProduct(v.spacing);
        CHECK(f.value(x) == Approx(linear(x)).margin(1e-4));
        CHECK((f.value_gradient(x).grad - Vec3(0.5, -0.25, 0.125)).norm() < 1e-4);
    }
}

TEST_CASE("continued edges: a linear field stays linear up to and beyond the faces, where clamped edges bend it", "[bspline]")
{
    // continue_line: a line continued along its trend; exact for a linear line whatever the window.
    const float line[6] = {1, 3, 5, 7, 9, 11};
    std::vector<double> ext(6 + 2 * 4);
    for (int w : {2, 3, 6, 50}) {
        continue_line(line, 1, 6, 4, w, ext.data());
        for (int i = -4; i < 10; ++i) CHECK(ext[std::size_t(i + 4)] == Approx(1 + 2 * i).margin(1e-12));
    }
    // A single sample continues flat.
    const float one = 4;
    continue_line(&one, 1, 1, 2, 3, ext.data());
    CHECK((ext[0] == 4 && ext[1] == 4 && ext[2] == 4 && ext[3] == 4 && ext[4] == 4));

    const Volume v = make_volume(40, 30, 20, Vec3(1, 1.5, 2), Vec3(-3, 5, 1), linear);
    const Volume c = gaussian_smooth(v, 4, SmoothEdges::continued);
    const Volume k = gaussian_smooth(v, 4, SmoothEdges::clamped);
    CHECK((c.nx == k.nx && c.ny == k.ny && c.nz == k.nz && c.origin == k.origin && c.spacing == k.spacing));
    // At the grid's corner samples and one sample beyond every face: continued keeps the plane
    // (value and gradient), clamped does not (the blur there averages the repeated edge samples).
    const Field fc(c), fk(k);
    double worst_c = 0, worst_k = 0;
    for (int corner = 0; corner < 8; ++corner) {
        const Vec3 g(corner & 1 ? 40 : -1, corner & 2 ? 30 : -1, corner & 4 ? 20 : -1);   // sample indices, one beyond
        const Vec3 x = v.origin + g.cwiseProduct(v.spacing);
        worst_c = std::max(worst_c, std::abs(fc.value(x) - linear(x)) + (fc.value_gradient(x).grad - Vec3(0.5, -0.25, 0.125)).norm());
        worst_k = std::max(worst_k, std::abs(fk.value(x) - linear(x)) + (fk.value_gradient(x).grad - Vec3(0.5, -0.25, 0.125)).norm());
    }
    CHECK(worst_c < 1e-3);
    CHECK(worst_k > 1);
}
