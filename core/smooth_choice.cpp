#include "core/smooth_choice.h"

#include "core/smooth.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

namespace homotex {

bool SizeBounds::holds(const ScaleStats& s) const
{
    return s.count > 0 && s.area_p5 >= p5_min && s.area_p95 <= p95_max && std::abs(s.area_median - 1) <= median_tolerance;
}

std::vector<Vec3> level_set_points(const Volume& v, const LevelSet& ls, int most)
{
    if (v.nx < 2 || v.ny < 2 || v.nz < 2 || most <= 0) return {};
    const float iso = float(ls.iso);
    // Per slab of cells (one k), whether each cell straddles iso, in cell order.
    const int cx = v.nx - 1, cy = v.ny - 1, cz = v.nz - 1;
    auto straddles = [&](int i, int j, int k) {
        float lo = v.at(i, j, k), hi = lo;
        for (int c = 1; c < 8; ++c) {
            const float x = v.at(i + (c & 1), j + (c >> 1 & 1), k + (c >> 2));
            lo = std::min(lo, x), hi = std::max(hi, x);
        }
        return lo < iso && hi >= iso;
    };
    std::vector<std::size_t> per_slab(std::size_t(cz), 0);
    tbb::parallel_for(0, cz, [&](int k) {
        std::size_t n = 0;
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) n += straddles(i, j, k);
        per_slab[std::size_t(k)] = n;
    });
    std::size_t total = 0;
    for (std::size_t n : per_slab) total += n;
    if (total == 0) return {};
    // Every stride-th crossing cell by its rank over the whole grid, so the picks do not depend on
    // how the slabs are shared out.
    const std::size_t stride = std::max<std::size_t>(1, (total + std::size_t(most) - 1) / std::size_t(most));
    std::vector<std::size_t> first(std::size_t(cz), 0);
    for (int k = 1; k < cz; ++k) first[std::size_t(k)] = first[std::size_t(k) - 1] + per_slab[std::size_t(k) - 1];
    std::vector<std::optional<Vec3>> picked((total + stride - 1) / stride);
    tbb::parallel_for(0, cz, [&](int k) {
        std::size_t rank = first[std::size_t(k)];
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) {
                if (!straddles(i, j, k)) continue;
                if (rank % stride == 0) {
                    const Vec3 centre = v.position(i, j, k) + 0.5 * v.spacing;
                    if (const auto s = ls.sample_near(centre)) picked[rank / stride] = s->P;
                }
                ++rank;
            }
    });
    std::vector<Vec3> out;
    for (const auto& p : picked)
        if (p) out.push_back(*p);
    return out;
}

ScaleStats scale_at_points(const LevelSet& ls, const Field* mapping_field, const MappingParams& map, const std::vector<Vec3>& points, double step)
{
    std::vector<std::optional<ScaleSample>> s(points.size());
    const FrameAt frame_at = [&](const Vec3& X) { return mapping_frame(ls, mapping_field, map.box, X); };
    tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
        if (const auto fr = frame_at(points[i])) s[i] = measure_scale(frame_at, *fr, map, step);
    });
    std::vector<ScaleSample> got;
    for (const auto& x : s)
        if (x) got.push_back(*x);
    return summarize(got);
}

namespace {
double spread(const ScaleStats& s) { return s.count > 0 && s.area_p5 > 0 ? s.area_p95 / s.area_p5 : HUGE_VAL; }
}   // namespace

bool reaches_a_face(const Volume& v, const LevelSet& ls)
{
    bool reaches = false;
    for_each_face_sample(v, [&](float x) { reaches = reaches || (ls.inside == Inside::greater ? x >= ls.iso : x <= ls.iso); });
    return reaches;
}

std::optional<Volume> mapping_volume(const Volume& v, double sigma, SmoothEdges edges)
{
    if (sigma > 0) return gaussian_smooth(v, sigma, edges);
    if (edges == SmoothEdges::continued) return continue_beyond_faces(v, 3, 3);
    return std::nullopt;
}

