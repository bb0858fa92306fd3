// Per chart: every texel within the gutter of a triangle belongs to the nearest one (inside wins);
// its centre, with barycentric coordinates from that triangle's layout (extrapolated beyond the
// edge for gutter texels), is carried to the surface by the surface's evaluator (the level set's
// projection, or the patch's (u, v)) and shaded there.
#include "bake/texel_bake.h"

#include "core/bezier.h"
#include "core/error.h"
#include "core/huge_pages.h"
#include "core/mapping_lanes.h"
#include "extract/patch_joins.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <span>
#include <string>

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

// A texel's evaluation: the point it is mapped at and what the frame there is made of.
struct Evaluated {
    Vec3 P = Vec3::Zero();
    const FieldSample* sample = nullptr;   // the frame is frame_from_sample(P, *sample, inside) (the evaluator's, until its next batch) ...
    const SurfaceFrame* frame = nullptr;   // ... or this one (the evaluator's, as the sample) ...
    const SurfaceFrame* plane = nullptr;   // ... or this one (the triangle's plane) moved to P
    bool planar = false;   // mapped with the triangle's own plane
    double moved2 = 0;   // squared world units from the triangle's point to the frame's
    const SurfaceFrame* given() const { return frame ? frame : plane; }
    SurfaceFrame made(Inside inside) const
    {
        if (sample) return frame_from_sample(P, *sample, inside);
        SurfaceFrame f = *given();
        f.P = P;
        return f;
    }
};

// The frame of a triangle's own plane (N, T1, T2; P and the curvature left to the texel), for
// the texels no surface frame reaches: made the first time one of the triangle's texels needs it
// (the owning triangle changes every few texels, most triangles never need it).
class TrianglePlane {
public:
    void reset(const Vec3* P)
    {
        P_ = P;
        ready_ = false;
    }
    const SurfaceFrame& frame()
    {
        if (!ready_) {
            const Vec3 n = (P_[1] - P_[0]).cross(P_[2] - P_[0]);
            frame_.N = n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitZ();
            tangent_basis(frame_.N, frame_.T1, frame_.T2);
            frame_.orthonormal = true;
            ready_ = true;
        }
        return frame_;
    }

private:
    const Vec3* P_ = nullptr;
    SurfaceFrame frame_{};
    bool ready_ = false;
};

// The evaluation of the texel whose point on the triangle is X: the surface's frame (or sample)
// when there is one, else the triangle's plane frame at X (clamped into the box).
// (Written into the batch's entry in place: an Evaluated is a few hundred bytes, and a temporary
// would be zeroed and copied for every texel.)
void set_planar(Evaluated& e, const SurfaceFrame& plane, const Vec3& X, const Box& box)
{
    e.sample = nullptr;
    e.frame = nullptr;
    e.plane = &plane;
    e.P = X.cwiseMax(box.lo).cwiseMin(box.hi);
    e.planar = true;
    e.moved2 = 0;
}
void set_evaluated(Evaluated& e, const std::optional<SurfaceFrame>& frame, TrianglePlane& plane, const Vec3& X, const Box& box)
{
    if (!frame) return set_planar(e, plane.frame(), X, box);
    e.sample = nullptr;
    e.plane = nullptr;
    e.P = frame->P;
    e.moved2 = (frame->P - X).squaredNorm();
    e.frame = &*frame;
    e.planar = false;
}
void set_evaluated(Evaluated& e, const SurfaceSample& q, const Vec3& X)
{
    e.frame = nullptr;
    e.plane = nullptr;
    e.P = q.P;
    e.moved2 = (q.P - X).squaredNorm();
    e.sample = &q.s;   // (not a copy: 2.5% of a texel's time on 1 thread)
    e.planar = false;
}

// The atlas's pages, every texel the background colour (what no texel evaluation reaches).
std::vector<Image> blank_pages(const Atlas& atlas, int channels, const Color& background)
{
    std::vector<Image> pages;
    for (const auto& [w, h] : atlas.pages) {
        Image img;
        img.width = w;
        img.height = h;
        img.channels = channels;
        reserve_huge(img.pixels, std::size_t(w) * std::size_t(h) * std::size_t(channels));   // written once, 100 MB on the head
        img.pixels.resize(std::size_t(w) * std::size_t(h) * std::size_t(channels));
        // (Row by row in parallel, three or four stores a pixel: not a division per float.)
        tbb::parallel_for(0, h, [&](int y) {
            float* p = img.at(0, y);
            if (channels == 4)
                for (int x = 0; x < w; ++x, p += 4) p[0] = background[0], p[1] = background[1], p[2] = background[2], p[3] = background[3];
            else
                for (int x = 0; x < w; ++x, p += 3) p[0] = background[0], p[1] = background[1], p[2] = background[2];
        });
        pages.push_back(std::move(img));
    }
    return pages;
}

