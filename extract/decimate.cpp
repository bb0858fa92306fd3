// Garland and Heckbert's quadric error decimation (through OpenMesh), with a binary module that
// measures each collapse against the field's level set (docs/mapping.md §1-2).
#include "extract/decimate.h"

#include "core/error.h"
#include "core/memory.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModBaseT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <OpenMesh/Tools/Decimater/Observer.hh>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <span>
#include <vector>

namespace homotex {

namespace {
// The decimater's peak beside its input, per input triangle: measured 108 bytes on a 512^3 ball
// (885,788 triangles halved) and 46 on ch2better (2,156,456 to a tenth), VmHWM reset before the
// call (2026-12-22, docs/measurements.md); the slabs' OpenMesh copies, their quadrics and heaps.
constexpr std::uint64_t decimate_bytes_per_triangle = 128;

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
}   // namespace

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

namespace {
// The faces removed so far, over all parts and rounds, for DecimateOptions::progress.
class Tally {
public:
    Tally(const std::function<void(double)>& progress, std::size_t to_remove) : progress_(progress), total_(double(std::max<std::size_t>(1, to_remove))) {}
    void removed(std::size_t faces)
    {
        if (!progress_) return;
        done_ += faces;
        // (Read under the lock: what one report says is never less than the report before.)
        std::unique_lock lock(mutex_, std::try_to_lock);
        if (lock) progress_(std::min(1.0, double(done_.load()) / total_));
    }

private:
    const std::function<void(double)>& progress_;
    double total_;
    std::atomic<std::size_t> done_{0};
    std::mutex mutex_;
};

// OpenMesh's way of reporting the heap's collapses (every 256th), into a Tally: two faces each.
class HeapReport : public OpenMesh::Decimater::Observer {
public:
    explicit HeapReport(Tally& t) : Observer(256), tally_(t) {}
    void notify(std::size_t step) override
    {
        tally_.removed(2 * (step - last_));
        last_ = step;
    }

private:
    Tally& tally_;
    std::size_t last_ = 0;
};

// OpenMesh's decimater (its modules, legality checks and collapses) with OpenMesh's multiple-choice
// step (McDecimaterT: the best of 10 random candidate halfedges a step) driven by random numbers of
// its own: McDecimaterT draws from the process's rand(), which parts decimated side by side on
// threads would share, each part then decimating differently at every thread count. The heap of
// all candidates (DecimaterT, deterministic) is there to finish what random picks cannot.
class Decimater : public OpenMesh::Decimater::DecimaterT<OMesh> {
public:
    Decimater(OMesh& m, std::uint64_t seed, Tally& tally)
        : OpenMesh::Decimater::BaseDecimaterT<OMesh>(m), DecimaterT(m), faces_(m.n_faces()), state_(seed), tally_(tally)
    {
    }

    // The modules as multiple_choice_to_faces asks them: the priority (quadric) one for every
    // candidate, the binary ones (normal flipping, level set: costly) in this order for the best
    // candidates only, until one passes.
    void set_modules(Module* priority, std::vector<Module*> binary)
    {
        priority_ = priority;
        binary_ = std::move(binary);
    }

