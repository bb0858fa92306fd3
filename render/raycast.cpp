// Rays in 16x16 pixel tiles, each tile one task; every pixel is a pure function of its position,
// so the image is the same at any thread count.
#include "render/raycast.h"

#include "core/error.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

namespace homotex {

RayMode parse_ray_mode(const std::string& s, const std::string& what)
{
    if (s == "surface") return RayMode::surface;
    if (s == "paint") return RayMode::paint;
    throw InputError(what, "use surface or paint, got '" + s + "'");
}

Shading parse_shading(const std::string& s, const std::string& what)
{
    if (s == "unlit") return Shading::unlit;
    if (s == "lambert") return Shading::lambert;
    throw InputError(what, "use unlit or lambert, got '" + s + "'");
}

std::optional<std::array<double, 2>> grid_interval(const Volume& v, const Vec3& o, const Vec3& d)
{
    const Vec3 lo = v.lo() - 0.5 * v.spacing, hi = v.hi() + 0.5 * v.spacing;
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return std::nullopt;
            continue;
        }
        double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (!(t0 < t1)) return std::nullopt;
    return std::array<double, 2>{t0, t1};
}

namespace {

// Which axis a ray entered the box [lo, hi] through at parameter t0 (the slab whose entry is t0).
int entry_axis(const Volume& v, const Vec3& o, const Vec3& d, int& sign)
{
    const Vec3 lo = v.lo() - 0.5 * v.spacing, hi = v.hi() + 0.5 * v.spacing;
    int best = 0;
    double best_t = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) continue;
        const double t = ((d[a] > 0 ? lo[a] : hi[a]) - o[a]) / d[a];
        if (t > best_t) best_t = t, best = a;
    }
    sign = d[best] > 0 ? -1 : +1;
    return best;
}

}   // namespace

namespace {

// The march both crossing searches share: `known(block index)` gives a block's side when it is
// decided without evaluating (+1 inside, -1 outside, 0: evaluate), `value(p)` the field whose sign
// is the side (>= 0 inside), `tol` when bisection may stop.
template <class Known, class Value>
std::optional<RayHit> march(const Volume& v, const ValueBlocks& blocks, const Known& known, const Value& value, double tol, const Vec3& o, const Vec3& d,
                            double t0, double t1, double step, long* evaluations)
{
    const Vec3 inv_sp = v.spacing.cwiseInverse();
    long evals = 0;
    // Inside (ties included) or not at t, and where a decided block ends (-1: not decided).
    auto side = [&](double t, double* exit_t) {
        const Vec3 p = o + t * d;
        const Vec3 g = (p - v.origin).cwiseProduct(inv_sp);
        int b[3];
        const int k = known(blocks.block_of(g, b));
        if (k != 0) {
            *exit_t = t + blocks.exit(b, g, d.cwiseProduct(inv_sp));
            return k > 0;
        }
        *exit_t = -1;
        ++evals;
        return value(p) >= 0;
    };
    double exit_t = -1;
    const double tiny = 1e-6 * v.spacing.minCoeff();
    bool in = side(t0 + tiny, &exit_t);
    std::optional<RayHit> hit;
    if (in && t0 > 0) {
        // Entered through the grid's border inside the object: the cap Marching Cubes closes it with.
        RayHit h;
        h.t = t0;
        h.P = o + t0 * d;
        h.cap_axis = entry_axis(v, o, d, h.cap_sign);
        hit = h;
    } else {
        double ta = t0 + tiny;
        while (ta < t1) {
            double tb = exit_t > ta ? exit_t + tiny : ta + step;
            tb = std::min(tb, t1);
            const bool inb = side(tb, &exit_t);
            if (inb != in) {
                // Bisection between ta (side `in`) and tb.
                double lo = ta, hi = tb, mid = 0.5 * (lo + hi);
                for (int it = 0; it < 80; ++it) {
                    mid = 0.5 * (lo + hi);
                    ++evals;
                    const double f = value(o + mid * d);
                    if (std::abs(f) < tol || hi - lo < 1e-12 * v.spacing.minCoeff()) break;
                    ((f >= 0) == in ? lo : hi) = mid;
                }
                RayHit h;
                h.t = mid;
                h.P = o + mid * d;
                hit = h;
                break;
            }
            ta = tb;
        }
    }
    if (evaluations) *evaluations += evals;
    return hit;
}

}   // namespace