// What the loop asks of the surface, one evaluator per chart:
//   static constexpr std::size_t batch              how many texels it evaluates at once
//   void chart(std::span<const std::uint32_t> t)    the chart's triangles (texels name them by position in t)
//   void add(std::size_t i, const double b[3], double dist)  a texel of triangle t[i] at barycentric b (dist > 0: gutter)
//   void frames(std::span<Evaluated> out)           the frames of the texels added, in order; then none
//                                                   (their samples the evaluator's, until its next call)
//   std::optional<SurfaceFrame> near(const Vec3& X) the frame nearest X (measure_scale's steps)
template <class MakeEvaluator>
TexelBakeResult bake_with(const Atlas& atlas, const Image& pattern, const TexelBakeOptions& opt, Inside inside, const MakeEvaluator& make_evaluator)
{
    HOMOTEX_CHECK(pattern.width > 0 && pattern.channels > 0, "empty pattern");
    TexelBakeResult res;
    const int channels = pattern.channels == 2 || pattern.channels == 4 ? 4 : 3;
    res.pages = blank_pages(atlas, channels, mean_colour(pattern));

    struct ChartOut {
        long inside = 0, gutter = 0, planar = 0;
        double max_move2 = 0;
        std::vector<ScaleSample> scale;
    };
    std::vector<ChartOut> out(atlas.charts.size());
    // measure_scale's step: a twentieth of a texel, so the differences are the Jacobian's, not the
    // pattern's average over a texel (the mirrored tiling turns every fraction of an instance).
    const double step = 0.05 * atlas.texel_size;
    std::atomic<long> done{0};
    std::mutex progress_mutex;
    const long total = long(atlas.charts.size());
    // Each triangle's position in its chart's list.
    std::vector<std::uint32_t> local(atlas.triangle_chart.size());
    for (const Chart& c : atlas.charts)
        for (std::size_t i = 0; i < c.triangles.size(); ++i) local[c.triangles[i]] = std::uint32_t(i);

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, atlas.charts.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
        // The evaluator and the batch, made once for the range's charts (tens of kilobytes each,
        // zeroed when made): nothing in them carries from one chart to the next.
        auto ev = make_evaluator();
        using Ev = decltype(ev);
        // Batches go through map_lanes (the same bits as shade_frame, fewer instructions).
        const bool lanes = Ev::batch > 1 && opt.map.kind == MappingKind::homotopy;
        const FrameAt frame_at = [&ev](const Vec3& X) { return ev.near(X); };
        // The texels waiting for evaluation, and their results.
        struct Pending {
            int x, y;
            double dist;
        };
        std::array<Pending, Ev::batch> pending;
        std::array<Evaluated, Ev::batch> evaluated;
        std::array<LanePoint, Ev::batch> points;
        std::array<Vec2, Ev::batch> uv;
        std::vector<PlaneTriangle> tris;
        for (std::size_t ci = r.begin(); ci != r.end(); ++ci) {
            const Chart& c = atlas.charts[ci];
            ChartOut& o = out[ci];
            const std::vector<std::int32_t>& owner = atlas.owner[std::size_t(c.page)];
            const int pw = atlas.pages[std::size_t(c.page)][0], ph = atlas.pages[std::size_t(c.page)][1];
            Image& page = res.pages[std::size_t(c.page)];
            std::size_t n = 0;
            auto flush = [&] {
                ev.frames(std::span(evaluated.data(), n));
                if (lanes) {
                    // The homotopy mapping, four texels at a time in the lanes of one computation.
                    for (std::size_t l = 0; l < n; ++l) {
                        const Evaluated& e = evaluated[l];
                        points[l] = {e.P, e.sample, e.sample ? nullptr : e.given()};
                    }
                    for (std::size_t k = 0; k < n; k += map_lanes_width) {
                        const std::size_t m = std::min(map_lanes_width, n - k);
                        map_lanes(std::span(points.data() + k, m), inside, opt.map, std::span(uv.data() + k, m));
                    }
                }
                for (std::size_t l = 0; l < n; ++l) {
                    const Pending& p = pending[l];
                    const Evaluated& e = evaluated[l];
                    if (e.planar)
                        ++o.planar;
                    else if (p.dist == 0)
                        o.max_move2 = std::max(o.max_move2, e.moved2);   // (a gutter texel's point is extrapolated off the surface)
                    const Color col = lanes ? sample_pattern(pattern, uv[l][0], uv[l][1]) : shade_frame(e.made(inside), opt.map, pattern);
                    if (!e.planar && p.dist == 0 && opt.scale_every > 0 && picked(c.page, p.x, p.y, opt.scale_every))
                        if (auto sc = measure_scale(frame_at, e.made(inside), opt.map, step)) o.scale.push_back(*sc);
                    (p.dist == 0 ? o.inside : o.gutter) += 1;
                    float* dst = page.at(p.x, p.y);
                    // (Three or four stores: a loop of either length becomes a library call per texel.)
                    dst[0] = col[0];
                    dst[1] = col[1];
                    dst[2] = col[2];
                    if (channels == 4) dst[3] = col[3];
                }
                n = 0;
            };
            // The chart's triangles laid out for distance queries, and the evaluator's view of
            // them, made once for the chart (a loop of independent steps, so the memory they read
            // arrives in parallel; the texels revisit each triangle on every row it spans).
            tris.clear();
            tris.reserve(c.triangles.size());
            for (const std::uint32_t t : c.triangles) {
                __builtin_prefetch(&local[t]);   // read by every texel of the triangle
                V2 q[3];
                for (int j = 0; j < 3; ++j) q[j] = V2(atlas.corners[6 * t + 2 * j], atlas.corners[6 * t + 2 * j + 1]);
                tris.emplace_back(q);
            }
            ev.chart(c.triangles);
            std::int32_t last = -1;   // the last texel's triangle, this chart's, at place i of its list
            std::uint32_t i = 0;
            const int rows = std::min(c.height, ph - c.y);
            for (int y = 0; y < rows; ++y) {
                const std::int32_t* row = owner.data() + std::size_t(c.y + y) * std::size_t(pw) + std::size_t(c.x);
                // The row after next, on its way into the cache while this one is evaluated (rows
                // are a page's width apart, too far for the hardware to guess).
                if (y + 2 < rows)
                    for (int x = 0; x < c.width; x += 16) __builtin_prefetch(row + 2 * std::size_t(pw) + std::size_t(x));
                for (int x = 0; x < c.width; ++x) {
                    const std::int32_t own = row[x];
                    if (own < 0) continue;
                    // The rectangles of charts may overlap, their texels not: the triangle is
                    // this chart's if it is at its place in this chart's list (known already when
                    // it is the texel before's, as it mostly is).
                    if (own != last) {
                        const std::uint32_t j = local[std::size_t(own)];
                        if (j >= c.triangles.size() || c.triangles[j] != std::uint32_t(own)) continue;
                        last = own;
                        i = j;
                    }
                    if (n == Ev::batch) flush();
                    double b[3] = {0, 0, 0};
                    const double dist = tris[i].distance(c.x + x + 0.5, c.y + y + 0.5, b);
                    ev.add(i, b, dist);
                    pending[n++] = {c.x + x, c.y + y, dist};
                }
            }
            flush();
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
        res.max_move = std::max(res.max_move, std::sqrt(o.max_move2));   // (the root of the largest square is the largest root)
        res.scale.insert(res.scale.end(), o.scale.begin(), o.scale.end());
    }
    return res;
}

