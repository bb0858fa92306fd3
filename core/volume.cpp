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
    for (int face = 0; face < 6; ++face) {
        const int line_axis = face / 2 == 2 ? 1 : 2;   // (the axis that is neither the face's nor the rays')
        for (int a = 0; a < n_[line_axis]; a += 2) face_.push_back(face), a_.push_back(a);
    }
}

namespace {
constexpr std::size_t stats_chunk = std::size_t(1) << 20;   // samples per chunk of volume_stats' passes

// Otsu's threshold over a 1024-bin histogram of the values above `exclude_at_or_below`: the split
// that maximises the between-class variance. Returns lo when there is nothing to split.
// The histogram of bin(x) over the samples (bin(x) < 0: not counted), per chunk of samples on all
// threads, added up after (integers: the same at any thread count).
template <class Bin>
std::vector<std::uint64_t> histogram(const std::vector<float>& data, int bins, const Bin& bin)
{
    const std::size_t chunks = (data.size() + stats_chunk - 1) / stats_chunk;
    std::vector<std::vector<std::uint32_t>> counts(chunks);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        std::vector<std::uint32_t>& h = counts[c];
        h.assign(std::size_t(bins), 0);
        const std::size_t end = std::min(data.size(), (c + 1) * stats_chunk);
        for (std::size_t i = c * stats_chunk; i < end; ++i)
            if (const int b = bin(data[i]); b >= 0) ++h[std::size_t(b)];
    });
    std::vector<std::uint64_t> total(std::size_t(bins), 0);
    for (const std::vector<std::uint32_t>& h : counts)
        for (int b = 0; b < bins; ++b) total[std::size_t(b)] += h[std::size_t(b)];
    return total;
}

// The samples of the given ranks (each < data.size()) in ascending order of value, exactly, in two
// or three passes over the data instead of a copy and a selection per rank: a histogram of 2^16 bins over
// [lo, hi] (the data's range; the bin is monotone in the value, so a lower bin holds only lower
// values), counted per chunk on all threads; the bins that hold the ranks found by the running
// count; their ranges; the samples of those that hold more than one value alone gathered and
// selected. The values, not their order, are returned, so
// the result does not depend on the thread count.
std::vector<float> values_at_ranks(const std::vector<float>& data, float lo, float hi, const std::vector<std::size_t>& ranks)
{
    std::vector<float> out(ranks.size(), lo);
    if (data.empty() || !(hi > lo)) return out;
    constexpr int bins = 1 << 16;
    const double scale = bins / (double(hi) - double(lo));
    auto bin_of = [&](float x) { return std::min(bins - 1, std::max(0, int((double(x) - double(lo)) * scale))); };
    const std::vector<std::uint64_t> counts = histogram(data, bins, bin_of);
    std::vector<std::uint64_t> below(bins + 1, 0);   // samples in the bins before b
    for (int b = 0; b < bins; ++b) below[std::size_t(b) + 1] = below[std::size_t(b)] + counts[std::size_t(b)];
    const std::size_t chunks = (data.size() + stats_chunk - 1) / stats_chunk;
    std::vector<int> wanted;   // the bins holding a rank, ascending
    for (const std::size_t k : ranks) wanted.push_back(int(std::upper_bound(below.begin(), below.end(), std::uint64_t(k)) - below.begin()) - 1);
    std::vector<int> distinct = wanted;
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    std::vector<int> slot(bins, -1);   // a wanted bin's place in `distinct`
    for (std::size_t d = 0; d < distinct.size(); ++d) slot[std::size_t(distinct[d])] = int(d);
    auto in_chunks = [&](auto&& per_chunk) {
        tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
            const std::size_t end = std::min(data.size(), (c + 1) * stats_chunk);
            for (std::size_t i = c * stats_chunk; i < end; ++i)
                if (const int d = slot[std::size_t(bin_of(data[i]))]; d >= 0) per_chunk(c, std::size_t(d), data[i]);
        });
    };
    // First each wanted bin's range: a bin that holds one value (a whole-numbered scan's bins are
    // narrower than 1) gives it at every rank without gathering its samples.
    std::vector<std::vector<std::pair<float, float>>> range(chunks, std::vector<std::pair<float, float>>(distinct.size(), {hi, lo}));
    in_chunks([&](std::size_t c, std::size_t d, float x) { range[c][d] = {std::min(range[c][d].first, x), std::max(range[c][d].second, x)}; });
    std::vector<char> spread(distinct.size(), 0);
    for (std::size_t d = 0; d < distinct.size(); ++d) {
        float mn = hi, mx = lo;
        for (const auto& r : range) mn = std::min(mn, r[d].first), mx = std::max(mx, r[d].second);
        spread[d] = mn < mx;
        for (std::size_t r = 0; r < ranks.size(); ++r)
            if (wanted[r] == distinct[d]) out[r] = mn;
    }
    if (std::find(spread.begin(), spread.end(), 1) == spread.end()) return out;
    // The other bins' samples gathered, per chunk (in chunk order: the same at any thread count),
    // and the ranks selected among them.
    std::vector<std::vector<std::vector<float>>> gathered(chunks, std::vector<std::vector<float>>(distinct.size()));
    in_chunks([&](std::size_t c, std::size_t d, float x) {
        if (spread[d]) gathered[c][d].push_back(x);
    });
    for (std::size_t d = 0; d < distinct.size(); ++d) {
        if (!spread[d]) continue;
        std::vector<float> in_bin;
        for (const auto& g : gathered) in_bin.insert(in_bin.end(), g[d].begin(), g[d].end());
        for (std::size_t r = 0; r < ranks.size(); ++r) {
            if (wanted[r] != distinct[d]) continue;
            const std::size_t local = ranks[r] - std::size_t(below[std::size_t(distinct[d])]);
            std::nth_element(in_bin.begin(), in_bin.begin() + std::ptrdiff_t(local), in_bin.end());
            out[r] = in_bin[local];
        }
    }
    return out;
}

