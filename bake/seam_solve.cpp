#include "bake/seam_solve.h"

#include "bake/atlas_quality.h"
#include "core/error.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdint>

namespace homotex {

namespace {

// The pages' texels numbered in one range (page after page, row-major).
struct PageGrid {
    std::vector<std::array<int, 2>> size;   // per page: width, height
    std::vector<std::uint32_t> offset;   // per page: its first texel's id; then the total
    std::uint32_t id(int page, int x, int y) const
    {
        return offset[std::size_t(page)] + std::uint32_t(y) * std::uint32_t(size[std::size_t(page)][0]) + std::uint32_t(x);
    }
    std::size_t page_of(std::uint32_t t) const { return std::size_t(std::upper_bound(offset.begin(), offset.end(), t) - offset.begin() - 1); }
};

// One texel's weight in a row: the coefficient of its value in A's lookup minus B's.
struct Term {
    std::uint32_t texel;   // page texel id, later its index among the unknowns
    float coef;
};

// The terms of a bilinear lookup at page position (x, y) (texel centres at i + 0.5, edges
// clamped), times `sign`.
void lookup_terms(const PageGrid& g, int page, double x, double y, float sign, std::vector<Term>& out)
{
    const auto& sz = g.size[std::size_t(page)];
    x = std::clamp(x - 0.5, 0.0, double(sz[0] - 1));
    y = std::clamp(y - 0.5, 0.0, double(sz[1] - 1));
    const int x0 = std::min(int(x), sz[0] - 1), y0 = std::min(int(y), sz[1] - 1);
    const int x1 = std::min(x0 + 1, sz[0] - 1), y1 = std::min(y0 + 1, sz[1] - 1);
    const double fx = x - x0, fy = y - y0;
    out.push_back({g.id(page, x0, y0), sign * float((1 - fx) * (1 - fy))});
    out.push_back({g.id(page, x1, y0), sign * float(fx * (1 - fy))});
    out.push_back({g.id(page, x0, y1), sign * float((1 - fx) * fy)});
    out.push_back({g.id(page, x1, y1), sign * float(fx * fy)});
}

// Where a segment p0 + f (p1 - p0), f in (0, 1), crosses the lines between texel centres (the
// bilinear lookup's cells), appended to f.
void cell_crossings(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, std::vector<double>& f)
{
    for (int ax = 0; ax < 2; ++ax) {
        const double a = p0[ax] - 0.5, b = p1[ax] - 0.5;
        if (a == b) continue;
        for (double k = std::floor(std::min(a, b)) + 1; k < std::max(a, b); k += 1) f.push_back((k - a) / (b - a));
    }
}

// An edge's share of the seam energy's rows, a sparse matrix by rows: row r is sqrt(weight) times
// A's lookup minus B's at one quadrature point.
struct Rows {
    std::vector<std::uint32_t> end;   // terms of row r: [end[r - 1], end[r])
    std::vector<Term> terms;
    std::vector<float> weight;   // per row and channel: the squared slope of the sRGB encoding at the row's colour (1: linear light)
};

// An edge's rows: the integral along the edge of (A's lookup - B's)^2 by quadrature: between the
// points where either side enters another bilinear cell the difference is a quadratic in the
// edge's parameter, its square a quartic, which 2-point Gauss-Legendre quadrature per piece
// integrates nearly exactly (exactly to cubics; 3 points are exact and cost half as much again: on
// the head's checker p99 9.65 against 9.78 with 2). Weighted by the edge's length in page texels.
void edge_rows(const SeamEdge& e, const PageGrid& g, Rows& out)
{
    static constexpr double gx[2] = {0.5 - 0.5 / 1.7320508075688772, 0.5 + 0.5 / 1.7320508075688772}, gw[2] = {0.5, 0.5};
    const double len = std::max((e.a1 - e.a0).norm(), (e.b1 - e.b0).norm());
    std::vector<Term> row;
    std::vector<double> cuts{0.0, 1.0};
    cell_crossings(e.a0, e.a1, cuts);
    cell_crossings(e.b0, e.b1, cuts);
    std::sort(cuts.begin(), cuts.end());
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
        const double f0 = cuts[i], f1 = cuts[i + 1];
        if (!(f1 - f0 > 1e-9)) continue;
        for (int q = 0; q < 2; ++q) {
            const double f = f0 + gx[q] * (f1 - f0);
            const float w = float(std::sqrt(gw[q] * (f1 - f0) * len));
            const Eigen::Vector2d a = e.a0 + f * (e.a1 - e.a0), b = e.b0 + f * (e.b1 - e.b0);
            row.clear();
            lookup_terms(g, e.pa, a.x(), a.y(), w, row);
            lookup_terms(g, e.pb, b.x(), b.y(), -w, row);
            std::sort(row.begin(), row.end(), [](const Term& p, const Term& q) { return p.texel < q.texel; });
            const std::size_t start = out.terms.size();
            for (const Term& t : row) {
                if (out.terms.size() > start && out.terms.back().texel == t.texel)
                    out.terms.back().coef += t.coef;
                else
                    out.terms.push_back(t);
            }
            out.terms.erase(
                std::remove_if(out.terms.begin() + std::ptrdiff_t(start), out.terms.end(), [&](const Term& t) { return std::abs(t.coef) < 1e-9f * w; }),
                out.terms.end());
            if (out.terms.size() > start) out.end.push_back(std::uint32_t(out.terms.size()));
        }
    }
}

// The slope of the sRGB encoding (linear_to_srgb) at linear value l >= 0.
double srgb_slope(double l) { return l <= 0.0031308 ? 12.92 : 1.055 / 2.4 * std::pow(l, 1 / 2.4 - 1); }

// The channels that are colour (sRGB): grey, or red, green and blue; the rest is alpha.
constexpr int colour_channels(int channels) { return channels >= 3 ? 3 : 1; }

// Sums over fixed chunks of [0, n), joined in order: the same bits at any thread count.
template <class F>
std::array<double, 4> chunked_sum(std::size_t n, const F& f)
{
    constexpr std::size_t chunk = 16384;
    const std::size_t nchunks = (n + chunk - 1) / chunk;
    std::vector<std::array<double, 4>> part(nchunks);
    tbb::parallel_for(std::size_t(0), nchunks, [&](std::size_t k) {
        std::array<double, 4> s{};
        for (std::size_t i = k * chunk; i < std::min(n, (k + 1) * chunk); ++i) f(i, s);
        part[k] = s;
    });
    std::array<double, 4> sum{};
    for (const auto& p : part)
        for (int c = 0; c < 4; ++c) sum[std::size_t(c)] += p[std::size_t(c)];
    return sum;
}

// The pages' texels numbered in one range.
PageGrid page_grid(const std::vector<Image>& pages)
{
    PageGrid g;
    g.offset.push_back(0);
    for (const Image& p : pages) {
        g.size.push_back({p.width, p.height});
        HOMOTEX_CHECK(std::uint64_t(g.offset.back()) + std::uint64_t(p.width) * std::uint64_t(p.height) < (std::uint64_t(1) << 32),
                      "solve_seams: pages past 2^32 texels");
        g.offset.push_back(g.offset.back() + std::uint32_t(p.width) * std::uint32_t(p.height));
    }
    return g;
}

// The unknowns: the texels some row reads (found by a bit per page texel, each one's rank among
// them the set bits before it), numbered in the order the rows first read them, so that an
// edge's unknowns lie together in memory. Rewrites every term's texel to its unknown; returns
// each unknown's page texel id.
std::vector<std::uint32_t> number_unknowns(std::vector<Rows>& rows, std::size_t total)
{
    const std::size_t words = (total + 63) / 64;
    std::vector<std::uint64_t> bits(words, 0);
    tbb::parallel_for(std::size_t(0), rows.size(), [&](std::size_t e) {
        for (const Term& term : rows[e].terms) {
            const std::uint32_t t = term.texel;
            std::atomic_ref<std::uint64_t>(bits[t / 64]).fetch_or(std::uint64_t(1) << (t % 64), std::memory_order_relaxed);
        }
    });
    std::vector<std::uint32_t> before(words + 1, 0);
    for (std::size_t w = 0; w < words; ++w) before[w + 1] = before[w] + std::uint32_t(std::popcount(bits[w]));
    const std::size_t n = before[words];
    auto rank = [&](std::uint32_t t) { return before[t / 64] + std::uint32_t(std::popcount(bits[t / 64] & ((std::uint64_t(1) << (t % 64)) - 1))); };
    std::vector<std::uint32_t> texel_of(n);
    constexpr std::uint32_t unset = ~std::uint32_t(0);
    std::vector<std::uint32_t> order(n, unset);   // rank -> unknown
    std::uint32_t next = 0;
    for (Rows& er : rows)
        for (Term& t : er.terms) {
            std::uint32_t& u = order[rank(t.texel)];
            if (u == unset) texel_of[next] = t.texel, u = next++;
            t.texel = u;
        }
    return texel_of;
}

// The edges in colours: each edge in order takes the first colour no earlier edge sharing an
// unknown with it has (64 at most; edges past them form one more group, run on one thread). A
// colour's edges touch disjoint unknowns, so they add into shared sums in parallel, each sum's
// terms in the same order at any thread count.
struct EdgeColours {
    std::vector<std::vector<std::uint32_t>> colour = std::vector<std::vector<std::uint32_t>>(65);