// Level sets: the triangle's point, projected onto the level set (or mapped where it is, for a
// carved surface), 64 texels at a time (8 at a time was 6-9% slower on the head: each batch's
// loops and calls cost the same however many texels they carry). Texels beyond the grid's faces
// are the caps' that close a surface at its border (Marching Cubes' padding, half a voxel out):
// the field has no surface there, and the clamped one beyond a face is the rim extruded along the
// face's normal, so projecting a cap texel would move it sideways onto the rim (a band a voxel
// wide, constant along the radius). They are mapped with the face's plane, where they are, as the
// ray-caster maps the rays that enter the grid inside the object; the pattern turns from the
// surface's mapping to the cap's on the face's plane, at the rim.
struct LevelSetEvaluator {
    static constexpr std::size_t batch = project_batch_most;
    struct Triangle {
        Vec3 P[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
        TrianglePlane plane;
    };
    struct Lane {
        double b[3];
        double dist;
        std::size_t tri;   // in the chart's list
        std::size_t slot;   // in X, q: the projected texels' (no_slot for caps)
        int face;   // a cap texel's grid face (faces[face]), else -1
        Vec3 X;   // the texel's point on its triangle
    };
    static constexpr std::size_t no_slot = std::size_t(-1);

    const Mesh& m;
    const LevelSet& surface;
    const TexelBakeOptions& opt;
    std::array<SurfaceFrame, 6> faces;   // face_frame of each of the grid's faces
    ProjectOptions near_surface;
    std::vector<Triangle> triangles;   // the chart's
    std::array<Lane, batch> lanes;
    std::array<Vec3, batch> X;   // the projected texels' points on their triangles
    std::array<const ProjectOptions*, batch> po;   // and how far they may move (all: near_surface)
    std::array<std::optional<SurfaceSample>, batch> q;   // the batch's samples (kept: not made anew for every batch)
    std::array<std::optional<SurfaceFrame>, batch> made;   // and frames, where a texel has no sample
    std::size_t n = 0, projected = 0;

