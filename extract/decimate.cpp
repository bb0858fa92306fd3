// Garland and Heckbert's quadric error decimation (through OpenMesh), with a binary module that
// measures each collapse against the field's level set (MATH.md §1-2).
#include "extract/decimate.h"

#include "core/error.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/MixedDecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace homotex {

namespace {
struct Traits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

Vec3 to_vec(const OMesh::Point& p) { return Vec3(p[0], p[1], p[2]); }

// The points of a triangle where its distance to the level set is measured (see surface_error).
template <class F>
void triangle_samples(const Vec3& a, const Vec3& b, const Vec3& c, F&& visit)
{
    const Vec3 m = (a + b + c) / 3.0;
    visit(a), visit(b), visit(c);
    visit(0.5 * (a + b)), visit(0.5 * (b + c)), visit(0.5 * (c + a));
    visit(m);
    visit(0.5 * (m + a)), visit(0.5 * (m + b)), visit(0.5 * (m + c));
}

template <class MeshT>
class ModLevelSetT : public OpenMesh::Decimater::ModBaseT<MeshT> {
public:
    DECIMATING_MODULE(ModLevelSetT, MeshT, SurfaceDistance);

    explicit ModLevelSetT(MeshT& mesh) : Base(mesh, true) { mesh.add_property(gnorm_); }
    ~ModLevelSetT() override { this->mesh().remove_property(gnorm_); }
    void configure(const SurfaceDistance* d, double max_error)
    {
        d_ = d;
        max_error_ = max_error;
    }
    // Every vertex's gradient norm, once: vertices do not move when an edge collapses.
    void initialize() override
    {
        MeshT& m = this->mesh();
        for (auto v : m.vertices()) m.property(gnorm_, v) = d_->gradient_norm(to_vec(m.point(v)));
    }

    float collapse_priority(const CollapseInfo& ci) override
    {
        // The surface a collapse makes is the faces around v0 that survive it, with v0 moved to
        // v1's position p1. Their points are checked as surface_error samples them, but those the
        // collapse does not move only once or not at all: the edge opposite p1 in each face, and
        // the edges from v1 to vl and vr, were there before; each new edge from p1 is shared by
        // two faces. Interior points first: they are the farthest from the old surface.
        const MeshT& m = this->mesh();
        const Vec3 p1 = to_vec(ci.p1);
        const double g1 = m.property(gnorm_, ci.v1);
        double g = 0;   // the smallest gradient norm at the corners of the face being checked
        auto far = [&](const Vec3& x) { return (g > 0 ? d_->estimate_with(x, g) : d_->estimate(x)) > max_error_; };
        for (auto fh : m.vf_range(ci.v0)) {
            if (fh == ci.fl || fh == ci.fr) continue;
            Vec3 p[3];
            int k = 0;
            g = g1;
            for (auto vh : m.fv_range(fh)) {
                p[k++] = vh == ci.v0 ? p1 : to_vec(m.point(vh));
                if (vh != ci.v0) g = std::min(g, m.property(gnorm_, vh));
            }
            const Vec3 c = (p[0] + p[1] + p[2]) / 3.0;
            if (far(c) || far(0.5 * (c + p[0])) || far(0.5 * (c + p[1])) || far(0.5 * (c + p[2]))) return float(Base::ILLEGAL_COLLAPSE);
        }
        for (auto vh : m.vv_range(ci.v0)) {
            if (vh == ci.v1 || (ci.vl.is_valid() && vh == ci.vl) || (ci.vr.is_valid() && vh == ci.vr)) continue;
            g = std::min(g1, m.property(gnorm_, vh));
            if (far(0.5 * (p1 + to_vec(m.point(vh))))) return float(Base::ILLEGAL_COLLAPSE);
        }
        return float(Base::LEGAL_COLLAPSE);
    }

private:
    const SurfaceDistance* d_ = nullptr;
    double max_error_ = 0;
    OpenMesh::VPropHandleT<double> gnorm_;
};
}  // namespace

double LevelSetDistance::estimate(const Vec3& x) const
{
    const Volume& v = ls_.field.volume();
    if ((x.array() < v.lo().array()).any() || (x.array() > v.hi().array()).any()) return 0;
    const FieldSample s = ls_.field.value_gradient(x);
    const double g = s.grad.norm();
    return g > 0 ? std::abs(s.value - ls_.iso) / g : std::numeric_limits<double>::infinity();
}

// The first-order estimate where it is small (and accurate), else the length of the walk onto the
// level set (the estimate is poor where the gradient is small).
double LevelSetDistance::measured(const Vec3& x) const
{
    const double est = estimate(x);
    const double h = ls_.field.min_spacing();
    if (est < 0.1 * h) return est;
    ProjectOptions po;
    po.max_steps = 100;
    po.max_distance = 20 * h;
    const std::optional<Vec3> P = project_to_level(ls_.field, ls_.iso, x, po);
    return P ? (*P - x).norm() : est;
}

double LevelSetDistance::estimate_with(const Vec3& x, double gradient_norm) const
{
    const Volume& v = ls_.field.volume();
    if ((x.array() < v.lo().array()).any() || (x.array() > v.hi().array()).any()) return 0;
    return std::abs(ls_.field.value(x) - ls_.iso) / gradient_norm;
}

double LevelSetDistance::gradient_norm(const Vec3& x) const { return ls_.field.value_gradient(x).grad.norm(); }

std::optional<Vec3> LevelSetDistance::normal(const Vec3& x) const { return outward_normal(ls_.field.value_gradient(x).grad, ls_.inside); }

SurfaceError surface_error(const Mesh& m, const LevelSet& ls) { return surface_error(m, LevelSetDistance(ls)); }