    // edge(e) for every edge, colour by colour.
    template <class F>
    void each(const F& edge) const
    {
        for (std::size_t c = 0; c < 64; ++c) tbb::parallel_for(std::size_t(0), colour[c].size(), [&](std::size_t k) { edge(colour[c][k]); });
        for (const std::uint32_t e : colour[64]) edge(e);
    }
};

EdgeColours colour_edges(const std::vector<Rows>& rows, std::size_t n)
{
    EdgeColours ec;
    std::vector<std::uint64_t> used(n, 0);
    for (std::size_t e = 0; e < rows.size(); ++e) {
        std::uint64_t taken = 0;
        for (const Term& t : rows[e].terms) taken |= used[t.texel];
        const int c = taken == ~std::uint64_t(0) ? 64 : std::countr_one(taken);
        ec.colour[std::size_t(c)].push_back(std::uint32_t(e));
        if (c < 64)
            for (const Term& t : rows[e].terms) used[t.texel] |= std::uint64_t(1) << c;
    }
    return ec;
}

// Each row's channels weighed by the squared slope of the sRGB encoding at the colour the row
// reads (the mean of its texels' evaluated values x0, each by its coefficient's size): the
// difference a viewer sees is in encoded levels, 12.9 times the linear difference near black and
// 0.44 times near white (on the head's checker, p99 10.3 -> 5.7 at the same cost). Alpha weighs 1.
template <int C>
void weigh_rows(std::vector<Rows>& rows, const std::vector<float>& x0)
{
    tbb::parallel_for(std::size_t(0), rows.size(), [&](std::size_t e) {
        Rows& er = rows[e];
        er.weight.assign(er.end.size() * C, 1.f);
        std::uint32_t k0 = 0;
        for (std::size_t r = 0; r < er.end.size(); ++r) {
            double sum[C] = {}, mass = 0;
            for (std::uint32_t k = k0; k < er.end[r]; ++k) {
                const double a = std::abs(er.terms[k].coef);
                mass += a;
                for (int c = 0; c < C; ++c) sum[c] += a * x0[std::size_t(er.terms[k].texel) * C + std::size_t(c)];
            }
            for (int c = 0; c < colour_channels(C); ++c) {
                const double l = std::max(sum[c] / std::max(mass, 1e-30), 0.0);
                const double slope = srgb_slope(l);
                er.weight[r * C + std::size_t(c)] = float(slope * slope);
            }
            k0 = er.end[r];
        }
    });
}

// The normal equations (C^T W C + D) x = D x0 of the weighted seam integral plus the data term,
// C channels per unknown; the products go edge by edge in colours.
template <int C>
struct NormalEquations {
    const std::vector<Rows>& rows;
    const EdgeColours& colours;
    const std::vector<float>& data;   // per unknown: D's entry
    std::vector<float> diag;   // per unknown and channel: the matrix's diagonal

