// MATH.md §2-5 in four lanes: the kernels of core/mapping_kernel.h instantiated with lanes::D4.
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
    // The field samples, lane by lane (unused lanes repeat the first point; lanes with a frame
    // get a harmless stand-in, replaced below).
    D4 P[3], g[3], H[3][3];
    for (std::size_t l = 0; l < map_lanes_width; ++l) {
        const LanePoint& q = in[l < n ? l : 0];
        if (!p.box.contains(q.P, slack)) wall_hit(p.box, q.P, Vec3::UnitZ());   // says which point, and stops
        for (int c = 0; c < 3; ++c) P[c][l] = q.P[c];
        const bool own = q.sample != nullptr;
        for (int c = 0; c < 3; ++c) g[c][l] = own ? q.sample->grad[c] : (c == 2 ? 1.0 : 0.0);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) H[i][j][l] = own ? q.sample->hess(i, j) : 0.0;
    }
    kernel::FrameOut<D4> f;
    kernel::frame(g, H, inside == Inside::greater ? 1.0 : -1.0, f);
    for (std::size_t l = 0; l < n; ++l) {
        if (in[l].sample) {
            HOMOTEX_CHECK(g[0][l] * g[0][l] + g[1][l] * g[1][l] + g[2][l] * g[2][l] > 0, "zero gradient at a surface point");
            continue;
        }
        HOMOTEX_CHECK(in[l].frame, "map_lanes: a point without a frame");
        Vec3 T1, T2, D1, D2;
        orthonormal_tangents(*in[l].frame, T1, T2, D1, D2);
        for (int c = 0; c < 3; ++c) {
            f.N[c][l] = in[l].frame->N[c];
            f.T1[c][l] = T1[c];
            f.T2[c][l] = T2[c];
            f.dN1[c][l] = D1[c];
            f.dN2[c][l] = D2[c];
        }
    }
    for (std::size_t l = n; l < map_lanes_width; ++l)
        for (int c = 0; c < 3; ++c) {
            f.N[c][l] = f.N[c][0];
            f.T1[c][l] = f.T1[c][0];
            f.T2[c][l] = f.T2[c][0];
            f.dN1[c][l] = f.dN1[c][0];
            f.dN2[c][l] = f.dN2[c][0];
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

}  // namespace homotex
