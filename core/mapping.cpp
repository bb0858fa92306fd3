// docs/mapping.md §3-6 composed: exit wall and wall coordinates (§3), instance counts (§4), the homotopy
// (§5), the image lookup (§6). Paper §1.2 and §3.
#include "core/mapping.h"

#include "core/error.h"
#include "core/homotopy.h"

#include <cmath>
#include <string>

namespace homotex {

MappingKind parse_mapping(const std::string& s, const std::string& what)
{
    if (s == "homotopy") return MappingKind::homotopy;
    if (s == "envmap") return MappingKind::envmap;
    if (s == "triplanar") return MappingKind::triplanar;
    throw InputError(what, "unknown mapping '" + s + "' (use homotopy, envmap or triplanar)");
}

const char* mapping_name(MappingKind k)
{
    switch (k) {
    case MappingKind::homotopy: return "homotopy";
    case MappingKind::envmap: return "envmap";
    case MappingKind::triplanar: return "triplanar";
    }
    return "?";
}

namespace {
// The mirrored tiling 0 -> 1 -> 0 -> 1 ... at one instance per unit of x.
double mirror(double x)
{
    const double m = std::fmod(std::abs(x), 2.0);
    return m <= 1.0 ? m : 2.0 - m;
}

int dominant_axis(const Vec3& N)
{
    int d = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(N[a]) > std::abs(N[d])) d = a;
    return d;
}
}   // namespace

Vec2 triplanar_uv(const Vec3& P, int axis, double density)
{
    const int a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
    return Vec2(mirror(P[a] * density), mirror(P[b] * density));
}

MapResult map_frame(const SurfaceFrame& fr, const MappingParams& p)
{
    HOMOTEX_CHECK(p.density > 0, "density must be positive");
    MapResult r;
    if (p.kind == MappingKind::triplanar) {
        WallHit& h = r.hit;
        h.axis = dominant_axis(fr.N);
        h.sign = fr.N[h.axis] >= 0 ? 1 : -1;
        h.a = h.axis == 0 ? 1 : 0;
        h.b = h.axis == 2 ? 1 : 2;
        h.hit = fr.P;
        const Vec3 F = p.box.size();
        h.w = Vec2((fr.P[h.a] - p.box.lo[h.a]) / F[h.a], (fr.P[h.b] - p.box.lo[h.b]) / F[h.b]);
        r.uv = triplanar_uv(fr.P - p.box.lo, h.axis, p.density);
        return r;
    }
    r.hit = wall_hit(p.box, fr.P, fr.N);
    const Vec3 F = p.box.size();
    if (p.kind == MappingKind::envmap) {
        r.S = Vec2(F[r.hit.a] * p.density, F[r.hit.b] * p.density);
    } else {
        const WallRatios q = wall_ratios(p.box, r.hit, fr, p.density, p.eps);
        r.S = q.S;
        r.clamped = q.clamped;
    }
    r.uv = Vec2(homotopy(r.hit.w[0], r.S[0]), homotopy(r.hit.w[1], r.S[1]));
    return r;
}

Color shade_frame(const SurfaceFrame& fr, const MappingParams& p, const Image& pattern)
{
    if (p.kind != MappingKind::triplanar) {
        const MapResult m = map_frame(fr, p);
        return sample_pattern(pattern, m.uv[0], m.uv[1]);
    }
    Vec3 wts = fr.N.cwiseAbs().array().pow(p.triplanar_sharpness);
    wts /= wts.sum();
    Color out{0, 0, 0, 0};
    for (int axis = 0; axis < 3; ++axis) {
        if (wts[axis] == 0) continue;
        const Vec2 uv = triplanar_uv(fr.P - p.box.lo, axis, p.density);
        const Color c = sample_pattern(pattern, uv[0], uv[1]);
        for (int k = 0; k < 4; ++k) out[k] += float(wts[axis]) * c[k];
    }
    return out;
}

std::optional<SurfaceFrame> mapping_frame(const LevelSet& surface, const Field* mapping_field, const Box& box, const Vec3& X, const ProjectOptions& opt)
{
    const ProjectOptions* po = &opt;
    std::optional<SurfaceSample> q;
    mapping_samples(surface, mapping_field, box, std::span(&X, 1), std::span(&po, 1), std::span(&q, 1));
    if (!q) return std::nullopt;
    return frame_from_sample(q->P, q->s, surface.inside);
}

void mapping_samples(const LevelSet& surface, const Field* mapping_field, const Box& box, std::span<const Vec3> X, std::span<const ProjectOptions* const> opt,
                     std::span<std::optional<SurfaceSample>> out)
{
    constexpr std::size_t most = project_batch_most;
    const std::size_t n = X.size();
    HOMOTEX_CHECK(n <= most && opt.size() == n && out.size() == n, "mapping_samples: " + std::to_string(n) + " points");
    if (!mapping_field) {
        // The surface's own field: its sample where the projection converges.
        for (std::size_t l = 0; l < n; ++l) {
            out[l] = surface.sample_near(X[l], *opt[l]);
            if (out[l]) out[l]->P = out[l]->P.cwiseMax(box.lo).cwiseMin(box.hi);
        }
        return;
    }
    // Only the position comes from the surface's field (no Hessian needed there); the normal and
    // shape operator from the mapping field, or the surface's own where its gradient vanishes.
    std::optional<Vec3> P[most];
    project_to_level(surface.field, surface.iso, X, opt, std::span(P, n));
    // The mapping field's samples at the points found, 16 at a time (a FieldSample is zeroed when
    // made: an array of 64 would zero 6.7 KB on every call, a single point's included).
    Vec3 found[most];
    std::size_t at[most], m = 0;
    for (std::size_t l = 0; l < n; ++l) {
        out[l].reset();
        if (P[l]) at[m] = l, found[m++] = *P[l];
    }
    constexpr std::size_t chunk = 16;
    FieldSample s[chunk];
    for (std::size_t k0 = 0; k0 < m; k0 += chunk) {
        const std::size_t c = std::min(chunk, m - k0);
        mapping_field->sample(std::span<const Vec3>(found + k0, c), std::span(s, c));
        for (std::size_t k = 0; k < c; ++k) {
            const std::size_t l = at[k0 + k];
            out[l] = SurfaceSample{P[l]->cwiseMax(box.lo).cwiseMin(box.hi), s[k]};
        }
    }
    for (std::size_t l = 0; l < n; ++l) {
        if (!out[l] || out[l]->s.grad.squaredNorm() > 0) continue;
        out[l]->s = surface.field.sample(*P[l]);
        if (!(out[l]->s.grad.squaredNorm() > 0)) out[l].reset();
    }
}

std::optional<SurfaceFrame> mapping_frame_at(const LevelSet& surface, const Field* mapping_field, const Box& box, const Vec3& X)
{
    FieldSample s = mapping_field ? mapping_field->sample(X) : surface.field.sample(X);
    if (!(s.grad.squaredNorm() > 0) && mapping_field) s = surface.field.sample(X);
    if (!(s.grad.squaredNorm() > 0)) return std::nullopt;
    SurfaceFrame fr = frame_from_sample(X, s, surface.inside);
    fr.P = fr.P.cwiseMax(box.lo).cwiseMin(box.hi);
    return fr;
}

}   // namespace homotex
