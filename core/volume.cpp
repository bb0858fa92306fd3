#include "core/volume.h"

#include "core/error.h"
#include "core/huge_pages.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <limits>
#include <sstream>
#include <string>

namespace homotex {

Volume pad_edges(const Volume& v, int n)
{
    HOMOTEX_CHECK(n >= 0, "pad_edges: " + std::to_string(n));
    Volume out;   // (v's description, not a copy of its samples)
    out.nx = v.nx + 2 * n, out.ny = v.ny + 2 * n, out.nz = v.nz + 2 * n;
    out.origin = v.origin - double(n) * v.spacing;
    out.spacing = v.spacing;
    out.units = v.units;
    out.axes = v.axes;
    reserve_huge(out.data, out.size());
    out.data.resize(out.size());
    // Row by row: each the volume's row between its repeated end samples.
    tbb::parallel_for(0, out.nz, [&](int k) {
        const int sk = std::clamp(k - n, 0, v.nz - 1);
        for (int j = 0; j < out.ny; ++j) {
            const float* src = &v.data[v.index(0, std::clamp(j - n, 0, v.ny - 1), sk)];
            float* dst = &out.data[out.index(0, j, k)];
            std::fill(dst, dst + n, src[0]);
            std::copy(src, src + v.nx, dst + n);
            std::fill(dst + n + v.nx, dst + out.nx, src[v.nx - 1]);
        }
    });
    return out;
}

FaceRays::FaceRays(const Volume& v) : v_(v), n_{v.nx, v.ny, v.nz}
{
    for (int face = 0; face < 6; ++face)
        for (int a = 0; a < n_[(face / 2 + 1) % 3]; a += 2) face_.push_back(face), a_.push_back(a);
}

namespace {
constexpr std::size_t stats_chunk = std::size_t(1) << 20;   // samples per chunk of volume_stats' passes

// Otsu's threshold over a 1024-bin histogram of the values above `exclude_at_or_below`: the split
// that maximises the between-class variance. Returns lo when there is nothing to split.
float otsu_threshold(const std::vector<float>& data, float lo, float hi, float exclude_at_or_below)
{
    constexpr int bins = 1024;
    if (!(hi > lo)) return lo;
    const double scale = bins / (double(hi) - double(lo));
    // Per chunk of samples its own counts, added up after (integers: the same at any thread count).
    const std::size_t chunks = (data.size() + stats_chunk - 1) / stats_chunk;
    std::vector<std::vector<std::uint32_t>> counts(chunks);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        std::vector<std::uint32_t>& h = counts[c];
        h.assign(bins, 0);
        const std::size_t end = std::min(data.size(), (c + 1) * stats_chunk);
        for (std::size_t i = c * stats_chunk; i < end; ++i)
            if (const float x = data[i]; x > exclude_at_or_below) ++h[std::size_t(std::min(bins - 1, int((double(x) - lo) * scale)))];
    });
    std::vector<double> hist(bins, 0.0);
    for (const std::vector<std::uint32_t>& h : counts)
        for (int b = 0; b < bins; ++b) hist[std::size_t(b)] += h[std::size_t(b)];
    double total = 0, sum_all = 0;
    for (int b = 0; b < bins; ++b) total += hist[b], sum_all += b * hist[b];
    double w0 = 0, sum0 = 0, best = -1;
    int best_b = 0;
    for (int b = 0; b < bins - 1; ++b) {
        w0 += hist[b];
        sum0 += b * hist[b];
        const double w1 = total - w0;
        if (w0 == 0 || w1 == 0) continue;
        const double m0 = sum0 / w0, m1 = (sum_all - sum0) / w1;
        const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
        if (between > best) best = between, best_b = b;
    }
    return float(lo + (best_b + 1) / scale);
}

