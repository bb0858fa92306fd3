// The baker's batches compute what the one-point functions compute, bit for bit: map_lanes
// against map_frame (core/mapping_lanes.h), mapping_samples and the batched project_to_level
// against mapping_frame and project_to_level one point at a time.
#include "core/homotopy.h"
#include "core/mapping.h"
#include "core/mapping_lanes.h"
#include "core/smooth.h"
#include "models/volumes.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

using namespace homotex;

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// A symmetric matrix with entries in [-s, s].
Mat3 random_symmetric(std::mt19937_64& rng, double s)
{
    std::uniform_real_distribution<double> u(-s, s);
    Mat3 H;
    for (int i = 0; i < 3; ++i)
        for (int j = i; j < 3; ++j) H(i, j) = H(j, i) = u(rng);
    return H;
}
}   // namespace

TEST_CASE("map_lanes gives map_frame's bits for every lane, whatever the lanes hold", "[lanes]")
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u01(0, 1), um(-1, 1);
    MappingParams p;
    p.box = Box{Vec3(-10, 0, 5), Vec3(90, 60, 125)};
    long compared = 0, levels[6] = {0, 0, 0, 0, 0, 0}, clamped = 0, given = 0;
    for (int round = 0; round < 4000; ++round) {
        p.density = std::pow(10.0, -2 + 2.5 * u01(rng));   // from 0.01 to 3 instances per unit: S from 1 to several hundred
        p.eps = round % 3 == 0 ? 0.2 : 1e-3;   // a wide clamp now and then, so it is taken often
        const Inside inside = round % 2 ? Inside::less : Inside::greater;
        const std::size_t n = 1 + std::size_t(round % 4);
        FieldSample samples[4];
        SurfaceFrame frames[4];
        LanePoint in[4];
        for (std::size_t l = 0; l < n; ++l) {
            const Vec3 P(p.box.lo + (p.box.hi - p.box.lo).cwiseProduct(Vec3(u01(rng), u01(rng), u01(rng))));
            const int kind = int(rng() % 4);
            if (kind < 2) {   // a field sample: gradients of any size, along an axis now and then
                samples[l].grad = Vec3(um(rng), um(rng), um(rng)) * std::pow(10.0, 3 * um(rng));
                if (rng() % 8 == 0) samples[l].grad = Vec3::Unit(int(rng() % 3)) * (rng() % 2 ? 2.0 : -0.5);
                // Curvatures (H / |g|) gentle, and as large as 1 / (distance to a wall): focal points near the walls.
                samples[l].hess = random_symmetric(rng, kind == 0 ? 0.001 : 0.3) * samples[l].grad.norm();
                in[l] = {P, &samples[l], nullptr};
            } else if (kind == 2) {   // a triangle's plane: no curvature
                Vec3 N = Vec3(um(rng), um(rng), um(rng)).normalized();
                frames[l].N = N;
                tangent_basis(N, frames[l].T1, frames[l].T2);
                frames[l].orthonormal = true;
                frames[l].P = P;
                in[l] = {P, nullptr, &frames[l]};
                ++given;
            } else {   // a patch's frame: tangents neither unit nor orthogonal
                const Vec3 Su(um(rng), um(rng), um(rng)), Sv(um(rng), um(rng), um(rng));
                frames[l] = frame_from_tangents(P, 3 * Su, Sv, 0.1 * Vec3(um(rng), um(rng), um(rng)), 0.1 * Vec3(um(rng), um(rng), um(rng)));
                in[l] = {P, nullptr, &frames[l]};
                ++given;
            }
        }
        Vec2 uv[4];
        map_lanes(std::span<const LanePoint>(in, n), inside, p, std::span<Vec2>(uv, n));
        for (std::size_t l = 0; l < n; ++l) {
            const SurfaceFrame fr = in[l].sample ? frame_from_sample(in[l].P, *in[l].sample, inside) : *in[l].frame;
            const MapResult m = map_frame(fr, p);
            INFO("round " << round << " lane " << l << " S " << m.S.transpose());
            CHECK(same_bits(uv[l].x(), m.uv.x()));
            CHECK(same_bits(uv[l].y(), m.uv.y()));
            ++compared;
            for (int k = 0; k < 2; ++k) ++levels[std::min(5, homotopy_level(m.S[k]))];
            clamped += m.clamped;
        }
    }
    // The comparisons reached every part of the mapping: several homotopy levels, the clamp of
    // docs/mapping.md §4, and frames given as such beside frames made from samples.
    CHECK(compared == 10000);
    for (int k = 0; k < 4; ++k) CHECK(levels[k] > 100);
    CHECK(clamped > 10);
    CHECK(given > 1000);
}

TEST_CASE("mapping_samples and the batched projection give the one-point results, bit for bit", "[lanes]")
{
    const models::VolumeModel m = models::ball(101);
    const Field f(m.volume);
    const Volume smooth = gaussian_smooth(m.volume, 4);
    const Field sf(smooth);
    const LevelSet ls{f, m.iso};
    const Box box{Vec3(18, 18, 18), Vec3(82, 82, 82)};
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    ProjectOptions near, far;
    near.max_distance = 0.5;   // some points too far: they fail, the batch must fail them too
    long found = 0, missed = 0;
    for (int round = 0; round < 300; ++round) {
        const std::size_t n = 1 + std::size_t(round % 64);   // up to the most they take (the mapping field sampled 16 at a time)
        Vec3 X[64];
        const ProjectOptions* po[64];
        for (std::size_t l = 0; l < n; ++l) {
            const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
            X[l] = Vec3(50, 50, 50) + (30 + 2 * u(rng)) * d;
            po[l] = rng() % 3 == 0 ? &near : &far;
        }
        const std::span<const Vec3> xs(X, n);
        const std::span<const ProjectOptions* const> ps(po, n);
        std::optional<Vec3> P[64];
        project_to_level(f, m.iso, xs, ps, std::span(P, n));
        for (const Field* mf : {static_cast<const Field*>(nullptr), &sf}) {
            std::optional<SurfaceSample> q[64];
            mapping_samples(ls, mf, box, xs, ps, std::span(q, n));
            for (std::size_t l = 0; l < n; ++l) {
                const std::optional<Vec3> one = project_to_level(f, m.iso, X[l], *po[l]);
                REQUIRE(bool(one) == bool(P[l]));
                const std::optional<SurfaceFrame> fr = mapping_frame(ls, mf, box, X[l], *po[l]);
                REQUIRE(bool(fr) == bool(q[l]));
                if (!fr) {
                    ++missed;
                    continue;
                }
                ++found;
                for (int c = 0; c < 3; ++c) CHECK(same_bits((*P[l])[c], (*one)[c]));
                const SurfaceFrame g = frame_from_sample(q[l]->P, q[l]->s, ls.inside);
                for (int c = 0; c < 3; ++c) {
                    CHECK(same_bits(g.P[c], fr->P[c]));
                    CHECK(same_bits(g.N[c], fr->N[c]));
                    CHECK(same_bits(g.dN1[c], fr->dN1[c]));
                    CHECK(same_bits(g.dN2[c], fr->dN2[c]));
                }
            }
        }
    }
    CHECK(found > 10000);
    CHECK(missed > 1000);
}