    LevelSetEvaluator(const Mesh& mesh, const LevelSet& ls, const TexelBakeOptions& o) : m(mesh), surface(ls), opt(o)
    {
        for (int f = 0; f < 6; ++f) faces[std::size_t(f)] = face_frame(f);
        po.fill(&near_surface);
    }
    std::optional<SurfaceFrame> at(const Vec3& P, const ProjectOptions& options) const
    {
        // The level set may reach a little beyond the box where the volume touches the grid's
        // border (the field's clamp continues it); such points are mapped from the box's nearest point.
        return opt.project ? mapping_frame(surface, opt.mapping_field, opt.map.box, P, options) : mapping_frame_at(surface, opt.mapping_field, opt.map.box, P);
    }
    void chart(std::span<const std::uint32_t> ts)
    {
        triangles.clear();   // (the planes point into it: no reallocation after this)
        triangles.resize(ts.size());
        for (std::size_t i = 0; i < ts.size(); ++i) {
            Triangle& tr = triangles[i];
            for (int j = 0; j < 3; ++j) tr.P[j] = mesh_vertex(m, m.indices[3 * ts[i] + std::size_t(j)]);
            tr.plane.reset(tr.P);
        }
    }
    void add(std::size_t i, const double* b, double dist)
    {
        const Triangle& tr = triangles[i];
        const Vec3 x = b[0] * tr.P[0] + b[1] * tr.P[1] + b[2] * tr.P[2];
        const int face = beyond_face(surface.field.volume(), x);
        std::size_t slot = no_slot;
        if (face < 0) {
            slot = projected++;
            X[slot] = x;
        }
        lanes[n++] = {{b[0], b[1], b[2]}, dist, i, slot, face, x};
    }
    void frames(std::span<Evaluated> out)
    {
        HOMOTEX_CHECK(out.size() == n, "batch of " + std::to_string(n));
        if (opt.project)
            mapping_samples(surface, opt.mapping_field, opt.map.box, std::span<const Vec3>(X.data(), projected),
                            std::span<const ProjectOptions* const>(po.data(), projected), std::span(q.data(), projected));
        for (std::size_t l = 0; l < n; ++l) {
            const Lane& ln = lanes[l];
            Triangle& tr = triangles[ln.tri];
            if (ln.face >= 0) {
                set_planar(out[l], faces[std::size_t(ln.face)], ln.X, opt.map.box);
                continue;
            }
            if (opt.project && q[ln.slot]) {
                set_evaluated(out[l], *q[ln.slot], ln.X);
                continue;
            }
            std::optional<SurfaceFrame>& f = made[l];
            f.reset();
            if (!opt.project) f = mapping_frame_at(surface, opt.mapping_field, opt.map.box, ln.X);
            if (!f && ln.dist > 0) {
                // Beyond a sharp feature the extrapolated point can miss: try the nearest point of the triangle.
                double c[3];
                for (int k = 0; k < 3; ++k) c[k] = std::max(ln.b[k], 0.0);
                const double s = c[0] + c[1] + c[2];
                f = near((c[0] * tr.P[0] + c[1] * tr.P[1] + c[2] * tr.P[2]) / s);
            }
            // Texels no projection reaches: the triangle's own plane.
            set_evaluated(out[l], f, tr.plane, ln.X, opt.map.box);
        }
        n = projected = 0;
    }
    std::optional<SurfaceFrame> near(const Vec3& X) const { return at(X, near_surface); }
};

// Patches: the texel's (u, v) on the triangle's patch, from the corners' (u, v); beyond the
// patch's edge (gutter texels) the patch's own polynomial continues it. The frame is joined_frame's.
// One texel at a time (near() starts from the last texel's (u, v)).
struct PatchEvaluator {
    static constexpr std::size_t batch = 1;
    const PatchMesh& pm;
    const std::vector<BezierPatch>& patches;
    const PatchTopology& topo;
    const TexelBakeOptions& opt;
    int index = 0;   // the triangle's patch
    const float* q = nullptr;
    Vec3 P[3] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
    TrianglePlane plane{};
    Vec2 last = Vec2::Zero();   // the last texel's (u, v): where near() starts
    Vec3 X = Vec3::Zero();   // the last texel's point on the triangle
    std::optional<SurfaceFrame> made{};   // the last texel's frame
    std::span<const std::uint32_t> triangles{};   // the chart's
    std::uint32_t current = std::uint32_t(-1);   // the triangle P, q and plane are of