// A label map's background and smallest label, when v is one (VolumeStats::suggested_iso says
// what counts): whole numbers, at least two labels besides the background, piecewise constant.
constexpr double label_equal_pairs = 0.8;
constexpr std::size_t label_most = 1 << 16;   // more distinct values than this: not a label map
std::optional<std::pair<float, float>> label_background(const Volume& v, float lo, std::size_t at_lo)
{
    if (double(at_lo) < 0.2 * double(v.data.size())) return std::nullopt;
    // Whole numbers; the smallest label; how many neighbouring pairs of labelled samples along x
    // are equal.
    const std::size_t chunks = (v.data.size() + stats_chunk - 1) / stats_chunk;
    std::vector<std::uint8_t> whole(chunks, 1);
    std::vector<std::size_t> equal(chunks, 0), pairs(chunks, 0);
    std::vector<float> smallest(chunks, std::numeric_limits<float>::infinity());
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        const std::size_t end = std::min(v.data.size(), (c + 1) * stats_chunk);
        for (std::size_t i = c * stats_chunk; i < end; ++i) {
            const float x = v.data[i];
            if (x != std::floor(x)) {
                whole[c] = 0;
                return;
            }
            if (x == lo) continue;
            smallest[c] = std::min(smallest[c], x);
            if (i + 1 < v.data.size() && (i + 1) % std::size_t(v.nx) != 0 && v.data[i + 1] != lo) ++pairs[c], equal[c] += v.data[i + 1] == x;
        }
    });
    std::size_t eq = 0, pr = 0;
    float label = std::numeric_limits<float>::infinity();
    for (std::size_t c = 0; c < chunks; ++c) {
        if (!whole[c]) return std::nullopt;
        eq += equal[c], pr += pairs[c], label = std::min(label, smallest[c]);
    }
    if (pr == 0 || double(eq) < label_equal_pairs * double(pr)) return std::nullopt;
    // At least two labels besides the background, at most label_most distinct values (counted on
    // an even sample of about 16 label_most values).
    std::vector<float> values;
    for (std::size_t i = 0; i < v.data.size(); i += 1 + v.data.size() / (16 * label_most)) values.push_back(v.data[i]);
    std::sort(values.begin(), values.end());
    const std::size_t distinct = std::size_t(std::unique(values.begin(), values.end()) - values.begin());
    if (distinct < 3 || distinct > label_most) return std::nullopt;
    return std::pair{lo, label};
}

// The fraction of the samples on the grid's six faces at or above iso.
double border_at_or_above(const Volume& v, float iso)
{
    std::size_t n = 0, at = 0;
    for_each_face_sample(v, [&](float x) { ++n, at += x >= iso; });
    return n ? double(at) / double(n) : 0;
}

// Rays from every second sample of the six faces walk inwards until the value first reaches the
// tissue level; on each, the steepest step before that point is the edge between background and
// object, and its mid value is that ray's estimate; the median estimate is the outer surface's
// iso. Only if the volume has such an edge at all: at least half of the rays that reach tissue
// have a steepest step edge_contrast times their median step or more (in a scan, the skin against
// air's noise). In a smooth field (a signed distance, a potential) each step is about as large as
// the next, and there is no edge.
constexpr double edge_contrast = 3;

std::optional<float> outer_surface_iso(const Volume& v, float tissue)
{
    // One line of rays per task; the median and the counts do not depend on the order the lines
    // are joined in.
    struct Line {
        std::vector<double> edges;
        std::size_t reaching = 0, contrasted = 0;
    };
    const FaceRays rays(v);
    std::vector<Line> lines(rays.lines());
    tbb::parallel_for(std::size_t(0), lines.size(), [&](std::size_t l) {
        Line& line = lines[l];
        std::vector<double> steps;
        for (int r = 0; r < rays.rays(l); ++r) {
            double prev = 0, best_step = 0, edge = 0;
            bool reached = false;
            steps.clear();
            for (int t = 0; t < rays.length(l); ++t) {
                const double x = rays.at(l, r, t);
                if (t == 0 && x >= tissue) break;   // the object touches the border here
                if (t > 0) {
                    steps.push_back(std::abs(x - prev));
                    if (x - prev > best_step) best_step = x - prev, edge = 0.5 * (x + prev);
                }
                if (x >= tissue) {
                    reached = true;
                    break;
                }
                prev = x;
            }
            if (!reached) continue;
            ++line.reaching;
            const auto mid = steps.begin() + std::ptrdiff_t(steps.size() / 2);
            std::nth_element(steps.begin(), mid, steps.end());
            if (best_step > 0) line.edges.push_back(edge);
            line.contrasted += best_step > 0 && best_step >= edge_contrast * *mid;
        }
    });
    std::vector<double> edges;
    std::size_t reaching = 0, contrasted = 0;
    for (const Line& line : lines) {
        edges.insert(edges.end(), line.edges.begin(), line.edges.end());
        reaching += line.reaching;
        contrasted += line.contrasted;
    }
    if (edges.empty() || 2 * contrasted < reaching) return std::nullopt;
    auto mid = edges.begin() + std::ptrdiff_t(edges.size() / 2);
    std::nth_element(edges.begin(), mid, edges.end());
    return float(*mid);
}
}  // namespace

