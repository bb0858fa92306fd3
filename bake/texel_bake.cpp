// Per chart: every texel within the gutter of a triangle belongs to the nearest one (inside wins);
// its centre, carried to space by that triangle's affine map (extrapolated beyond the edge for
// gutter texels), is projected onto the level set and shaded there.
#include "bake/texel_bake.h"

#include "core/error.h"
#include "core/huge_pages.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

namespace homotex {

namespace {

using V2 = Eigen::Vector2d;

// A deterministic thinning of texels, without the aliasing a regular grid would have.
bool picked(int page, int x, int y, int every)
{
    std::uint64_t z = (std::uint64_t(page) << 48) ^ (std::uint64_t(y) << 24) ^ std::uint64_t(x);
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return z % std::uint64_t(every) == 0;
}

Color mean_colour(const Image& img)
{
    Color c{0, 0, 0, 0};
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double px = img.width > 1 ? double(x) / (img.width - 1) : 0, py = img.height > 1 ? double(y) / (img.height - 1) : 0;
            const Color s = sample_pattern(img, px, py);
            for (int k = 0; k < 4; ++k) c[std::size_t(k)] += s[std::size_t(k)];
        }
    for (float& v : c) v /= float(std::max(1, img.width * img.height));
    return c;
}

}  // namespace

