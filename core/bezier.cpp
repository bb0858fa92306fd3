#include "core/bezier.h"

#include "core/error.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace homotex {

namespace {

// The Bernstein polynomials of degree d >= 0 at t, by the triangle: out[0 .. d].
void basis(int d, double t, double* out)
{
    out[0] = 1;
    for (int k = 1; k <= d; ++k) {
        out[k] = t * out[k - 1];
        for (int i = k - 1; i > 0; --i) out[i] = (1 - t) * out[i] + t * out[i - 1];
        out[0] *= 1 - t;
    }
}

// Degree n at t with first and second derivatives:
// B' = n (B^{n-1}_{i-1} - B^{n-1}_i), B'' = n (n - 1) (B^{n-2}_{i-2} - 2 B^{n-2}_{i-1} + B^{n-2}_i).
void bernstein(int n, double t, double* B, double* dB, double* ddB)
{
    double b1[9] = {}, b2[9] = {};
    basis(n, t, B);
    basis(n - 1, t, b1);
    if (n >= 2) basis(n - 2, t, b2);
    auto at = [](const double* b, int deg, int i) { return i >= 0 && i <= deg ? b[i] : 0.0; };
    for (int i = 0; i <= n; ++i) {
        dB[i] = n * (at(b1, n - 1, i - 1) - at(b1, n - 1, i));
        ddB[i] = n >= 2 ? n * (n - 1) * (at(b2, n - 2, i - 2) - 2 * at(b2, n - 2, i - 1) + at(b2, n - 2, i)) : 0.0;
    }
}

}   // namespace