std::optional<RayHit> first_crossing(const LevelSet& ls, const ValueBlocks& blocks, const Vec3& o, const Vec3& d, double t0, double t1, double step,
                                     long* evaluations)
{
    const double s = ls.inside == Inside::greater ? 1.0 : -1.0;
    auto known = [&](int b) {
        const ValueBlocks::Range& r = blocks.range(b);
        if (ls.iso < r.lo) return int(s);
        if (ls.iso > r.hi) return -int(s);
        return 0;
    };
    auto value = [&](const Vec3& p) { return s * (ls.field.value(p) - ls.iso); };
    return march(ls.field.volume(), blocks, known, value, 1e-6 * std::max(1e-30, blocks.data_range()), o, d, t0, t1, step, evaluations);
}

std::optional<RayHit> first_crossing(const CarvedField& g, const ValueBlocks& blocks, const std::vector<signed char>& decided, const Vec3& o, const Vec3& d,
                                     double t0, double t1, double step, long* evaluations)
{
    auto known = [&](int b) { return int(decided[std::size_t(b)]); };
    auto value = [&](const Vec3& p) { return g.value(p); };
    // g is in world units (depth) or normalised intensity: a millionth of a voxel, or of the zone.
    const double tol = g.params().mode == CavityMode::depth ? 1e-6 * g.surface().field.min_spacing() : 1e-6;
    return march(g.surface().field.volume(), blocks, known, value, tol, o, d, t0, t1, step, evaluations);
}

namespace {

// The cap's plane frame (the grid face's outward normal), as the baker maps cap texels: the
// clamped field beyond the face is the rim extruded, so a cap point is not projected onto it.
SurfaceFrame cap_frame(const RayHit& hit, const Box& box)
{
    SurfaceFrame f = face_frame(2 * hit.cap_axis + (hit.cap_sign > 0));
    f.P = hit.P.cwiseMax(box.lo).cwiseMin(box.hi);
    return f;
}

std::optional<SurfaceFrame> hit_frame(const LevelSet& ls, const Field* mapping_field, const Box& box, const RayHit& hit)
{
    if (hit.cap_axis >= 0) return cap_frame(hit, box);
    return mapping_frame(ls, mapping_field, box, hit.P);
}

}   // namespace

Color hit_colour(const LevelSet& ls, const Field* mapping_field, const MappingParams& map, const Image& pattern, const RayHit& hit)
{
    std::optional<SurfaceFrame> fr = hit_frame(ls, mapping_field, map.box, hit);
    if (!fr) {
        // The bisection's point did not project (a vanishing gradient): the plane through it
        // facing the ray's side is all that is known.
        SurfaceFrame f;
        f.P = hit.P.cwiseMax(map.box.lo).cwiseMin(map.box.hi);
        f.N = outward_normal(ls.field.value_gradient(hit.P).grad, ls.inside);
        tangent_basis(f.N, f.T1, f.T2);
        fr = f;
    }
    return shade_frame(*fr, map, pattern);
}

Vec3 hit_normal(const LevelSet& ls, const RayHit& hit)
{
    if (hit.cap_axis >= 0) {
        Vec3 n = Vec3::Zero();
        n[hit.cap_axis] = hit.cap_sign;
        return n;
    }
    return outward_normal(ls.field.value_gradient(hit.P).grad, ls.inside);
}