SmoothChoice choose_pattern_smooth(const Volume& v, const LevelSet& ls, const SmoothChoiceOptions& o)
{
    const double pattern_size = 1 / o.map.density;
    // Differences over a twentieth of the default texel (pattern size / 64), as the bake's report.
    const double step = pattern_size / 64 / 20;
    const std::vector<Vec3> points = level_set_points(v, ls, o.samples);
    // A Gaussian narrower than half a sample changes nothing the field can show.
    std::vector<double> widths;
    for (double k : o.candidates)
        if (k == 0 || k * pattern_size >= 0.5 * v.spacing.minCoeff()) widths.push_back(k * pattern_size);
    std::sort(widths.begin(), widths.end());
    widths.erase(std::unique(widths.begin(), widths.end()), widths.end());

    SmoothChoice c;
    // The best trial so far and its smoothed copy (the others' are freed as soon as they lose): the
    // smallest width that held, else the least spread.
    std::optional<std::size_t> best;
    auto holds = [&](std::size_t w, SmoothEdges edges) {
        std::optional<Volume> smoothed = mapping_volume(v, widths[w], edges);
        std::optional<Field> f;
        if (smoothed) f.emplace(*smoothed);
        c.tried.push_back({widths[w], edges, scale_at_points(ls, f ? &*f : nullptr, o.map, points, step)});
        const std::size_t t = c.tried.size() - 1;
        const ScaleStats& s = c.tried[t].scale;
        const bool held = o.bounds.holds(s);
        if ((held && !(c.holds && c.tried[*best].sigma < c.tried[t].sigma)) || (!held && !c.holds && (!best || spread(s) < spread(c.tried[*best].scale)))) {
            best = t;
            c.holds = c.holds || held;
            f.reset();
            c.smoothed = std::move(smoothed);
        }
        return held;
    };
    // The volume itself first (it costs no smoothing, and a smooth field holds there); then, taking
    // the scale to improve with the width, from the width of one pattern size downwards while the
    // bounds hold, or upwards until they do.
    auto search = [&](SmoothEdges edges) {
        if (widths.empty() || holds(0, edges) || widths.size() < 2) return;
        std::size_t w = std::size_t(std::lower_bound(widths.begin(), widths.end(), pattern_size) - widths.begin());
        w = std::clamp<std::size_t>(w, 1, widths.size() - 1);
        if (holds(w, edges))
            while (w > 1 && holds(w - 1, edges)) --w;
        else
            while (++w < widths.size() && !holds(w, edges)) {}
    };
    // docs/mapping.md §1's clamped edges first; where none held and the surface meets the grid's border, the
    // same search with the edges continued along their trends (smooth.h says when each is better).
    search(SmoothEdges::clamped);
    const bool clamped_held = std::any_of(c.tried.begin(), c.tried.end(), [&](const SmoothCandidate& t) { return o.bounds.holds(t.scale); });
    if (!clamped_held && reaches_a_face(v, ls)) search(SmoothEdges::continued);
    std::ostringstream r;
    r.precision(3);
    if (!best) {
        c.reason = "no surface points to measure at: none";
        return c;
    }
    const SmoothCandidate& b = c.tried[*best];
    c.sigma = b.sigma;
    c.edges = b.edges;
    r << (c.holds ? "the smallest of " : "none of ") << c.tried.size() << " widths tried (";
    for (std::size_t i = 0; i < c.tried.size(); ++i)
        r << (i == 0 ? "" : c.tried[i].edges != c.tried[i - 1].edges ? "; with the grid's edges continued: " : ", ") << c.tried[i].sigma;
    r << ") " << (c.holds ? "whose" : "holds the") << " area scale at " << b.scale.count << " surface points " << (c.holds ? "holds " : "") << o.bounds.p5_min
      << " <= p5, p95 <= " << o.bounds.p95_max << ", median within " << o.bounds.median_tolerance << " of 1"
      << (c.holds ? "" : "; kept the one with the least spread") << ": p5 " << b.scale.area_p5 << ", median " << b.scale.area_median << ", p95 "
      << b.scale.area_p95 << (b.edges == SmoothEdges::continued ? ", edges continued" : "");
    c.reason = r.str();
    return c;
}

PatternSmoothing::PatternSmoothing(std::optional<double> given, const Volume& v, const LevelSet& ls, const MappingParams& map)
{
    automatic = !given;
    if (automatic) {
        SmoothChoiceOptions o;
        o.map = map;
        choice = choose_pattern_smooth(v, ls, o);
        smoothed_ = std::move(choice.smoothed);
        choice.smoothed.reset();
    } else {
        choice.sigma = *given;
        choice.reason = "given";
        smoothed_ = mapping_volume(v, *given, SmoothEdges::clamped);
    }
    if (smoothed_) field_.emplace(*smoothed_);
}

std::string PatternSmoothing::describe(const std::string& units) const
{
    std::ostringstream s;
    s << "pattern smoothing " << choice.sigma << " " << (units == "unknown" ? "world units" : units);
    if (automatic) s << " (auto: " << choice.reason << ")";
    return s.str();
}

}   // namespace homotex