PatchPoint evaluate(const BezierPatch& p, double u, double v)
{
    double Bu[8], dBu[8], ddBu[8], Bv[8], dBv[8], ddBv[8];
    bernstein(p.n, u, Bu, dBu, ddBu);
    bernstein(p.m, v, Bv, dBv, ddBv);
    PatchPoint r{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    for (int i = 0; i <= p.n; ++i)
        for (int j = 0; j <= p.m; ++j) {
            const Vec3& c = p.at(i, j);
            r.S += Bu[i] * Bv[j] * c;
            r.Su += dBu[i] * Bv[j] * c;
            r.Sv += Bu[i] * dBv[j] * c;
            r.Suu += ddBu[i] * Bv[j] * c;
            r.Suv += dBu[i] * dBv[j] * c;
            r.Svv += Bu[i] * ddBv[j] * c;
        }
    return r;
}

Vec3 de_casteljau(const BezierPatch& p, double u, double v)
{
    // Along v for every row i, then along u.
    std::vector<Vec3> col(std::size_t(p.n + 1));
    for (int i = 0; i <= p.n; ++i) {
        std::vector<Vec3> q(std::size_t(p.m + 1));
        for (int j = 0; j <= p.m; ++j) q[std::size_t(j)] = p.at(i, j);
        for (int k = p.m; k > 0; --k)
            for (int j = 0; j < k; ++j) q[std::size_t(j)] = (1 - v) * q[std::size_t(j)] + v * q[std::size_t(j + 1)];
        col[std::size_t(i)] = q[0];
    }
    for (int k = p.n; k > 0; --k)
        for (int i = 0; i < k; ++i) col[std::size_t(i)] = (1 - u) * col[std::size_t(i)] + u * col[std::size_t(i + 1)];
    return col[0];
}

namespace {
std::optional<SurfaceFrame> regular_frame(const PatchPoint& q)
{
    const Vec3 n = q.Su.cross(q.Sv);
    const double len = n.norm();
    const double scale = q.Su.norm() * q.Sv.norm();
    if (!(len > 1e-10 * scale) || !(len > 0)) return std::nullopt;
    const Vec3 N = n / len;
    const Mat3 proj = Mat3::Identity() - N * N.transpose();
    const Vec3 Nu = proj * (q.Suu.cross(q.Sv) + q.Su.cross(q.Suv)) / len;
    const Vec3 Nv = proj * (q.Suv.cross(q.Sv) + q.Su.cross(q.Svv)) / len;
    return frame_from_tangents(q.S, q.Su, q.Sv, Nu, Nv);
}
}   // namespace

std::optional<SurfaceFrame> patch_frame(const BezierPatch& p, double u, double v)
{
    const PatchPoint q = evaluate(p, u, v);
    if (auto f = regular_frame(q)) return f;
    // The limit towards the patch's inside.
    const double uu = u + 1e-6 * (0.5 - u) / std::max(1e-12, std::abs(0.5 - u)), vv = v + 1e-6 * (0.5 - v) / std::max(1e-12, std::abs(0.5 - v));
    auto f = regular_frame(evaluate(p, uu, vv));
    if (f) f->P = q.S;
    return f;
}

Box control_box(const std::vector<BezierPatch>& patches)
{
    Box b{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
    for (const BezierPatch& p : patches)
        for (const Vec3& q : p.P) b.lo = b.lo.cwiseMin(q), b.hi = b.hi.cwiseMax(q);
    return b;
}

std::vector<BezierPatch> read_bpt(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot open");
    return parse_bpt(in, path);
}

std::vector<BezierPatch> parse_bpt(std::istream& in, const std::string& path)
{
    int line_no = 0;
    // The next line with content, split into numbers (commas as spaces).
    auto next = [&](const char* what) {
        std::string line;
        while (std::getline(in, line)) {
            ++line_no;
            const std::size_t hash = line.find('#');
            if (hash != std::string::npos) line.resize(hash);
            for (char& c : line)
                if (c == ',') c = ' ';
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            std::istringstream s(line);
            std::vector<double> v;
            std::string tok;
            while (s >> tok) {
                char* end = nullptr;
                const double x = std::strtod(tok.c_str(), &end);
                if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
                    throw InputError(path, "line " + std::to_string(line_no) + ": '" + tok + "' is not a number");
                v.push_back(x);
            }
            return v;
        }
        throw InputError(path, "line " + std::to_string(line_no + 1) + ": the file ends where " + std::string(what) + " should be");
    };
    auto whole = [&](double x) { return x == std::floor(x) && std::abs(x) < 1e9; };
    const std::vector<double> head = next("the number of patches");
    if (head.size() != 1 || !whole(head[0]) || head[0] < 1)
        throw InputError(path, "line " + std::to_string(line_no) + ": expected the number of patches (a whole number of at least 1)");
    const int count = int(head[0]);
    std::vector<BezierPatch> out;
    for (int k = 0; k < count; ++k) {
        const std::vector<double> deg = next(("patch " + std::to_string(k + 1) + "'s degrees").c_str());
        if (deg.size() != 2 || !whole(deg[0]) || !whole(deg[1]))
            throw InputError(path, "line " + std::to_string(line_no) + ": expected patch " + std::to_string(k + 1) + "'s degrees \"n m\"");
        if (deg[0] < 1 || deg[0] > 7 || deg[1] < 1 || deg[1] > 7)
            throw InputError(
                path, "line " + std::to_string(line_no) + ": degrees must be 1 .. 7, got " + std::to_string(int(deg[0])) + " " + std::to_string(int(deg[1])));
        BezierPatch p;
        p.n = int(deg[0]), p.m = int(deg[1]);
        const int pts = (p.n + 1) * (p.m + 1);
        for (int c = 0; c < pts; ++c) {
            const std::vector<double> xyz = next(("control point " + std::to_string(c + 1) + " of patch " + std::to_string(k + 1)).c_str());
            if (xyz.size() != 3)
                throw InputError(path,
                                 "line " + std::to_string(line_no) + ": expected 3 numbers (control point " + std::to_string(c + 1) + " of " +
                                     std::to_string(pts) + " of patch " + std::to_string(k + 1) + "), got " + std::to_string(xyz.size()));
            p.P.emplace_back(xyz[0], xyz[1], xyz[2]);
        }
        out.push_back(std::move(p));
    }
    std::string rest;
    while (std::getline(in, rest)) {
        ++line_no;
        const std::size_t hash = rest.find('#');
        if (hash != std::string::npos) rest.resize(hash);
        if (rest.find_first_not_of(" \t\r") != std::string::npos)
            throw InputError(path, "line " + std::to_string(line_no) + ": more data after the " + std::to_string(count) + " patches the file announced");
    }
    return out;
}

}   // namespace homotex