    // Multiple choice until the mesh has at most nf faces or no step in 21 found a legal collapse;
    // the candidates drawn from `from` where given, those of them that still leave a selected
    // vertex (a collapse hands the removed vertex's halfedges to the kept one), else from all
    // halfedges, garbage collected as they go so that draws keep finding live ones. A step
    // collapses the candidate of least energy that every module allows (among equal energies the
    // first drawn), as OpenMesh's McDecimaterT does; the binary modules are asked in order of
    // energy and only until one candidate passes, not for all ten.
    void multiple_choice_to_faces(std::size_t nf_target, std::span<const OMesh::HalfedgeHandle> from = {})
    {
        OMesh& m = mesh();
        HOMOTEX_CHECK(priority_ != nullptr, "Decimater::set_modules first");
        std::size_t& nf = faces_;   // m.n_faces() counts the deleted ones until garbage collection
        int idle = 0;
        struct Candidate {
            float energy;
            OMesh::HalfedgeHandle h;
        };
        while (nf > nf_target && idle <= 20) {
            if (from.empty() && 2 * nf < m.n_faces()) m.garbage_collection();
            const std::uint64_t n = from.empty() ? m.n_halfedges() : from.size();
            std::array<Candidate, 10> drawn;
            int count = 0;
            for (int i = 0; i < 10; ++i) {
                const std::size_t k = std::size_t((std::uint64_t(next()) * n) >> 32);
                const OMesh::HalfedgeHandle h = from.empty() ? OMesh::HalfedgeHandle(int(k)) : from[k];
                if (m.status(h).deleted() || (!from.empty() && !m.status(m.from_vertex_handle(h)).selected())) continue;
                const CollapseInfo ci(m, h);
                if (!legal(ci) || !keeps_seams(ci)) continue;
                const float e = priority_->collapse_priority(ci);
                if (e != float(Module::ILLEGAL_COLLAPSE) && e < std::numeric_limits<float>::max()) drawn[std::size_t(count++)] = {e, h};
            }
            std::stable_sort(drawn.begin(), drawn.begin() + count, [](const Candidate& a, const Candidate& b) { return a.energy < b.energy; });
            OMesh::HalfedgeHandle best;
            for (int i = 0; i < count && !best.is_valid(); ++i) {
                const CollapseInfo ci(m, drawn[std::size_t(i)].h);
                if (std::all_of(binary_.begin(), binary_.end(), [&](Module* b) { return b->collapse_priority(ci) >= 0; })) best = drawn[std::size_t(i)].h;
            }
            if (!best.is_valid()) {
                ++idle;
                continue;
            }
            idle = 0;
            CollapseInfo ci(m, best);
            const std::size_t removed = m.is_boundary(ci.v0v1) || m.is_boundary(ci.v1v0) ? 1 : 2;
            nf -= removed;
            if ((unreported_ += removed) >= 512) tally_.removed(unreported_), unreported_ = 0;
            preprocess_collapse(ci);
            m.collapse(best);
            for (auto f : m.vf_range(ci.v1))
                if (!m.status(f).deleted()) m.set_normal(f, m.calc_face_normal(f));
            postprocess_collapse(ci);
        }
    }

private:
    // OpenMesh's BaseDecimaterT::is_collapse_legal and TriConnectivity::is_collapse_ok, the same
    // tests in the same order, here in full: Debian builds libOpenMeshCore with its assertions on,
    // and there every status() call compares two type names as freshly built strings (the
    // library's is_collapse_ok took 12% of the head's extraction, malloc, free and memcmp under it 9% more).
    // This code, built with NDEBUG, reads the flags directly; no flag is written (OpenMesh's
    // one-ring test tags vertices; nothing here reads tags).
    bool legal(const CollapseInfo& ci)
    {
        const OMesh& m = mesh();
        if (m.status(ci.v0).locked() || !link_condition(ci.v0v1)) return false;
        if (ci.vl.is_valid() && ci.vr.is_valid() && adjacent(ci.vl, ci.vr) && valence(ci.vl) == 3 && valence(ci.vr) == 3) return false;
        if (m.status(ci.v0).feature() && !m.status(m.edge_handle(ci.v0v1)).feature()) return false;
        if (m.is_boundary(ci.v0) && (!m.is_boundary(ci.v1) || (ci.vl.is_valid() && ci.vr.is_valid()))) return false;
        return m.cw_rotated_halfedge_handle(m.cw_rotated_halfedge_handle(ci.v0v1)) != ci.v0v1;   // v0 has two faces at least
    }