    NormalEquations(const std::vector<Rows>& r, const EdgeColours& ec, const std::vector<float>& d) : rows(r), colours(ec), data(d), diag(d.size() * C)
    {
        const std::size_t n = data.size();
        tbb::parallel_for(std::size_t(0), n, [&](std::size_t u) {
            for (int c = 0; c < C; ++c) diag[u * C + std::size_t(c)] = data[u];
        });
        colours.each([&](std::size_t e) {
            const Rows& er = rows[e];
            std::uint32_t k0 = 0;
            for (std::size_t r = 0; r < er.end.size(); ++r) {
                for (std::uint32_t k = k0; k < er.end[r]; ++k)
                    for (int c = 0; c < C; ++c)
                        diag[std::size_t(er.terms[k].texel) * C + std::size_t(c)] += er.terms[k].coef * er.terms[k].coef * er.weight[r * C + std::size_t(c)];
                k0 = er.end[r];
            }
        });
    }

    // out = (C^T W C + D) v on free entries, 0 on held ones: per row, its value C_r v times its
    // weight, added back to its unknowns times their coefficients.
    void times(const std::vector<float>& v, const std::vector<char>& held, std::vector<float>& out) const
    {
        const std::size_t n = data.size();
        tbb::parallel_for(std::size_t(0), n, [&](std::size_t u) {
            for (int c = 0; c < C; ++c) out[u * C + std::size_t(c)] = data[u] * v[u * C + std::size_t(c)];
        });
        colours.each([&](std::size_t e) {
            const Rows& er = rows[e];
            const Term* term = er.terms.data();
            std::uint32_t k0 = 0;
            const float* w = er.weight.data();
            for (const std::uint32_t k1 : er.end) {
                float s[C] = {};
                for (std::uint32_t k = k0; k < k1; ++k)
                    for (int c = 0; c < C; ++c) s[c] += term[k].coef * v[std::size_t(term[k].texel) * C + std::size_t(c)];
                for (int c = 0; c < C; ++c) s[c] *= w[c];
                w += C;
                for (std::uint32_t k = k0; k < k1; ++k)
                    for (int c = 0; c < C; ++c) out[std::size_t(term[k].texel) * C + std::size_t(c)] += term[k].coef * s[c];
                k0 = k1;
            }
        });
        tbb::parallel_for(std::size_t(0), n * C, [&](std::size_t i) {
            if (held[i]) out[i] = 0.f;
        });
    }
};

// Conjugate gradients on the normal equations, all channels at once (each with its own step
// lengths), Jacobi-preconditioned, from x0; then the texel channels the solution took out of
// [0, 1] held at the bound they crossed and the rest solved again, warm (bound_rounds solves in
// all). Returns the solution, clamped to [0, 1]; st's held and rounds counted.
template <int C>
std::vector<float> solve_bounded(const NormalEquations<C>& A, const std::vector<float>& x0, const SeamSolveOptions& opt, SeamSolveStats& st)
{
    const std::size_t n = A.data.size();
    const std::vector<float>& data = A.data;
    const std::vector<float>& diag = A.diag;
    auto dot = [&](const std::vector<float>& a, const std::vector<float>& b) {
        return chunked_sum(n, [&](std::size_t v, std::array<double, 4>& s) {
            for (int c = 0; c < C; ++c) s[std::size_t(c)] += double(a[v * C + std::size_t(c)]) * b[v * C + std::size_t(c)];
        });
    };
    std::vector<float> x = x0, r(n * C), z(n * C), p(n * C), q(n * C);
    std::vector<char> held(n * C, 0);
    for (int round = 0; round < opt.bound_rounds; ++round) {
        // r = D x0 - (C^T W C + D) x on free entries.
        A.times(x, held, r);
        tbb::parallel_for(std::size_t(0), n, [&](std::size_t v) {
            for (int c = 0; c < C; ++c) {
                const std::size_t i = v * C + std::size_t(c);
                r[i] = held[i] ? 0.f : data[v] * x0[i] - r[i];
                p[i] = z[i] = r[i] / diag[i];
            }
        });
        std::array<double, 4> rz = dot(r, z);
        for (int it = 0; it < opt.iterations; ++it) {
            A.times(p, held, q);
            const std::array<double, 4> pq = dot(p, q);
            std::array<float, 4> alpha{};
            for (int c = 0; c < C; ++c) alpha[std::size_t(c)] = pq[std::size_t(c)] > 0 ? float(rz[std::size_t(c)] / pq[std::size_t(c)]) : 0.f;
            tbb::parallel_for(std::size_t(0), n, [&](std::size_t v) {
                for (int c = 0; c < C; ++c) {
                    const std::size_t i = v * C + std::size_t(c);
                    x[i] += alpha[std::size_t(c)] * p[i];
                    r[i] -= alpha[std::size_t(c)] * q[i];
                    z[i] = r[i] / diag[i];
                }
            });
            const std::array<double, 4> rz1 = dot(r, z);
            std::array<float, 4> beta{};
            for (int c = 0; c < C; ++c) beta[std::size_t(c)] = rz[std::size_t(c)] > 0 ? float(rz1[std::size_t(c)] / rz[std::size_t(c)]) : 0.f;
            rz = rz1;
            tbb::parallel_for(std::size_t(0), n, [&](std::size_t v) {
                for (int c = 0; c < C; ++c) p[v * C + std::size_t(c)] = z[v * C + std::size_t(c)] + beta[std::size_t(c)] * p[v * C + std::size_t(c)];
            });
        }
        ++st.rounds;
        // Hold what left [0, 1] at the bound it crossed (in parallel: each entry its own).
        if (round + 1 == opt.bound_rounds) break;
        const std::array<double, 4> more = chunked_sum(n, [&](std::size_t v, std::array<double, 4>& s) {
            for (int c = 0; c < C; ++c) {
                const std::size_t i = v * C + std::size_t(c);
                if (!held[i] && (x[i] < -opt.bound_slack || x[i] > 1 + opt.bound_slack)) held[i] = 1, x[i] = x[i] < 0 ? 0.f : 1.f, s[0] += 1;
            }
        });
        st.held += long(more[0]);
        if (more[0] == 0) break;
    }
    for (float& v : x) v = std::clamp(v, 0.f, 1.f);
    return x;
}

template <int C>
SeamSolveStats solve(const std::vector<SeamEdge>& edges, const Atlas& atlas, std::vector<Image>& pages, const SeamSolveOptions& opt)
{
    SeamSolveStats st;
    st.seam_edges = long(edges.size());

    // 1. Every edge's rows (in parallel; each edge keeps its own), the unknowns they read, those
    // unknowns' values in linear light and their data weights (owned 1, unowned unowned_weight).
    const PageGrid g = page_grid(pages);
    std::vector<Rows> rows(edges.size());   // the products go edge by edge
    tbb::parallel_for(std::size_t(0), edges.size(), [&](std::size_t i) { edge_rows(edges[i], g, rows[i]); });
    for (const Rows& er : rows) st.rows += long(er.end.size());
    const std::vector<std::uint32_t> texel_of = number_unknowns(rows, g.offset.back());
    const std::size_t n = texel_of.size();
    st.texels = long(n);
    std::vector<float> x0(n * C), data(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t v) {
        const std::size_t p = g.page_of(texel_of[v]);
        const float* src = pages[p].pixels.data() + std::size_t(texel_of[v] - g.offset[p]) * C;
        for (int c = 0; c < C; ++c) {
            const double s = std::clamp(double(src[c]), 0.0, 1.0);
            x0[v * C + std::size_t(c)] = float(c < colour_channels(C) ? srgb_to_linear(s) : s);
        }
        data[v] = float(opt.data_weight * (atlas.owner[p][texel_of[v] - g.offset[p]] >= 0 ? 1.0 : opt.unowned_weight));
    });

