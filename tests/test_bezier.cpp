// core/bezier: patch evaluation against de Casteljau, derivatives and the frame's dN against
// finite differences, the limit normal at a collapsed edge, and the .bpt reader's errors.
#include "core/bezier.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <random>

using namespace homotex;

namespace {
BezierPatch random_patch(std::mt19937_64& rng, int n, int m)
{
    std::uniform_real_distribution<double> U(-1, 1);
    BezierPatch p;
    p.n = n, p.m = m;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= m; ++j) p.P.emplace_back(double(i) / n * 4 + 0.3 * U(rng), double(j) / m * 4 + 0.3 * U(rng), U(rng));
    return p;
}
}   // namespace

TEST_CASE("bezier: evaluation equals de Casteljau, derivatives equal finite differences, degrees 1 to 7", "[bezier]")
{
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> U(0.05, 0.95);
    for (int n = 1; n <= 7; ++n)
        for (int m = 1; m <= 7; ++m) {
            const BezierPatch p = random_patch(rng, n, m);
            for (int k = 0; k < 5; ++k) {
                const double u = U(rng), v = U(rng);
                const PatchPoint q = evaluate(p, u, v);
                REQUIRE((q.S - de_casteljau(p, u, v)).norm() < 1e-12);
                const double h = 1e-5;
                const PatchPoint pu = evaluate(p, u + h, v), mu = evaluate(p, u - h, v), pv = evaluate(p, u, v + h), mv = evaluate(p, u, v - h);
                CHECK((q.Su - (pu.S - mu.S) / (2 * h)).norm() < 1e-7);
                CHECK((q.Sv - (pv.S - mv.S) / (2 * h)).norm() < 1e-7);
                CHECK((q.Suu - (pu.Su - mu.Su) / (2 * h)).norm() < 1e-6);
                CHECK((q.Suv - (pv.Su - mv.Su) / (2 * h)).norm() < 1e-6);
                CHECK((q.Svv - (pv.Sv - mv.Sv) / (2 * h)).norm() < 1e-6);
            }
            // Corners interpolate the corner control points.
            CHECK((evaluate(p, 0, 0).S - p.at(0, 0)).norm() < 1e-14);
            CHECK((evaluate(p, 1, 1).S - p.at(n, m)).norm() < 1e-14);
        }
}

TEST_CASE("bezier: the frame's normal derivatives equal finite differences of the normal, and W is the shape operator", "[bezier]")
{
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(0.1, 0.9);
    for (int k = 0; k < 40; ++k) {
        const BezierPatch p = random_patch(rng, 3, 3);
        const double u = U(rng), v = U(rng), h = 1e-6;
        const auto f = patch_frame(p, u, v);
        REQUIRE(f);
        auto N = [&](double a, double b) { return patch_frame(p, a, b)->N; };
        CHECK((f->dN1 - (N(u + h, v) - N(u - h, v)) / (2 * h)).norm() < 1e-5 * (1 + f->dN1.norm()));
        CHECK((f->dN2 - (N(u, v + h) - N(u, v - h)) / (2 * h)).norm() < 1e-5 * (1 + f->dN2.norm()));
        // W maps the tangents to the normal's derivatives and N to zero.
        CHECK((f->W * f->T1 - f->dN1).norm() < 1e-9 * (1 + f->dN1.norm()));
        CHECK((f->W * f->N).norm() < 1e-9 * (1 + f->W.norm()));
        CHECK(std::abs(f->N.norm() - 1) < 1e-12);
    }
}

TEST_CASE("bezier: at an edge collapsed to a point the frame takes the limit normal", "[bezier]")
{
    // A bicubic cone: the v = 0 edge collapsed to the apex (0, 0, 1), like the teapot's lid pole.
    BezierPatch p;
    p.n = p.m = 3;
    for (int i = 0; i <= 3; ++i)
        for (int j = 0; j <= 3; ++j) {
            const double a = M_PI / 2 * i / 3, r = double(j) / 3;
            p.P.emplace_back(r * std::cos(a), r * std::sin(a), 1 - r);
        }
    const PatchPoint q = evaluate(p, 0.4, 0);
    REQUIRE(q.Su.norm() < 1e-12);   // degenerate: no tangent along u at the apex
    const auto f = patch_frame(p, 0.4, 0);
    REQUIRE(f);
    CHECK((f->P - Vec3(0, 0, 1)).norm() < 1e-12);
    // The limit of the normals approaching the apex along v.
    const auto g = patch_frame(p, 0.4, 1e-3);
    REQUIRE(g);
    CHECK(f->N.dot(g->N) > 0.999);
}

TEST_CASE("bezier: .bpt files read as written, bad ones get one line with the line number", "[bezier]")
{
    test::TempDir dir("bpt");
    const std::string good = dir.file("two.bpt");
    {
        std::ofstream o(good);
        o << "# two patches\n2\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 0.5\n\n1 2\n0,0,0\n0,1,0\n0,2,0\n1,0,1\n1,1,1\n1,2,1\n";
    }
    const std::vector<BezierPatch> ps = read_bpt(good);
    REQUIRE(ps.size() == 2);
    CHECK(ps[0].n == 1);
    CHECK(ps[1].m == 2);
    CHECK(ps[0].at(1, 1) == Vec3(1, 1, 0.5));   // i along u slowest, j along v fastest
    CHECK(ps[1].at(1, 0) == Vec3(1, 0, 1));
    struct Bad {
        std::string text, expect;
    };
    const Bad cases[] = {
        {"", "line 1: the file ends where the number of patches should be"},
        {"x\n", "line 1: 'x' is not a number"},
        {"0\n", "line 1: expected the number of patches (a whole number of at least 1)"},
        {"1\n3\n", "line 2: expected patch 1's degrees \"n m\""},
        {"1\n8 3\n", "line 2: degrees must be 1 .. 7, got 8 3"},
        {"1\n1 1\n0 0 0\n0 1\n", "line 4: expected 3 numbers (control point 2 of 4 of patch 1), got 2"},
        {"1\n1 1\n0 0 0\n0 1 0\n1 0 0\n", "line 6: the file ends where control point 4 of patch 1 should be"},
        {"1\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1e400\n", "line 6: '1e400' is not a number"},
        {"1\n1 1\n0 0 0\n0 1 0\n1 0 0\n1 1 1\n2 2\n", "line 7: more data after the 1 patches the file announced"},
    };
    for (const Bad& c : cases) {
        const std::string f = dir.file("bad.bpt");
        std::ofstream(f) << c.text;
        INFO(c.text);
        CHECK_THROWS_WITH(read_bpt(f), f + ": " + c.expect);
    }
    CHECK_THROWS_WITH(read_bpt(dir.file("none.bpt")), dir.file("none.bpt") + ": cannot open");
}