namespace {

// A carved hit's colour: mapped where it is, as a carved bake maps its texels.
Color carved_colour(const LevelSet& ls, const Field* mapping_field, const MappingParams& map, const Image& pattern, const RayHit& hit)
{
    std::optional<SurfaceFrame> fr = mapping_frame_at(ls, mapping_field, map.box, hit.P);
    if (!fr) {
        SurfaceFrame f;
        f.P = hit.P.cwiseMax(map.box.lo).cwiseMin(map.box.hi);
        tangent_basis(f.N, f.T1, f.T2);
        fr = f;
    }
    return shade_frame(*fr, map, pattern);
}

// The carved surface's outward normal: -grad g by central differences over h (a cap: its plane).
Vec3 carved_normal(const CarvedField& g, const RayHit& hit, double h)
{
    if (hit.cap_axis >= 0) {
        Vec3 n = Vec3::Zero();
        n[hit.cap_axis] = hit.cap_sign;
        return n;
    }
    Vec3 grad;
    for (int a = 0; a < 3; ++a) {
        Vec3 e = Vec3::Zero();
        e[a] = h;
        grad[a] = g.value(hit.P + e) - g.value(hit.P - e);
    }
    return grad.squaredNorm() > 0 ? Vec3(-grad.normalized()) : Vec3::UnitZ();
}

struct PixelOut {
    Color colour{0, 0, 0, 0};   // premultiplied by coverage
    double alpha = 0;
};

// Front-to-back compositing along one ray (the paper's volume painting).
PixelOut paint_ray(const LevelSet& ls, const ValueBlocks& blocks, const Image& pattern, const RaycastOptions& opt, const Vec3& o, const Vec3& d, double t0,
                   double t1, double step, double width, double depth, RaycastStats& st)
{
    const Volume& v = ls.field.volume();
    const Vec3 inv_sp = v.spacing.cwiseInverse();
    const bool greater = ls.inside == Inside::greater;
    PixelOut out;
    const double k = -std::log(0.05) * step / depth;   // full opacity over `depth` leaves 5%
    double t = t0 + 1e-6 * v.spacing.minCoeff();
    while (t < t1 && out.alpha < opt.paint.stop) {
        const Vec3 p = o + t * d;
        const Vec3 g = (p - v.origin).cwiseProduct(inv_sp);
        int b[3];
        const ValueBlocks::Range& r = blocks.range(blocks.block_of(g, b));
        if (greater ? r.hi < ls.iso : r.lo > ls.iso) {
            // No opacity anywhere in this block: step to its far side, keeping the step grid.
            const double te = blocks.exit(b, g, d.cwiseProduct(inv_sp));
            t += std::max(step, std::ceil(te / step) * step);
            continue;
        }
        const FieldSample s = ls.field.sample(p);
        ++st.field_evaluations;
        const double a = std::clamp((greater ? s.value - ls.iso : ls.iso - s.value) / width, 0.0, 1.0);
        if (a > 0 && s.grad.squaredNorm() > 0) {
            const double alpha = 1 - std::exp(-k * a);
            FieldSample ms = s;
            if (opt.mapping_field) {
                ms = opt.mapping_field->sample(p);
                if (!(ms.grad.squaredNorm() > 0)) ms = s;
            }
            SurfaceFrame fr = frame_from_sample(p, ms, ls.inside);
            fr.P = fr.P.cwiseMax(opt.map.box.lo).cwiseMin(opt.map.box.hi);
            Color c = shade_frame(fr, opt.map, pattern);
            ++st.pattern_evaluations;
            if (opt.shading == Shading::lambert) {
                const double l = lambert_factor(outward_normal(s.grad, ls.inside), -d);
                for (int i = 0; i < 3; ++i) c[std::size_t(i)] = float(c[std::size_t(i)] * l);
            }
            const double w = (1 - out.alpha) * alpha;
            for (int i = 0; i < 3; ++i) out.colour[std::size_t(i)] += float(w * c[std::size_t(i)]);
            out.alpha += w;
        }
        t += step;
    }
    return out;
}

}   // namespace