    // Whether collapsing v0 -> v1 keeps the mesh a manifold: neither the edge nor its ends
    // deleted, no triangle beside it with both other edges on the boundary, the two opposite
    // vertices distinct, the one-rings of v0 and v1 meeting only there, and an edge between two
    // boundary vertices a boundary edge itself.
    bool link_condition(OMesh::HalfedgeHandle v0v1)
    {
        const OMesh& m = mesh();
        if (m.status(m.edge_handle(v0v1)).deleted()) return false;
        const OMesh::HalfedgeHandle v1v0 = m.opposite_halfedge_handle(v0v1);
        const OMesh::VertexHandle v0 = m.to_vertex_handle(v1v0), v1 = m.to_vertex_handle(v0v1);
        if (m.status(v0).deleted() || m.status(v1).deleted()) return false;
        auto apex = [&](OMesh::HalfedgeHandle h, OMesh::VertexHandle& v) {   // false: both other edges on the boundary
            if (m.is_boundary(h)) return true;
            const OMesh::HalfedgeHandle h1 = m.next_halfedge_handle(h), h2 = m.next_halfedge_handle(h1);
            v = m.to_vertex_handle(h1);
            return !(m.is_boundary(m.opposite_halfedge_handle(h1)) && m.is_boundary(m.opposite_halfedge_handle(h2)));
        };
        OMesh::VertexHandle vl, vr;
        if (!apex(v0v1, vl) || !apex(v1v0, vr) || vl == vr) return false;
        ring_.clear();
        for (auto w : m.vv_range(v1)) ring_.push_back(w);
        for (auto w : m.vv_range(v0))
            if (w != vl && w != vr && std::find(ring_.begin(), ring_.end(), w) != ring_.end()) return false;
        return !(m.is_boundary(v0) && m.is_boundary(v1) && !m.is_boundary(v0v1) && !m.is_boundary(v1v0));
    }

    bool adjacent(OMesh::VertexHandle a, OMesh::VertexHandle b)
    {
        for (auto w : mesh().vv_range(a))
            if (w == b) return true;
        return false;
    }

    std::size_t valence(OMesh::VertexHandle v)
    {
        std::size_t n = 0;
        for ([[maybe_unused]] auto w : mesh().vv_range(v)) ++n;
        return n;
    }

    // A collapse onto a locked vertex (one a part shares with others) must not join it to another
    // locked one it had no edge to: another part may make the same edge, and the two put together
    // would give it four faces.
    bool keeps_seams(const CollapseInfo& ci)
    {
        OMesh& m = mesh();
        if (!m.status(ci.v1).locked()) return true;
        for (auto w : m.vv_range(ci.v0))
            if (w != ci.v1 && w != ci.vl && w != ci.vr && m.status(w).locked() && !adjacent(ci.v1, w)) return false;
        return true;
    }

    std::uint32_t next()   // splitmix64's upper half
    {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return std::uint32_t((z ^ (z >> 31)) >> 32);
    }
    std::size_t faces_;
    std::uint64_t state_;
    Module* priority_ = nullptr;
    std::vector<Module*> binary_;
    std::vector<OMesh::VertexHandle> ring_;   // link_condition's scratch
    Tally& tally_;
    std::size_t unreported_ = 0;   // faces removed since the last report
};

// What every part is decimated against.
struct Bounds {
    const SurfaceDistance& dist;
    double max_error;   // world units
    double max_normal_deviation;   // degrees
};

// A part of a mesh to decimate: its triangles, the vertices it must keep (shared with other parts)
// and those whose collapses go first (the seams earlier parts left), as flags over the mesh's
// vertices (empty: none).
struct Part {
    std::vector<std::uint32_t> triangles;
    double area = 0;
    std::size_t locked_count = 0;   // its vertices flagged in `locked`
    const std::vector<char>* locked = nullptr;
    const std::vector<char>* first = nullptr;
};

// The part decimated to at most nf_target faces: multiple choice among the halfedges leaving its
// `first` vertices, then among all, then (when `finish`) the heap. Returns its triangles as indices
// into m's vertices (vertices do not move). A triangle OpenMesh cannot add to a part with locked
// vertices (it would make the part non-manifold at a vertex) stays as it is, its corners locked;
// in a whole mesh (none locked) it is an error.
std::vector<std::uint32_t> decimate_part(const Mesh& in, const Part& part, std::size_t first_target, std::size_t nf_target, const Bounds& b, std::uint64_t seed,
                                         bool finish, Tally& tally)
{
    OMesh om;
    om.request_vertex_status();
    om.request_halfedge_status();   // the multiple-choice step skips deleted halfedges
    om.request_face_normals();
    std::vector<std::uint32_t> global;   // om's vertex -> in's (until garbage collection)
    std::vector<std::int32_t> local(in.vertex_count(), -1);
    std::vector<std::uint32_t> rejected;
    for (std::uint32_t t : part.triangles) {
        OMesh::VertexHandle c[3];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t g = in.indices[3 * std::size_t(t) + std::size_t(k)];
            if (local[g] < 0) {
                const float* p = &in.positions[3 * std::size_t(g)];
                local[g] = om.add_vertex(OMesh::Point(p[0], p[1], p[2])).idx();
                global.push_back(g);
            }
            c[k] = OMesh::VertexHandle(local[g]);
        }
        if (!om.add_face(c[0], c[1], c[2]).is_valid()) {
            HOMOTEX_CHECK(part.locked, "decimate needs a manifold mesh (triangle " + std::to_string(t) + " rejected)");
            rejected.push_back(t);
        }
    }
    OpenMesh::VPropHandleT<std::uint32_t> id;   // in's vertex, carried through garbage collection
    om.add_property(id);
    std::vector<OMesh::HalfedgeHandle> first;
    for (std::size_t v = 0; v < global.size(); ++v) {
        const OMesh::VertexHandle h{int(v)};
        om.property(id, h) = global[v];
        if (part.locked && (*part.locked)[global[v]]) om.status(h).set_locked(true);
        if (part.first && (*part.first)[global[v]]) {
            om.status(h).set_selected(true);
            for (auto o : om.voh_range(h)) first.push_back(o);
        }
    }
    for (std::uint32_t t : rejected)
        for (int k = 0; k < 3; ++k) om.status(OMesh::VertexHandle(local[in.indices[3 * std::size_t(t) + std::size_t(k)]])).set_locked(true);
    om.update_face_normals();