TexelBakeResult bake_texels(const Mesh& m, const Atlas& atlas, const LevelSet& surface, const Image& pattern, const TexelBakeOptions& opt)
{
    HOMOTEX_CHECK(pattern.width > 0 && pattern.channels > 0, "empty pattern");
    TexelBakeResult res;
    const int channels = pattern.channels == 2 || pattern.channels == 4 ? 4 : 3;
    const Color background = mean_colour(pattern);
    for (const auto& [w, h] : atlas.pages) {
        Image img;
        img.width = w;
        img.height = h;
        img.channels = channels;
        reserve_huge(img.pixels, std::size_t(w) * std::size_t(h) * std::size_t(channels));   // written once, 100 MB on the head
        img.pixels.resize(std::size_t(w) * std::size_t(h) * std::size_t(channels));
        for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = background[i % std::size_t(channels)];
        res.pages.push_back(std::move(img));
    }

    struct ChartOut {
        long inside = 0, gutter = 0, planar = 0;
        double max_move = 0;
        std::vector<ScaleSample> scale;
    };
    std::vector<ChartOut> out(atlas.charts.size());
    // The level set may reach a little beyond the box where the volume touches the grid's border
    // (the field's clamp continues it); such points are mapped from the box's nearest point.
    const Box& box = opt.map.box;
    // Cap texels (below) look for the level set only within a voxel: near the rim it continues
    // there (the field's clamp extends it), farther in there is none to find.
    ProjectOptions near_cap;
    near_cap.max_distance = surface.field.min_spacing();
    auto frame_with = [&](const Vec3& X, const ProjectOptions& po) {
        return opt.project ? mapping_frame(surface, opt.mapping_field, box, X, po) : mapping_frame_at(surface, opt.mapping_field, box, X);
    };
    const FrameAt frame_at = [&](const Vec3& X) { return frame_with(X, ProjectOptions{}); };
    const Vec3 grid_lo = surface.field.volume().lo(), grid_hi = surface.field.volume().hi();
    const double step = 0.5 * atlas.texel_size;
    std::atomic<long> done{0};
    std::mutex progress_mutex;
    const long total = long(atlas.charts.size());

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, atlas.charts.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t ci = r.begin(); ci != r.end(); ++ci) {
            const Chart& c = atlas.charts[ci];
            ChartOut& o = out[ci];
            const std::vector<std::int32_t>& owner = atlas.owner[std::size_t(c.page)];
            const int pw = atlas.pages[std::size_t(c.page)][0], ph = atlas.pages[std::size_t(c.page)][1];
            Image& page = res.pages[std::size_t(c.page)];
            // The owning triangle changes rarely from one texel to the next: its layout, corners and
            // whether it is a cap are kept until it does. Triangles wholly outside the grid are the
            // caps that close a surface at its border: the field has no surface there, but near the rim.
            std::int64_t cached = -1;
            std::optional<PlaneTriangle> tri;
            Vec3 P[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
            bool cap = false;
            auto off_grid = [&](const Vec3& p) { return (p.array() < grid_lo.array()).any() || (p.array() > grid_hi.array()).any(); };
            for (int y = 0; y < std::min(c.height, ph - c.y); ++y)
                for (int x = 0; x < c.width; ++x) {
                    const std::int32_t own = owner[std::size_t(c.y + y) * std::size_t(pw) + std::size_t(c.x + x)];
                    if (own < 0 || atlas.triangle_chart[std::size_t(own)] != ci) continue;   // the rectangles of charts may overlap, their texels not
                    const auto t = std::uint32_t(own);
                    if (cached != own) {
                        V2 q[3];
                        for (int j = 0; j < 3; ++j) q[j] = V2(atlas.corners[6 * t + 2 * j], atlas.corners[6 * t + 2 * j + 1]);
                        tri.emplace(q);
                        for (int j = 0; j < 3; ++j) P[j] = mesh_vertex(m, m.indices[3 * t + std::size_t(j)]);
                        cap = off_grid(P[0]) && off_grid(P[1]) && off_grid(P[2]);
                        cached = own;
                    }
                    double b[3] = {0, 0, 0};
                    const double dist = tri->distance(V2(c.x + x + 0.5, c.y + y + 0.5), b);
                    const Vec3 X = b[0] * P[0] + b[1] * P[1] + b[2] * P[2];
                    std::optional<SurfaceFrame> fr = frame_with(X, cap ? near_cap : ProjectOptions{});
                    if (!fr && !cap && dist > 0) {
                        // Beyond a sharp feature the extrapolated point can miss: try the nearest
                        // point of the triangle.
                        for (double& v : b) v = std::max(v, 0.0);
                        const double s = b[0] + b[1] + b[2];
                        fr = frame_at((b[0] * P[0] + b[1] * P[1] + b[2] * P[2]) / s);
                    }
                    bool planar = false;
                    if (!fr) {
                        // Off the level set (caps, and texels no projection reaches): mapped with the
                        // triangle's own plane.
                        SurfaceFrame pf;
                        pf.P = X.cwiseMax(box.lo).cwiseMin(box.hi);
                        const Vec3 n = (P[1] - P[0]).cross(P[2] - P[0]);
                        pf.N = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitZ();
                        tangent_basis(pf.N, pf.T1, pf.T2);
                        fr = pf;
                        planar = true;
                        ++o.planar;
                    } else {
                        o.max_move = std::max(o.max_move, (fr->P - X).norm());
                    }
                    const Color col = shade_frame(*fr, opt.map, pattern);
                    if (!planar && dist == 0 && opt.scale_every > 0 && picked(c.page, c.x + x, c.y + y, opt.scale_every))
                        if (auto sc = measure_scale(frame_at, *fr, opt.map, step)) o.scale.push_back(*sc);
                    (dist == 0 ? o.inside : o.gutter) += 1;
                    float* dst = page.at(c.x + x, c.y + y);
                    for (int k = 0; k < channels; ++k) dst[k] = col[std::size_t(k)];
                }
            const long d = ++done;
            if (opt.progress && d % 16 == 0) {
                std::unique_lock lock(progress_mutex, std::try_to_lock);
                if (lock) opt.progress(double(d) / double(total));
            }
        }
    });
    for (const ChartOut& o : out) {
        res.inside_texels += o.inside;
        res.gutter_texels += o.gutter;
        res.planar_texels += o.planar;
        res.max_move = std::max(res.max_move, o.max_move);
        res.scale.insert(res.scale.end(), o.scale.begin(), o.scale.end());
    }
    return res;
}

}  // namespace homotex