float otsu_threshold(const std::vector<float>& data, float lo, float hi, float exclude_at_or_below)
{
    constexpr int bins = 1024;
    if (!(hi > lo)) return lo;
    const double scale = bins / (double(hi) - double(lo));
    const std::vector<std::uint64_t> counts = histogram(
        data, bins, [&](float x) { return x > exclude_at_or_below ? std::min(bins - 1, int((double(x) - lo) * scale)) : -1; });
    const std::vector<double> hist(counts.begin(), counts.end());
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
        const std::size_t end = std::min(v.data.size(), (c + 1) * stats_chunk), nx = std::size_t(v.nx);
        std::size_t to_row_end = nx - c * stats_chunk % nx;   // samples from i to its row's end (a count, not a division per sample)
        for (std::size_t i = c * stats_chunk; i < end; ++i, --to_row_end) {
            if (to_row_end == 0) to_row_end = nx;
            const float x = v.data[i];
            if (x != std::floor(x)) {
                whole[c] = 0;
                return;
            }
            if (x == lo) continue;
            smallest[c] = std::min(smallest[c], x);
            if (to_row_end > 1 && v.data[i + 1] != lo) ++pairs[c], equal[c] += v.data[i + 1] == x;   // (the next sample in the row)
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
    // Lines of rays shared out among threads; the median and the counts do not depend on the order
    // the lines are joined in.
    struct Line {
        std::vector<double> edges;
        std::size_t reaching = 0, contrasted = 0;
    };
    const FaceRays rays(v);
    std::vector<Line> lines(rays.lines());
    auto at_tissue = [&](float x) { return x >= tissue; };
    auto on_line = [&](std::size_t l, const FaceRays::Walk& walk) {
        Line& line = lines[l];
        for (int r = 0; r < rays.rays(l); ++r) {
            // The walk ends at the first sample at tissue, if the ray reaches it (not on the face:
            // there the object touches the border).
            const int n = walk.count[std::size_t(r)];
            if (n == 1 || walk.at(r, n - 1) < tissue) continue;
            double best_step = 0, edge = 0;
            for (int t = 1; t < n; ++t) {
                const double x = walk.at(r, t), prev = walk.at(r, t - 1);
                if (x - prev > best_step) best_step = x - prev, edge = 0.5 * (x + prev);
            }
            ++line.reaching;
            if (best_step > 0) line.edges.push_back(edge);
            // Contrasted when the median of the n - 1 steps (the upper one, number (n - 1) / 2
            // from 0 in ascending order) is at most best_step / edge_contrast: when at least
            // (n - 1) / 2 + 1 steps are.
            std::size_t low = 0;
            for (int t = 1; t < n; ++t) low += edge_contrast * std::abs(double(walk.at(r, t)) - double(walk.at(r, t - 1))) <= best_step;
            line.contrasted += best_step > 0 && low >= std::size_t(n - 1) / 2 + 1;
        }
    };
    rays.for_each_walk(at_tissue, on_line);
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
}   // namespace

std::uint64_t working_copies_bytes(const Volume& v, bool outer, int pad, int smoothed)
{
    const std::uint64_t voxels = v.size();
    const std::uint64_t padded = pad > 0 ? std::uint64_t(v.nx + 2 * pad) * std::uint64_t(v.ny + 2 * pad) * std::uint64_t(v.nz + 2 * pad) : 0;
    return (outer ? voxels * (sizeof(float) + 1) : 0) + padded * sizeof(float) + std::uint64_t(smoothed) * voxels * sizeof(float);
}

const char* describe(IsoRule r)
{
    switch (r) {
    case IsoRule::level_set: return "the file's level set: its zero";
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
    // Per chunk of samples, in one pass: its range, its sum and how many samples hold its minimum,
    // joined in chunk order (so the sum's rounding, too, is the same at any thread count).
    const std::size_t chunks = (v.data.size() + stats_chunk - 1) / stats_chunk;
    struct Part {
        float lo, hi;
        double sum;
        std::size_t at_lo;
    };
    std::vector<Part> part(chunks);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
        const std::size_t begin = c * stats_chunk, end = std::min(v.data.size(), (c + 1) * stats_chunk);
        Part p{v.data[begin], v.data[begin], 0.0, 0};
        for (std::size_t i = begin; i < end; ++i) {
            const float x = v.data[i];
            p.sum += x;
            if (x < p.lo) p.lo = x, p.at_lo = 0;
            p.at_lo += x == p.lo;
            p.hi = std::max(p.hi, x);
        }
        part[c] = p;
    });
    s.min = part[0].lo;
    s.max = part[0].hi;
    for (const Part& p : part) s.min = std::min(s.min, p.lo), s.max = std::max(s.max, p.hi);
    double sum = 0;
    std::size_t at_min = 0;
    for (const Part& p : part) sum += p.sum, at_min += p.lo == s.min ? p.at_lo : 0;
    s.mean = sum / double(v.data.size());

    std::vector<std::size_t> ranks;   // percentile p: the sample of rank round(p / 100 (n - 1))
    for (const double p : percents) ranks.push_back(std::size_t(std::llround(p / 100.0 * double(v.data.size() - 1))));
    const std::vector<float> at = values_at_ranks(v.data, s.min, s.max, ranks);
    for (std::size_t i = 0; i < percents.size(); ++i) s.percentiles.emplace_back(percents[i], at[i]);

    s.otsu = otsu_threshold(v.data, s.min, s.max, s.min - 1.0f);
    // A background of one exact value (zero-filled scans) would dominate the histogram and pull
    // Otsu's split to it: the tissue level is then Otsu's split of the other values.
    const bool flat_background = double(at_min) > 0.2 * double(v.data.size());
    const float tissue = flat_background ? otsu_threshold(v.data, s.min, s.max, s.min) : s.otsu;
    if (v.level_set && s.min < 0 && s.max > 0) {
        s.suggested_iso = 0;
        s.suggested_by = IsoRule::level_set;
    } else if (const auto labels = label_background(v, s.min, at_min)) {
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

void check_iso_in_range(const std::string& path, double iso, const VolumeStats& st)
{
    if (iso >= st.min && iso <= st.max) return;
    std::ostringstream s;
    s << "iso " << iso << " is outside the data range [" << st.min << ", " << st.max << "]";
    throw InputError(path, s.str());
}

}   // namespace homotex