SurfaceError surface_error(const Mesh& m, const SurfaceDistance& dist)
{
    // Blocks of triangles in parallel, summed in block order: the same figures at any thread count.
    constexpr std::size_t block = 4096;
    const std::size_t nblocks = (m.triangle_count() + block - 1) / block;
    std::vector<SurfaceError> part(nblocks);
    std::vector<double> sums(nblocks, 0);
    tbb::parallel_for(std::size_t(0), nblocks, [&](std::size_t b) {
        SurfaceError& e = part[b];
        for (std::size_t t = b * block; t < std::min(m.triangle_count(), (b + 1) * block); ++t) {
            Vec3 p[3];
            for (int k = 0; k < 3; ++k) {
                const float* q = &m.positions[3 * std::size_t(m.indices[3 * t + std::size_t(k)])];
                p[k] = Vec3(q[0], q[1], q[2]);
            }
            triangle_samples(p[0], p[1], p[2], [&](const Vec3& x) {
                const double d = dist.measured(x);
                e.max = std::max(e.max, d);
                sums[b] += d;
                ++e.samples;
            });
        }
    });
    SurfaceError e;
    double sum = 0;
    for (std::size_t b = 0; b < nblocks; ++b) {
        e.max = std::max(e.max, part[b].max);
        e.samples += part[b].samples;
        sum += sums[b];
    }
    e.mean = e.samples ? sum / double(e.samples) : 0;
    return e;
}

Mesh decimate(const Mesh& in, const LevelSet& ls, const DecimateOptions& opt, DecimateReport* report)
{
    return decimate(in, LevelSetDistance(ls), opt, report);
}

Mesh decimate(const Mesh& in, const SurfaceDistance& dist, const DecimateOptions& opt, DecimateReport* report)
{
    const std::size_t before = in.triangle_count();
    std::size_t target = opt.max_triangles;
    if (target == 0 && opt.ratio > 0) target = std::size_t(std::llround(opt.ratio * double(before)));
    if (report) report->triangles_before = before;
    if (target == 0 || target >= before) {
        if (report) {
            report->triangles_after = before;
            report->error = surface_error(in, dist);
        }
        return in;
    }

    OMesh om;
    std::vector<OMesh::VertexHandle> vh(in.vertex_count());
    for (std::size_t i = 0; i < in.vertex_count(); ++i)
        vh[i] = om.add_vertex(OMesh::Point(in.positions[3 * i], in.positions[3 * i + 1], in.positions[3 * i + 2]));
    for (std::size_t t = 0; t < before; ++t) {
        const auto f = om.add_face(vh[in.indices[3 * t]], vh[in.indices[3 * t + 1]], vh[in.indices[3 * t + 2]]);
        HOMOTEX_CHECK(f.is_valid(), "decimate needs a manifold mesh (triangle " + std::to_string(t) + " rejected)");
    }

    omlog().disable();   // OpenMesh reports progress and stalls on its own streams
    omout().disable();
    omerr().disable();
    om.request_face_normals();
    om.update_face_normals();
    std::srand(1);
    OpenMesh::Decimater::MixedDecimaterT<OMesh> dec(om);
    OpenMesh::Decimater::ModQuadricT<OMesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<OMesh>::Handle flipping;
    typename ModLevelSetT<OMesh>::Handle level;
    dec.add(quadric);
    dec.add(flipping);
    dec.add(level);
    dec.module(quadric).unset_max_err();
    dec.module(flipping).set_max_normal_deviation(opt.max_normal_deviation);
    const double max_error = opt.max_error > 0 ? opt.max_error : 0.5 * dist.spacing();
    dec.module(level).configure(&dist, max_error);
    HOMOTEX_CHECK(dec.initialize(), "OpenMesh decimater did not initialise");
    // Multiple choice first (the best of 10 random candidates a step, OpenMesh's McDecimater): it
    // never ranks every candidate, and on the head at 200,000 triangles it is 40% faster than
    // OpenMesh's default mix (80% of the collapses so, the rest from a heap of all candidates) for
    // the same quality. Where random picks stop finding legal collapses (20 steps in a row) the
    // heap finishes the job.
    dec.decimate_to_faces(0, target, 1.0f);
    if (om.n_faces() > target) dec.decimate_to_faces(0, target, 0.0f);
    om.garbage_collection();

    Mesh out;
    out.positions.reserve(om.n_vertices() * 3);
    out.normals.reserve(om.n_vertices() * 3);
    om.update_face_normals();
    for (auto v : om.vertices()) {
        const auto& p = om.point(v);
        out.positions.insert(out.positions.end(), {float(p[0]), float(p[1]), float(p[2])});
        std::optional<Vec3> n = dist.normal(to_vec(p));
        if (!n) {
            // The faces' area-weighted normal.
            Vec3 sum = Vec3::Zero();
            for (auto f : om.vf_range(v)) {
                Vec3 q[3];
                int k = 0;
                for (auto w : om.fv_range(f)) q[k++] = to_vec(om.point(w));
                sum += (q[1] - q[0]).cross(q[2] - q[0]);
            }
            n = sum.norm() > 0 ? Vec3(sum.normalized()) : Vec3::UnitZ();
        }
        out.normals.insert(out.normals.end(), {float(n->x()), float(n->y()), float(n->z())});
    }
    for (auto f : om.faces())
        for (auto v : om.fv_range(f)) out.indices.push_back(std::uint32_t(v.idx()));
    if (report) {
        report->triangles_after = out.triangle_count();
        report->reached_target = out.triangle_count() <= target;
        report->error = surface_error(out, dist);
    }
    return out;
}

}  // namespace homotex
