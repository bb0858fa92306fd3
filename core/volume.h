// The dense scalar grid every stage reads. Plain data: no behaviour beyond indexing.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace homotex {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Sample (i,j,k) sits at world position origin + (i,j,k) .* spacing (docs/mapping.md §1) and is stored at
// data[i + nx*(j + ny*k)]. World units are the file's (`units`, usually "mm").
struct Volume {
    int nx = 0, ny = 0, nz = 0;
    Vec3 origin = Vec3::Zero();
    Vec3 spacing = Vec3::Ones();   // world units per sample step, every component > 0
    std::string units = "mm";   // "mm", "m", "um" or "unknown"
    // Directions of the grid's i, j, k axes in the scanner's frame (columns, unit length). The
    // project computes in the grid-aligned world frame above; this is kept so that export can put
    // the scanner's superior axis up. Identity when the file has no orientation.
    Mat3 axes = Mat3::Identity();
    std::vector<float> data;
    // What the reader read, for `info` and the report: the format ("NIfTI-1, gzip", "NRRD, raw
    // encoding", "raw uint16 big-endian", with ", frame 2 of 5" for one frame of a 4-D file), and
    // where `axes` and `origin` came from ("sform (scanner)", "space left-posterior-superior,
    // turned into RAS", "none: the spacing alone", ...). Empty for a volume made in memory.
    std::string format, orientation;
    // The file says the samples are a signed distance to the surface, positive inside (an OpenVDB
    // level set, negated on reading): the surface is their zero, whatever the values' histogram.
    bool level_set = false;

    std::size_t size() const { return std::size_t(nx) * std::size_t(ny) * std::size_t(nz); }
    std::size_t index(int i, int j, int k) const { return std::size_t(i) + std::size_t(nx) * (std::size_t(j) + std::size_t(ny) * std::size_t(k)); }
    float at(int i, int j, int k) const { return data[index(i, j, k)]; }
    Vec3 position(int i, int j, int k) const { return origin + Vec3(i, j, k).cwiseProduct(spacing); }
    // World-space corners of the sample grid.
    Vec3 lo() const { return origin; }
    Vec3 hi() const { return position(nx - 1, ny - 1, nz - 1); }
};

// The volume with its edge samples repeated n times beyond every face (n >= 0): origin moved n
// samples back, the same spacing, units and axes. The B-spline field over it is the field over v
// (docs/mapping.md §1 clamps outside the grid), and its evaluations up to n - 1 samples beyond v's faces
// read whole rows. oneTBB-parallel, the samples in huge pages (core/huge_pages.h).
Volume pad_edges(const Volume& v, int n);

// f(x) for the value x of every sample on the grid's six faces, each sample once.
template <class F>
void for_each_face_sample(const Volume& v, F&& f)
{
    for (int k = 0; k < v.nz; ++k)
        for (int j = 0; j < v.ny; ++j) {
            if (k == 0 || k == v.nz - 1 || j == 0 || j == v.ny - 1) {
                for (int i = 0; i < v.nx; ++i) f(v.at(i, j, k));
            } else {
                f(v.at(0, j, k));
                if (v.nx > 1) f(v.at(v.nx - 1, j, k));
            }
        }
}

// The rays that look for the outer surface from outside (volume_stats' outer-edge rule, the fill's
// outside medium): from every second sample of the six faces (both coordinates even), walking
// inwards along the face's axis. They come in lines, a face and one even coordinate along the
// line axis, so the callers can share the lines out among threads; line l holds rays(l) rays of
// length(l) samples, side by side along the ray axis: x, or y for the two x-faces. (So on the
// y- and z-faces, neighbouring rays of a line read neighbouring samples: a ray walking across the
// planes finds the cache lines the ray before it loaded.)
class FaceRays {
public:
    explicit FaceRays(const Volume& v);
    std::size_t lines() const { return face_.size(); }
    int rays(std::size_t l) const { return (n_[ray_axis(l)] + 1) / 2; }
    int length(std::size_t l) const { return n_[face_[l] / 2]; }
    // Ray r of line l: its samples from the face inwards, ray[t] (t = 0: on the face), a pointer
    // and a stride into the volume's samples.
    struct Ray {
        const float* first;
        std::ptrdiff_t stride;
        float operator[](int t) const { return first[std::ptrdiff_t(t) * stride]; }
    };
    Ray ray(std::size_t l, int r) const
    {
        const int axis = face_[l] / 2, ra = ray_axis(l);
        int p[3];
        p[3 - axis - ra] = a_[l], p[ra] = 2 * r, p[axis] = face_[l] % 2 == 0 ? 0 : n_[axis] - 1;
        const std::ptrdiff_t step[3] = {1, std::ptrdiff_t(n_[0]), std::ptrdiff_t(n_[0]) * n_[1]};
        return {v_.data.data() + v_.index(p[0], p[1], p[2]), face_[l] % 2 == 0 ? step[axis] : -step[axis]};
    }