    Decimater dec(om, seed, tally);
    HeapReport heap_report(tally);
    dec.set_observer(&heap_report);
    OpenMesh::Decimater::ModQuadricT<OMesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<OMesh>::Handle flipping;
    typename ModLevelSetT<OMesh>::Handle level;
    dec.add(quadric);
    dec.add(flipping);
    dec.add(level);
    dec.module(quadric).unset_max_err();
    dec.module(flipping).set_max_normal_deviation(b.max_normal_deviation);
    dec.module(level).configure(&b.dist, b.max_error);
    HOMOTEX_CHECK(dec.initialize(), "OpenMesh decimater did not initialise");
    dec.set_modules(&dec.module(quadric), {&dec.module(flipping), &dec.module(level)});
    if (!first.empty()) dec.multiple_choice_to_faces(std::max(first_target, nf_target), first);
    dec.multiple_choice_to_faces(nf_target);
    om.garbage_collection();   // the heap counts faces with the deleted ones
    if (finish && om.n_faces() > nf_target) {
        dec.decimate_to_faces(0, nf_target);
        om.garbage_collection();
    }

    std::vector<std::uint32_t> out;
    out.reserve(3 * (om.n_faces() + rejected.size()));
    for (auto f : om.faces())
        for (auto v : om.fv_range(f)) out.push_back(om.property(id, v));
    for (std::uint32_t t : rejected)
        for (int k = 0; k < 3; ++k) out.push_back(in.indices[3 * std::size_t(t) + std::size_t(k)]);
    return out;
}

// The vertices of m that `indices` (into m's vertices) use, in order of first use; `renumber`
// (m's vertex count long) gets each one's new index.
Mesh compact(const Mesh& m, const std::vector<std::uint32_t>& indices, std::vector<std::int64_t>& renumber)
{
    Mesh out;
    renumber.assign(m.vertex_count(), -1);
    out.indices.reserve(indices.size());
    for (std::uint32_t g : indices) {
        if (renumber[g] < 0) {
            renumber[g] = std::int64_t(out.vertex_count());
            out.positions.insert(out.positions.end(), &m.positions[3 * std::size_t(g)], &m.positions[3 * std::size_t(g)] + 3);
        }
        out.indices.push_back(std::uint32_t(renumber[g]));
    }
    return out;
}

// How many of the part's vertices (corners of its triangles, each counted once) are flagged.
std::size_t flagged_corners(const Mesh& m, const Part& p, const std::vector<char>& flags)
{
    std::vector<char> seen(m.vertex_count(), 0);
    std::size_t count = 0;
    for (std::uint32_t t : p.triangles)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * std::size_t(t) + std::size_t(k)];
            if (flags[v] && !seen[v]) seen[v] = 1, ++count;
        }
    return count;
}