    std::optional<SurfaceFrame> at(double u, double v) const
    {
        std::optional<SurfaceFrame> f = joined_frame(patches, topo, index, u, v, opt.join_blend);
        if (f) f->P = f->P.cwiseMax(opt.map.box.lo).cwiseMin(opt.map.box.hi);
        return f;
    }
    void chart(std::span<const std::uint32_t> ts) { triangles = ts; }
    void add(std::size_t i, const double* b, double)
    {
        const std::uint32_t t = triangles[i];
        if (t != current) {
            index = int(pm.patch[t]);
            q = &pm.params[6 * std::size_t(t)];
            for (int j = 0; j < 3; ++j) P[j] = mesh_vertex(pm.mesh, pm.mesh.indices[3 * t + std::size_t(j)]);
            plane.reset(P);
            current = t;
        }
        last = Vec2(b[0] * q[0] + b[1] * q[2] + b[2] * q[4], b[0] * q[1] + b[1] * q[3] + b[2] * q[5]);
        X = b[0] * P[0] + b[1] * P[1] + b[2] * P[2];
    }
    void frames(std::span<Evaluated> out)
    {
        if (out.empty()) return;
        made = at(last.x(), last.y());
        set_evaluated(out[0], made, plane, X, opt.map.box);
    }
    // Gauss-Newton on |S(u, v) - X|^2 from the last texel's (u, v).
    std::optional<SurfaceFrame> near(const Vec3& X) const
    {
        Vec2 uv = last;
        for (int it = 0; it < 12; ++it) {
            const PatchPoint s = evaluate(patches[std::size_t(index)], uv.x(), uv.y());
            Eigen::Matrix<double, 3, 2> J;
            J << s.Su, s.Sv;
            const Eigen::Matrix2d JtJ = J.transpose() * J;
            if (!(std::abs(JtJ.determinant()) > 1e-30)) return std::nullopt;
            const Vec2 d = JtJ.ldlt().solve(J.transpose() * (X - s.S));
            uv += d;
            if (d.norm() < 1e-12) break;
        }
        return at(uv.x(), uv.y());
    }
};

}   // namespace

TexelBakeResult bake_texels(const Mesh& m, const Atlas& atlas, const LevelSet& surface, const Image& pattern, const TexelBakeOptions& opt)
{
    return bake_with(atlas, pattern, opt, surface.inside, [&] { return LevelSetEvaluator(m, surface, opt); });
}

TexelBakeResult bake_patch_texels(const PatchMesh& pm, const std::vector<BezierPatch>& patches, const PatchTopology& topo, const Atlas& atlas,
                                  const Image& pattern, const TexelBakeOptions& opt)
{
    return bake_with(atlas, pattern, opt, Inside::greater, [&] { return PatchEvaluator{pm, patches, topo, opt}; });   // (patch frames come made)
}

}   // namespace homotex