    // Line l's rays read in step: every ray's sample t before any ray's sample t + 1, each ray up
    // to and including its first sample where stop(x) holds (all of it if none does). So the rays
    // of a y- or z-face read each plane once, in order, instead of crossing all the planes once a
    // ray (an x-face's too, in step: walking them one after the other along the rows measured
    // slower, 7.4 s against 6.9 for the 1024^3 head's statistics). Ray r's sample t is at(r, t),
    // for t < count[r].
    struct Walk {
        std::vector<float> samples;   // sample t of ray r at t * rays + r
        std::vector<int> count;
        std::size_t rays = 0;
        float at(int r, int t) const { return samples[std::size_t(t) * rays + std::size_t(r)]; }
    };
    // f(l, walk) for every line l, lines shared out among threads, with the walk of line l for
    // `stop` (one Walk's memory for a range of lines, not one a line).
    template <class Stop, class F>
    void for_each_walk(const Stop& stop, const F& f) const
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines()), [&](const tbb::blocked_range<std::size_t>& range) {
            Walk w;
            for (std::size_t l = range.begin(); l != range.end(); ++l) {
                walk(l, stop, w);
                f(l, static_cast<const Walk&>(w));
            }
        });
    }
    template <class Stop>
    void walk(std::size_t l, const Stop& stop, Walk& w) const
    {
        const int n = rays(l), len = length(l);
        w.rays = std::size_t(n);
        w.samples.resize(std::size_t(n) * std::size_t(len));
        w.count.assign(std::size_t(n), len);
        std::vector<int> going(static_cast<std::size_t>(n));
        std::vector<Ray> ray_of(static_cast<std::size_t>(n));
        for (int r = 0; r < n; ++r) going[std::size_t(r)] = r, ray_of[std::size_t(r)] = ray(l, r);
        for (int t = 0; t < len && !going.empty(); ++t) {
            std::size_t kept = 0;
            float* out = w.samples.data() + std::size_t(t) * w.rays;
            for (const int r : going) {
                const float x = ray_of[std::size_t(r)][t];
                out[r] = x;
                if (stop(x))
                    w.count[std::size_t(r)] = t + 1;
                else
                    going[kept++] = r;
            }
            going.resize(kept);
        }
    }

private:
    int ray_axis(std::size_t l) const { return face_[l] / 2 == 0 ? 1 : 0; }
    const Volume& v_;
    int n_[3];
    std::vector<int> face_, a_;
};

// The memory the working copies of v take beside it (float samples, core/memory.h estimates them
// before they are made): the outer fill's copy and its mask (a byte a sample) when `outer`, a
// field's copy padded by `pad` samples on every face when pad > 0 (Field(v, pad); Field(v) makes
// none), and `smoothed` smoothed copies.
std::uint64_t working_copies_bytes(const Volume& v, bool outer, int pad, int smoothed);

enum class IsoRule { level_set, label_boundary, outer_edge, zero_level, otsu };
// The rule in words, for `info` and the commands that default to its suggestion.
const char* describe(IsoRule r);

// Value range and percentiles of a volume's samples (for `info` and for iso suggestions).
struct VolumeStats {
    float min = 0, max = 0;
    double mean = 0;
    std::vector<std::pair<double, float>> percentiles;   // (percent, value), percent in [0,100]
    float otsu = 0;   // Otsu's threshold over a 1024-bin histogram
    // Suggested iso for the outer surface (suggested_by says which rule gave it):
    // - level_set: 0, for a volume read as a level set (Volume::level_set) that straddles it;
    // - label_boundary: a label map (whole numbers, the smallest value a background of at least a
    //   fifth of the samples, at least two other values, and at least 80% of the neighbouring pairs
    //   of labelled samples along x equal: piecewise constant), midway between the background and
    //   its smallest label: the boundary between the background and all labels;
    // - outer_edge: the median, over rays walking in from the six faces, of the mid value of the
    //   steepest step before the ray first reaches tissue (Otsu's level of the values other than a
    //   flat background), when at least half of the rays that reach tissue have that step at
    //   least 3 times their median step (an edge: a scan);
    // - zero_level: else 0, when the values straddle it (a smooth field: a signed distance, a
    //   potential);
    // - otsu: else Otsu's threshold.
    float suggested_iso = 0;
    IsoRule suggested_by = IsoRule::otsu;
    // Where the suggestion is doubtful, why, in one line (else empty): more than half of the
    // samples on the grid's faces lie at or above it, so the level set runs along the grid's box
    // (a tight crop with no background around the object).
    std::string caution;
    double border_inside = 0;   // that fraction
};

// Exact percentiles (nth_element) at the listed percents, min, max, mean, Otsu's threshold and a
// suggested iso value for the outer surface.
VolumeStats volume_stats(const Volume& v, const std::vector<double>& percents = {1, 5, 25, 50, 75, 95, 99});

// Throws InputError naming `path` when iso lies outside the volume's value range [st.min, st.max].
void check_iso_in_range(const std::string& path, double iso, const VolumeStats& st);

}   // namespace homotex