// m's triangles cut into slabs across its longest axis, by their centroids, at the given
// fractions of the triangle count (increasing, in (0, 1)); the vertices slabs share flagged.
struct Slabs {
    std::vector<Part> parts;
    std::vector<char> shared;
};
Slabs cut_into_slabs(const Mesh& m, const std::vector<double>& cuts)
{
    const std::size_t nt = m.triangle_count();
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const Eigen::Vector3f p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    // The cuts at the quantiles of a fine histogram of the centroids.
    constexpr int bins = 4096;
    const float scale = hi[axis] > lo[axis] ? float(bins) / (hi[axis] - lo[axis]) : 0.0f;
    std::vector<std::uint16_t> bin(nt);
    std::vector<std::size_t> per_bin(bins, 0);
    for (std::size_t t = 0; t < nt; ++t) {
        float c = 0;
        for (int k = 0; k < 3; ++k) c += m.positions[3 * std::size_t(m.indices[3 * t + std::size_t(k)]) + std::size_t(axis)];
        bin[t] = std::uint16_t(std::clamp(int((c / 3 - lo[axis]) * scale), 0, bins - 1));
        ++per_bin[bin[t]];
    }
    std::vector<std::uint16_t> slab_of_bin(bins);
    for (std::size_t b = 0, below = 0, s = 0; b < bins; below += per_bin[b++]) {
        while (s < cuts.size() && double(below) >= cuts[s] * double(nt)) ++s;
        slab_of_bin[b] = std::uint16_t(s);
    }
    const std::size_t count = cuts.size() + 1;
    Slabs out;
    out.parts.resize(count);
    out.shared.assign(m.vertex_count(), 0);
    constexpr std::uint16_t none = std::numeric_limits<std::uint16_t>::max();
    std::vector<std::uint16_t> owner(m.vertex_count(), none);
    for (std::size_t t = 0; t < nt; ++t) {
        const std::uint16_t s = slab_of_bin[bin[t]];
        out.parts[s].triangles.push_back(std::uint32_t(t));
        const std::uint32_t* c = &m.indices[3 * t];
        out.parts[s].area += 0.5 * (mesh_vertex(m, c[1]) - mesh_vertex(m, c[0])).cross(mesh_vertex(m, c[2]) - mesh_vertex(m, c[0])).norm();
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = m.indices[3 * t + std::size_t(k)];
            if (owner[v] == none)
                owner[v] = s;
            else if (owner[v] != s)
                out.shared[v] = 1;
        }
    }
    for (Part& p : out.parts) {
        p.locked = &out.shared;
        p.locked_count = flagged_corners(m, p, out.shared);
    }
    return out;
}

