// Grid counts are variables, two per patch (along u, along v); a join makes the variables of its two
// sides one (union-find). Vertices are welded the same way: a join's k-th grid vertex on one side
// is the other side's (N - k)-th, and a pole's vertices are one.
#include "extract/tessellate.h"

#include "core/error.h"
#include "core/mesh_util.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

namespace homotex {

namespace {

// The grid variable a side's count is: 2 p along u (sides 0 and 2), 2 p + 1 along v (1 and 3).
std::size_t side_var(const PatchSide& s) { return 2 * std::size_t(s.patch) + (s.side % 2 == 0 ? 0 : 1); }

// Grid vertex (i, j) of a side's k-th vertex in its counter-clockwise order.
std::array<int, 2> side_vertex(int side, int k, int nu, int nv)
{
    switch (side) {
    case 0: return {k, 0};
    case 1: return {nu, k};
    case 2: return {nu - k, nv};
    default: return {0, nv - k};
    }
}

// Largest deviation along u-edges, v-edges and inside the cells of patch p's nu x nv grid.
std::array<double, 3> grid_error(const BezierPatch& p, int nu, int nv)
{
    auto S = [&](double u, double v) { return evaluate(p, u, v).S; };
    std::vector<Vec3> g(std::size_t(nu + 1) * std::size_t(nv + 1));
    for (int i = 0; i <= nu; ++i)
        for (int j = 0; j <= nv; ++j) g[std::size_t(i) * std::size_t(nv + 1) + std::size_t(j)] = S(double(i) / nu, double(j) / nv);
    auto G = [&](int i, int j) { return g[std::size_t(i) * std::size_t(nv + 1) + std::size_t(j)]; };
    std::array<double, 3> e{0, 0, 0};
    const double du = 1.0 / nu, dv = 1.0 / nv;
    for (int i = 0; i <= nu; ++i)
        for (int j = 0; j <= nv; ++j) {
            if (i < nu) e[0] = std::max(e[0], (S((i + 0.5) * du, j * dv) - 0.5 * (G(i, j) + G(i + 1, j))).norm());
            if (j < nv) e[1] = std::max(e[1], (S(i * du, (j + 0.5) * dv) - 0.5 * (G(i, j) + G(i, j + 1))).norm());
            if (i < nu && j < nv) {
                const Vec3 a = G(i, j), b = G(i + 1, j), c = G(i + 1, j + 1), d = G(i, j + 1);
                e[2] = std::max({e[2], (S((i + 0.5) * du, (j + 0.5) * dv) - 0.5 * (a + c)).norm(),
                                 (S((i + 2.0 / 3) * du, (j + 1.0 / 3) * dv) - (a + b + c) / 3).norm(),
                                 (S((i + 1.0 / 3) * du, (j + 2.0 / 3) * dv) - (a + c + d) / 3).norm()});
            }
        }
    return e;
}

}   // namespace

PatchMesh tessellate(const std::vector<BezierPatch>& patches, const PatchTopology& topo, const TessellateOptions& opt, const std::string& source)
{
    HOMOTEX_CHECK(opt.max_error > 0, "max_error");
    const std::size_t np = patches.size();
    UnionFind vars(2 * np);
    for (const PatchJoin& j : topo.joins) vars.unite(side_var(j.a), side_var(j.b));

    // Counts: grow every variable until each of its patches is within the error (the error falls
    // as the square of the count, so each round aims there directly, with 10% to spare).
    std::vector<int> count(2 * np, 2);
    PatchMesh pm;
    for (int round = 0;; ++round) {
        std::vector<int> need(2 * np, 0);
        double worst = 0;
        for (std::size_t p = 0; p < np; ++p) {
            const int nu = count[vars.find(2 * p)], nv = count[vars.find(2 * p + 1)];
            const std::array<double, 3> e = grid_error(patches[p], nu, nv);
            auto grow = [&](int n, double err) { return err <= opt.max_error ? n : std::max(n + 1, int(std::ceil(n * std::sqrt(err / opt.max_error) * 1.1))); };
            need[vars.find(2 * p)] = std::max(need[vars.find(2 * p)], grow(nu, std::max(e[0], e[2])));
            need[vars.find(2 * p + 1)] = std::max(need[vars.find(2 * p + 1)], grow(nv, std::max(e[1], e[2])));
            worst = std::max({worst, e[0], e[1], e[2]});
        }
        bool changed = false;
        for (std::size_t v = 0; v < 2 * np; ++v)
            if (vars.find(v) == v && need[v] > count[v]) {
                if (need[v] > opt.max_segments) {
                    std::ostringstream s;
                    s << "patch " << v / 2 + 1 << " needs more than " << opt.max_segments << " segments along " << (v % 2 ? "v" : "u")
                      << " to stay within a chordal error of " << opt.max_error << "; raise --max-error";
                    throw InputError(source, s.str());
                }
                count[v] = need[v];
                changed = true;
            }
        if (!changed) {
            pm.max_error = worst;
            break;
        }
        HOMOTEX_CHECK(round < 64, "tessellation counts did not settle");
    }

    // Grid vertices, welded across joins and poles.
    std::vector<std::size_t> offset(np + 1, 0);
    pm.segments.resize(np);
    for (std::size_t p = 0; p < np; ++p) {
        pm.segments[p] = {count[vars.find(2 * p)], count[vars.find(2 * p + 1)]};
        offset[p + 1] = offset[p] + std::size_t(pm.segments[p][0] + 1) * std::size_t(pm.segments[p][1] + 1);
    }
    auto id = [&](std::size_t p, int i, int j) { return offset[p] + std::size_t(i) * std::size_t(pm.segments[p][1] + 1) + std::size_t(j); };
    auto side_length = [&](const PatchSide& s) { return s.side % 2 == 0 ? pm.segments[std::size_t(s.patch)][0] : pm.segments[std::size_t(s.patch)][1]; };
    UnionFind weld(offset[np]);
    for (const PatchJoin& j : topo.joins) {
        const int n = side_length(j.a);
        HOMOTEX_CHECK(n == side_length(j.b), "join counts differ");
        for (int k = 0; k <= n; ++k) {
            const auto va = side_vertex(j.a.side, k, pm.segments[std::size_t(j.a.patch)][0], pm.segments[std::size_t(j.a.patch)][1]);
            const auto vb = side_vertex(j.b.side, n - k, pm.segments[std::size_t(j.b.patch)][0], pm.segments[std::size_t(j.b.patch)][1]);
            weld.unite(id(std::size_t(j.a.patch), va[0], va[1]), id(std::size_t(j.b.patch), vb[0], vb[1]));
        }
    }
    for (const PatchSide& s : topo.poles) {
        const int n = side_length(s);
        const auto first = side_vertex(s.side, 0, pm.segments[std::size_t(s.patch)][0], pm.segments[std::size_t(s.patch)][1]);
        for (int k = 1; k <= n; ++k) {
            const auto v = side_vertex(s.side, k, pm.segments[std::size_t(s.patch)][0], pm.segments[std::size_t(s.patch)][1]);
            weld.unite(id(std::size_t(s.patch), first[0], first[1]), id(std::size_t(s.patch), v[0], v[1]));
        }
    }

    // Mesh vertices in the order of their representatives; position from the representative,
    // normal the mean of every patch's normal there.
    std::vector<std::uint32_t> index(offset[np], UINT32_MAX);
    std::vector<Vec3> normal_sum;
    for (std::size_t p = 0; p < np; ++p)
        for (int i = 0; i <= pm.segments[p][0]; ++i)
            for (int j = 0; j <= pm.segments[p][1]; ++j) {
                const std::size_t r = weld.find(id(p, i, j));
                const double u = double(i) / pm.segments[p][0], v = double(j) / pm.segments[p][1];
                if (index[r] == UINT32_MAX) {
                    index[r] = std::uint32_t(pm.mesh.vertex_count());
                    const Vec3 s = evaluate(patches[p], u, v).S;
                    for (int k = 0; k < 3; ++k) pm.mesh.positions.push_back(float(s[k]));
                    normal_sum.push_back(Vec3::Zero());
                }
                if (const auto f = patch_frame(patches[p], u, v)) normal_sum[index[r]] += f->N;
            }
    for (const Vec3& s : normal_sum) {
        const Vec3 n = s.norm() > 0 ? Vec3(s.normalized()) : Vec3::UnitZ();
        for (int k = 0; k < 3; ++k) pm.mesh.normals.push_back(float(n[k]));
    }

    // Two triangles a cell, counter-clockwise in (u, v) and so about Su x Sv; those a pole
    // collapsed are left out.
    for (std::size_t p = 0; p < np; ++p) {
        const int nu = pm.segments[p][0], nv = pm.segments[p][1];
        for (int i = 0; i < nu; ++i)
            for (int j = 0; j < nv; ++j) {
                const int corner[2][3][2] = {{{i, j}, {i + 1, j}, {i + 1, j + 1}}, {{i, j}, {i + 1, j + 1}, {i, j + 1}}};
                for (const auto& tri : corner) {
                    std::uint32_t v[3];
                    for (int k = 0; k < 3; ++k) v[k] = index[weld.find(id(p, tri[k][0], tri[k][1]))];
                    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;
                    for (int k = 0; k < 3; ++k) {
                        pm.mesh.indices.push_back(v[k]);
                        pm.params.push_back(float(double(tri[k][0]) / nu));
                        pm.params.push_back(float(double(tri[k][1]) / nv));
                    }
                    pm.patch.push_back(std::uint32_t(p));
                }
            }
    }
    return pm;
}

}   // namespace homotex
