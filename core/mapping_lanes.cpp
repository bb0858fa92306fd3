// docs/mapping.md §2-5 in four lanes: the kernels of core/mapping_kernel.h instantiated with lanes::D4.
#include "core/mapping_lanes.h"

#include "core/error.h"
#include "core/homotopy.h"
#include "core/mapping_kernel.h"

#include <cmath>
#include <string>

namespace homotex {

void map_lanes(std::span<const LanePoint> in, Inside inside, const MappingParams& p, std::span<Vec2> uv)
{
    using lanes::D4;
    const std::size_t n = in.size();
    HOMOTEX_CHECK(n <= map_lanes_width && uv.size() == n, "map_lanes: " + std::to_string(n) + " points");
    HOMOTEX_CHECK(p.kind == MappingKind::homotopy, "map_lanes: homotopy only");
    HOMOTEX_CHECK(p.density > 0, "density must be positive");
    if (n == 0) return;
    const double slack = 1e-9 * p.box.size().maxCoeff();
    // Lanes past n repeat the first point; lanes with a frame get a stand-in sample (a valid one,
    // its frame replaced below). The vectors are built from numbers in registers: written lane
    // by lane into memory and read back whole, each would wait for its four parts.
    static const FieldSample stand_in{0, Vec3::UnitZ(), Mat3::Zero()};
    const LanePoint* q[map_lanes_width];
    const FieldSample* s[map_lanes_width];
    for (std::size_t l = 0; l < map_lanes_width; ++l) {
        q[l] = &in[l < n ? l : 0];
        if (!p.box.contains(q[l]->P, slack)) wall_hit(p.box, q[l]->P, Vec3::UnitZ());   // says which point, and stops
        s[l] = q[l]->sample ? q[l]->sample : &stand_in;
        if (q[l]->sample)
            HOMOTEX_CHECK(q[l]->sample->grad.squaredNorm() > 0, "zero gradient at a surface point");
        else
            HOMOTEX_CHECK(q[l]->frame, "map_lanes: a point without a frame");
    }
    static_assert(map_lanes_width == 4);
    auto lanes_of = [](auto get) { return D4{get(0), get(1), get(2), get(3)}; };
    D4 P[3], g[3], H[3][3];
    for (int c = 0; c < 3; ++c) {
        P[c] = lanes_of([&](int l) { return q[l]->P[c]; });
        g[c] = lanes_of([&](int l) { return s[l]->grad[c]; });
        for (int k = 0; k < 3; ++k) H[c][k] = lanes_of([&](int l) { return s[l]->hess(c, k); });
    }
    kernel::FrameOut<D4> f;
    kernel::frame(g, H, inside == Inside::greater ? 1.0 : -1.0, f);
    // Frames given as such (the triangle's plane, patches): theirs, orthonormalised as wall_ratios does.
    bool given = false;
    Vec3 T[4][map_lanes_width];
    lanes::M4 mask{};
    for (std::size_t l = 0; l < map_lanes_width; ++l) {
        if (q[l]->sample) continue;
        given = true;
        mask[l] = -1;
        orthonormal_tangents(*q[l]->frame, T[0][l], T[1][l], T[2][l], T[3][l]);
    }
    if (given) {
        auto pick = [&](D4& v, auto get) { v = lanes::select(mask, lanes_of([&](int l) { return q[l]->sample ? 0.0 : get(l); }), v); };
        for (int c = 0; c < 3; ++c) {
            pick(f.N[c], [&](int l) { return q[l]->frame->N[c]; });
            pick(f.T1[c], [&](int l) { return T[0][l][c]; });
            pick(f.T2[c], [&](int l) { return T[1][l][c]; });
            pick(f.dN1[c], [&](int l) { return T[2][l][c]; });
            pick(f.dN2[c], [&](int l) { return T[3][l][c]; });
        }
    }
    const double lo[3] = {p.box.lo.x(), p.box.lo.y(), p.box.lo.z()}, hi[3] = {p.box.hi.x(), p.box.hi.y(), p.box.hi.z()};
    kernel::WallOut<D4> w;
    kernel::wall(lo, hi, P, f.N, w);
    kernel::RatiosOut<D4> r;
    kernel::ratios(lo, hi, w, f.N, f.T1, f.T2, f.dN1, f.dN2, p.density, p.eps, r);
    for (std::size_t l = 0; l < map_lanes_width; ++l) {
        if (!std::isfinite(w.best[l])) wall_hit(p.box, in[l < n ? l : 0].P, Vec3::Zero());   // "zero normal"
        for (int k = 0; k < 2; ++k)
            if (!(std::isfinite(r.S[k][l]) && r.S[k][l] >= 0)) homotopy(0, r.S[k][l]);   // says S, and stops
    }
    const D4 hx = kernel::homotopy(w.w[0], r.S[0]), hy = kernel::homotopy(w.w[1], r.S[1]);
    for (std::size_t l = 0; l < n; ++l) uv[l] = Vec2(hx[l], hy[l]);
}

}   // namespace homotex