    // 2. The normal equations, with the rows weighed in sRGB levels, solved within [0, 1].
    const EdgeColours colours = colour_edges(rows, n);
    weigh_rows<C>(rows, x0);
    const NormalEquations<C> A(rows, colours, data);
    const std::vector<float> x = solve_bounded<C>(A, x0, opt, st);

    // 3. The texels that moved, written back (sRGB for colour, alpha as it is); the others keep
    // their evaluated values exactly.
    std::vector<char> moved(n, 0);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t v) {
        bool changed = false;
        for (int c = 0; c < C; ++c) changed |= x[v * C + std::size_t(c)] != x0[v * C + std::size_t(c)];
        if (!changed) return;
        moved[v] = 1;
        const std::size_t pg = g.page_of(texel_of[v]);
        float* dst = pages[pg].pixels.data() + std::size_t(texel_of[v] - g.offset[pg]) * C;
        for (int c = 0; c < C; ++c) {
            const double l = x[v * C + std::size_t(c)];
            dst[c] = float(c < colour_channels(C) ? linear_to_srgb(l) : l);
        }
    });
    st.changed = long(std::count(moved.begin(), moved.end(), 1));
    return st;
}
}   // namespace

SeamSolveStats solve_seams(const Mesh& m, const Atlas& atlas, std::vector<Image>& pages, const Box* grid, const SeamSolveOptions& opt)
{
    HOMOTEX_CHECK(opt.iterations >= 0 && opt.unowned_weight > 0 && opt.data_weight > 0, "solve_seams: options");
    const std::vector<SeamEdge> edges = seam_edges(m, atlas, grid);
    if (edges.empty() || pages.empty()) return {};
    const int channels = pages[0].channels;
    for (const Image& p : pages) HOMOTEX_CHECK(p.channels == channels, "solve_seams: pages with different channel counts");
    switch (channels) {
    case 1: return solve<1>(edges, atlas, pages, opt);
    case 2: return solve<2>(edges, atlas, pages, opt);
    case 3: return solve<3>(edges, atlas, pages, opt);
    case 4: return solve<4>(edges, atlas, pages, opt);
    default: HOMOTEX_CHECK(false, "solve_seams: pages with " + std::to_string(channels) + " channels");
    }
    return {};
}

}   // namespace homotex