Image raycast(const LevelSet& ls, const Image& pattern, const RaycastOptions& opt, RaycastStats* stats)
{
    HOMOTEX_CHECK(opt.width > 0 && opt.height > 0 && opt.samples > 0, "image size");
    const Volume& v = ls.field.volume();
    const ValueBlocks blocks(v);
    HOMOTEX_CHECK(!opt.carved || opt.mode == RayMode::surface, "carved fields are ray-cast in surface mode");
    const std::vector<signed char> decided = opt.carved ? opt.carved->decide_blocks(blocks, 0) : std::vector<signed char>();
    const CameraFrame cf = camera_frame(opt.camera);
    const double step = opt.step > 0 ? opt.step : 0.5 * v.spacing.minCoeff();
    const double width = opt.paint.width > 0 ? opt.paint.width : 0.1 * std::max(1e-30, blocks.data_range());
    const double depth = opt.paint.depth > 0 ? opt.paint.depth : v.spacing.minCoeff();
    Image img;
    img.width = opt.width;
    img.height = opt.height;
    img.channels = 4;
    img.pixels.assign(std::size_t(img.width) * std::size_t(img.height) * 4, 0.0f);
    constexpr int tile = 16;
    const int tx = (opt.width + tile - 1) / tile, ty = (opt.height + tile - 1) / tile;
    const int K = opt.samples;
    std::atomic<long> rays{0}, hits{0}, pattern_evals{0}, field_evals{0}, done{0};
    std::mutex progress_mutex;
    tbb::parallel_for(0, tx * ty, [&](int ti) {
        RaycastStats st;
        const int x0 = (ti % tx) * tile, y0 = (ti / tx) * tile;
        for (int y = y0; y < std::min(opt.height, y0 + tile); ++y)
            for (int x = x0; x < std::min(opt.width, x0 + tile); ++x) {
                PixelOut px;
                for (int sj = 0; sj < K; ++sj)
                    for (int si = 0; si < K; ++si) {
                        const Vec3 d = ray_direction(cf, opt.width, opt.height, x + (si + 0.5) / K, y + (sj + 0.5) / K);
                        ++st.rays;
                        const auto span = grid_interval(v, cf.eye, d);
                        if (!span) continue;
                        if (opt.mode == RayMode::paint) {
                            const PixelOut p = paint_ray(ls, blocks, pattern, opt, cf.eye, d, (*span)[0], (*span)[1], step, width, depth, st);
                            for (int c = 0; c < 3; ++c) px.colour[std::size_t(c)] += p.colour[std::size_t(c)];
                            px.alpha += p.alpha;
                            if (p.alpha > 0) ++st.hits;
                            continue;
                        }
                        const auto hit = opt.carved
                            ? first_crossing(*opt.carved, blocks, decided, cf.eye, d, (*span)[0], (*span)[1], step, &st.field_evaluations)
                            : first_crossing(ls, blocks, cf.eye, d, (*span)[0], (*span)[1], step, &st.field_evaluations);
                        if (!hit) continue;
                        ++st.hits;
                        ++st.pattern_evaluations;
                        Color c = opt.carved ? carved_colour(ls, opt.mapping_field, opt.map, pattern, *hit)
                                             : hit_colour(ls, opt.mapping_field, opt.map, pattern, *hit);
                        if (opt.shading == Shading::lambert) {
                            const double l = lambert_factor(opt.carved ? carved_normal(*opt.carved, *hit, step) : hit_normal(ls, *hit), -d);
                            for (int i = 0; i < 3; ++i) c[std::size_t(i)] = float(c[std::size_t(i)] * l);
                        }
                        for (int i = 0; i < 3; ++i) px.colour[std::size_t(i)] += c[std::size_t(i)];
                        px.alpha += 1;
                    }
                float* dst = img.at(x, y);
                if (px.alpha > 0)
                    for (int c = 0; c < 3; ++c) dst[c] = float(px.colour[std::size_t(c)] / px.alpha);
                dst[3] = float(px.alpha / (K * K));
            }
        rays += st.rays, hits += st.hits, pattern_evals += st.pattern_evaluations, field_evals += st.field_evaluations;
        const long dn = ++done;
        if (opt.progress && dn % 8 == 0) {
            std::unique_lock lock(progress_mutex, std::try_to_lock);
            if (lock) opt.progress(double(dn) / double(tx * ty));
        }
    });
    if (stats) {
        stats->rays = rays;
        stats->hits = hits;
        stats->pattern_evaluations = pattern_evals;
        stats->field_evaluations = field_evals;
    }
    return img;
}

}   // namespace homotex
