// The texture atlas: every triangle laid out at one texel size (isometrically, or within
// max_stretch of it), grouped into charts (conformal disks, and unfolding neighbours across shared
// edges), charts packed into pages with a gutter.
#pragma once

#include "bake/defaults.h"
#include "core/mesh.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace homotex {

struct AtlasOptions {
    double texel_size = 1;   // world units per texel; > 0
    int max_texture = defaults::max_texture;   // page side limit, texels
    int gutter = defaults::gutter;   // texels around every chart (bilinear filtering and the first mip level)
    int max_pages = 16;   // more pages than this is an error (raise the texel size)
    double chart_radius = 512;   // texels a chart may reach from its seed triangle (at most half a page)
    double max_normal_angle = 90;   // degrees a chart's triangles may turn from its seed's normal
    double max_mismatch = 0.5;   // texels two nearby chart triangles may disagree on the surface they show
    // Conformal charts (0 disk_radius: unfolded charts only).
    double disk_spacing = 200;   // texels between the seeds of one round's disks, along the surface (halved each round)
    double disk_radius = 400;   // texels a disk may reach from its seed, along the surface
    double disk_curvature = 0.3;   // radians of Gaussian curvature (angle defect) a disk's interior vertices may hold
    double disk_bumpiness = 2;   // radians of absolute angle defect they may hold
    int disk_rounds = 6;   // rounds of disks over the triangles earlier rounds refused
    int min_disk = 64;   // triangles a disk (and what its layout keeps) needs to become a chart
    double max_stretch = 0.019;   // relative error in edge length a conformally laid out triangle may have
    int gap_chart = 64;   // charts at most this many texels wide and high go into gaps between bigger ones
    std::function<void(double)> progress;   // fraction done, from the calling thread
};

struct Chart {
    int page = 0;
    int x = 0, y = 0, width = 0, height = 0;   // placement on the page, gutter included
    std::vector<std::uint32_t> triangles;   // mesh triangle ids, in the order they joined
};

// Page texel (i, j) covers [i, i+1] x [j, j+1] in page coordinates, row j = 0 at the top of the
// image; its centre is (i + 0.5, j + 0.5). A triangle corner at page position q has glTF texture
// coordinates (q.x / width, q.y / height).
struct Atlas {
    double texel_size = 1;
    int gutter = 0;
    std::vector<std::array<int, 2>> pages;   // width, height of each page
    std::vector<Chart> charts;
    std::vector<std::uint32_t> triangle_chart;   // per mesh triangle
    std::vector<float> corners;   // 6 per triangle: page positions of its 3 corners
    // Per page, per texel (row-major): the triangle whose gutter-dilated footprint holds the texel
    // centre nearest (0 inside; ties to the chart's earlier triangle), or -1. No texel is within
    // the gutter of two charts.
    std::vector<std::vector<std::int32_t>> owner;
    long unfolded_edges = 0;   // mesh edges inside charts with both sides laid out continuously
    long seam_edges = 0;   // mesh edges whose two sides are laid out apart
};

// The texels of all the atlas's pages (width x height summed).
inline std::uint64_t page_texels(const Atlas& a)
{
    std::uint64_t n = 0;
    for (const auto& [w, h] : a.pages) n += std::uint64_t(w) * std::uint64_t(h);
    return n;
}

// Lays out every triangle of m. Throws InputError naming `source` when a triangle does not fit a
// page or the atlas needs more than max_pages pages. Deterministic: the same atlas at any thread
// count (chart growth and packing run on the calling thread; masks and turns in parallel).
Atlas build_atlas(const Mesh& m, const AtlasOptions& opt, const std::string& source);

// A counter-clockwise triangle laid out in the plane, ready for distance queries at many points.
class PlaneTriangle {
public:
    explicit PlaneTriangle(const Eigen::Vector2d* q);
    // Distance from p to the triangle (0 inside) and p's barycentric coordinates (extrapolated
    // outside). Where the distance exceeds `limit`, a lower bound above limit may be returned
    // instead (cheaply, from the edge lines alone) and bary is left unset.
    double distance(const Eigen::Vector2d& p, double* bary, double limit = 1e300) const { return distance(p.x(), p.y(), bary, limit); }
    double distance(double px, double py, double* bary, double limit = 1e300) const;

private:
    Eigen::Vector2d q_[3], n_[3];   // corners; unit inward normals of the edges opposite each corner
    double c_[3], h_[3];   // edge lines n.p + c (distance, positive inside); altitudes
};

// The squared distance from p to the segment ab, and the distance.
inline double segment_distance2(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b)
{
    const Eigen::Vector2d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    return (p - (a + s * ab)).squaredNorm();
}
inline double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return std::sqrt(segment_distance2(p, a, b)); }

inline double PlaneTriangle::distance(double px, double py, double* bary, double limit) const
{
    // (The point as two numbers, not a vector in memory: the baker calls this once per texel, and
    // a vector just written would be read back before its halves have landed.)
    double e[3], lower = 0;
    for (int k = 0; k < 3; ++k) {
        e[k] = n_[k].x() * px + n_[k].y() * py + c_[k];
        lower = std::max(lower, -e[k]);
    }
    if (lower > limit) return lower;
    for (int k = 0; k < 3; ++k) bary[k] = h_[k] != 0 ? e[k] / h_[k] : 1.0 / 3;
    if (lower == 0) return 0;
    const Eigen::Vector2d p(px, py);
    double best = 1e300;
    for (int k = 0; k < 3; ++k) best = std::min(best, segment_distance(p, q_[k], q_[(k + 1) % 3]));
    return best;
}

// The triangle across edge k (corners k, k+1) of every triangle, 3 per triangle, or -1 on a
// boundary (the lowest-numbered one where an edge is used twice the same way).
std::vector<std::int64_t> edge_neighbours(const Mesh& m);

// The mesh's total triangle area (world units squared): texels inside triangles ~ area / texel_size^2.
double surface_area(const Mesh& m);

}   // namespace homotex