const char* describe(IsoRule r)
{
    switch (r) {
    case IsoRule::label_boundary: return "a label map: the boundary between the background and all labels";
    case IsoRule::outer_edge: return "the sharpest edge between background and object: the outer surface";
    case IsoRule::zero_level: return "no edge between background and object: a smooth field's zero level";
    case IsoRule::otsu: break;
    }
    return "no edge between background and object, no zero crossing: Otsu's threshold";
}

VolumeStats volume_stats(const Volume& v, const std::vector<double>& percents)
{
    VolumeStats s;
    if (v.data.empty()) return s;
    // Per chunk of samples: its range, then its sum and count at the minimum, joined in chunk order
    // (so the sum's rounding, too, is the same at any thread count).
    const std::size_t chunks = (v.data.size() + stats_chunk - 1) / stats_chunk;
    struct Part {
        float lo, hi;
        double sum;
        std::size_t at_min;
    };
    std::vector<Part> part(chunks);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        const auto b = v.data.begin() + std::ptrdiff_t(c * stats_chunk), e = v.data.begin() + std::ptrdiff_t(std::min(v.data.size(), (c + 1) * stats_chunk));
        const auto [mn, mx] = std::minmax_element(b, e);
        part[c] = {*mn, *mx, 0.0, 0};
    });
    s.min = part[0].lo;
    s.max = part[0].hi;
    for (const Part& p : part) s.min = std::min(s.min, p.lo), s.max = std::max(s.max, p.hi);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        double sum = 0;
        std::size_t at_min = 0;
        const std::size_t end = std::min(v.data.size(), (c + 1) * stats_chunk);
        for (std::size_t i = c * stats_chunk; i < end; ++i) sum += v.data[i], at_min += v.data[i] == s.min;
        part[c].sum = sum;
        part[c].at_min = at_min;
    });
    double sum = 0;
    std::size_t at_min = 0;
    for (const Part& p : part) sum += p.sum, at_min += p.at_min;
    s.mean = sum / double(v.data.size());

    std::vector<float> sorted;   // (a copy of the data only where percentiles are asked for)
    if (!percents.empty()) sorted = v.data;
    for (double p : percents) {
        std::size_t k = std::size_t(std::llround(p / 100.0 * double(sorted.size() - 1)));
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(k), sorted.end());
        s.percentiles.emplace_back(p, sorted[k]);
    }

    s.otsu = otsu_threshold(v.data, s.min, s.max, s.min - 1.0f);
    // A background of one exact value (zero-filled scans) would dominate the histogram and pull
    // Otsu's split to it: the tissue level is then Otsu's split of the other values.
    const bool flat_background = double(at_min) > 0.2 * double(v.data.size());
    const float tissue = flat_background ? otsu_threshold(v.data, s.min, s.max, s.min) : s.otsu;
    if (const auto labels = label_background(v, s.min, at_min)) {
        s.suggested_iso = 0.5f * (labels->first + labels->second);
        s.suggested_by = IsoRule::label_boundary;
    } else if (const std::optional<float> edge = outer_surface_iso(v, tissue)) {
        s.suggested_iso = *edge;
        s.suggested_by = IsoRule::outer_edge;
    } else if (s.min < 0 && s.max > 0) {
        s.suggested_iso = 0;
        s.suggested_by = IsoRule::zero_level;
    } else {
        s.suggested_iso = s.otsu;
        s.suggested_by = IsoRule::otsu;
    }
    s.border_inside = border_at_or_above(v, s.suggested_iso);
    if (s.border_inside > 0.5) {
        std::ostringstream c;
        c.precision(3);
        c << "no background around the object: " << std::lround(100 * s.border_inside) << "% of the grid's face samples lie at or above the suggested iso "
          << s.suggested_iso << ", so its surface runs along the grid's box; give --iso";
        s.caution = c.str();
    }
    return s;
}

}  // namespace homotex