// One round of decimation in slabs side by side: m cut at the fractions (s - offset) / 8 of its
// triangle count, s = 1..8 while under 1 (offset 0 or 0.5), each slab decimated to its share of
// `total` by area plus the faces its seams hold: the (1 - ratio) of its locked vertices the next
// pass will collapse, 2 faces each, one on each side. The previous round's seams (prev) go first
// in each slab, for the faces they hold there. The result in slab order, and its seams.
struct Round {
    Mesh mesh;
    std::vector<char> seams;   // over mesh's vertices
    std::size_t seam_count = 0;
    std::size_t seam_faces = 0;   // what the seams' collapses will take
};
Round slab_round(const Mesh& m, double offset, std::size_t total, const Round* prev, const Bounds& b, std::uint64_t seed, Tally& tally)
{
    std::vector<double> cuts;
    for (double c = 1 - offset; c < 8; ++c) cuts.push_back(c / 8);
    Slabs slabs = cut_into_slabs(m, cuts);
    const double keep = double(total) / double(m.triangle_count());
    double area = 0;
    for (const Part& p : slabs.parts) area += p.area;
    std::vector<std::vector<std::uint32_t>> kept(slabs.parts.size());
    tbb::parallel_for(std::size_t(0), slabs.parts.size(), [&](std::size_t s) {
        Part& p = slabs.parts[s];
        const std::size_t share = std::size_t(double(total) * p.area / area + (1 - keep) * double(p.locked_count));
        std::size_t first = 0;
        if (prev && prev->seam_count) {
            p.first = &prev->seams;
            const std::size_t in_part = flagged_corners(m, p, prev->seams);
            const std::size_t held = std::size_t(double(prev->seam_faces) * double(in_part) / double(prev->seam_count));
            first = p.triangles.size() > held ? p.triangles.size() - held : 0;
        }
        kept[s] = decimate_part(m, p, first, share, b, seed * 0x9e3779b97f4a7c15ull + 0x632be59bd9b4e019ull * (s + 1), false, tally);
    });
    std::vector<std::uint32_t> all;
    for (const auto& k : kept) all.insert(all.end(), k.begin(), k.end());
    Round r;
    std::vector<std::int64_t> renumber;
    r.mesh = compact(m, all, renumber);
    r.seams.assign(r.mesh.vertex_count(), 0);
    for (std::size_t v = 0; v < m.vertex_count(); ++v)
        if (slabs.shared[v] && renumber[v] >= 0) r.seams[std::size_t(renumber[v])] = 1, ++r.seam_count;
    r.seam_faces = std::size_t(2 * (1 - keep) * double(r.seam_count));
    return r;
}
}   // namespace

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
    check_memory(opt.source, std::uint64_t(before) * decimate_bytes_per_triangle, "the decimation of " + std::to_string(before) + " triangles");
    omlog().disable();   // OpenMesh reports progress and stalls on its own streams
    omout().disable();
    omerr().disable();
    const Bounds bounds{dist, opt.max_error > 0 ? opt.max_error : 0.5 * dist.spacing(), opt.max_normal_deviation};
    Tally tally(opt.progress, before - target);

    // A large mesh (200,000 triangles or more) is decimated in slabs side by side: cut into 8
    // across its longest axis, each slab decimated on its own, the vertices it shares with its
    // neighbours locked, to its share of the target by area plus what its seams hold. Seams stay
    // at the density they had, so the next pass takes their collapses first: for a large
    // reduction (to under 35%), a second round of slabs cut halfway between the first round's,
    // to the target; then the whole mesh, to the exact target (multiple choice, then the heap if
    // random picks stall). The slabs depend on the mesh alone, never on the thread count.
    Round round;
    const Mesh* m = &in;
    if (before >= 200000) {
        if (double(target) < 0.35 * double(before)) {
            const Round first = slab_round(in, 0.0, 2 * target, nullptr, bounds, 1, tally);
            round = slab_round(first.mesh, 0.5, target, &first, bounds, 2, tally);
        } else {
            round = slab_round(in, 0.0, target, nullptr, bounds, 1, tally);
        }
        m = &round.mesh;
    }

    Part whole;
    whole.triangles.resize(m->triangle_count());
    for (std::size_t t = 0; t < whole.triangles.size(); ++t) whole.triangles[t] = std::uint32_t(t);
    if (!round.seams.empty()) whole.first = &round.seams;
    std::vector<std::int64_t> renumber;
    Mesh out = compact(*m, decimate_part(*m, whole, target, target, bounds, 1, true, tally), renumber);

    // Normals from the field, or where it gives none, the faces' area-weighted normal.
    const std::size_t nv = out.vertex_count();
    std::vector<Vec3> area(nv, Vec3::Zero());
    for (std::size_t t = 0; t < out.triangle_count(); ++t) {
        const std::uint32_t* c = &out.indices[3 * t];
        const Vec3 n = (mesh_vertex(out, c[1]) - mesh_vertex(out, c[0])).cross(mesh_vertex(out, c[2]) - mesh_vertex(out, c[0]));
        for (int k = 0; k < 3; ++k) area[c[k]] += n;
    }
    out.normals.resize(3 * nv);
    tbb::parallel_for(std::size_t(0), nv, [&](std::size_t v) {
        std::optional<Vec3> n = dist.normal(mesh_vertex(out, std::uint32_t(v)));
        if (!n) n = area[v].norm() > 0 ? Vec3(area[v].normalized()) : Vec3::UnitZ();
        for (int k = 0; k < 3; ++k) out.normals[3 * v + std::size_t(k)] = float((*n)[k]);
    });
    if (report) {
        report->triangles_after = out.triangle_count();
        report->reached_target = out.triangle_count() <= target;
        report->error = surface_error(out, dist);
    }
    if (opt.progress) opt.progress(1.0);
    return out;
}

}   // namespace homotex
