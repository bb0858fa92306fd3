// Marching Cubes (Lorensen and Cline 1987) with the asymptotic decider on faces (Nielson and
// Hamann 1991), counted, prefix-summed and filled per z slab so that the output is deterministic.
// The grid is the B-spline field sampled at the voxels (docs/mapping.md §1), vertices then projected onto
// the continuous level set (docs/mapping.md §2).
#include "extract/marching_cubes.h"

#include "core/bspline.h"
#include "core/error.h"
#include "core/huge_pages.h"
#include "core/memory.h"
#include "extract/mc_tables.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <numeric>
#include <thread>

namespace homotex {

namespace {
constexpr std::uint32_t kCenterFlag = 0x80000000u;
template <class T>
using Buffer = std::vector<T, HugePageAllocator<T>>;   // written once: huge pages (core/huge_pages.h)
constexpr std::uint32_t kNextFlag = 0x40000000u;

// The padded grid's geometry: dims, and which samples are padding (outside, value -1).
struct Grid {
    int N[3];   // padded dims
    int pad;   // 1 or 0
    std::size_t sy, sz;
    std::size_t id(int p, int q, int r) const { return std::size_t(p) + std::size_t(q) * sy + std::size_t(r) * sz; }
    bool is_pad(int p, int q, int r) const { return pad && (p == 0 || q == 0 || r == 0 || p == N[0] - 1 || q == N[1] - 1 || r == N[2] - 1); }
};

// Planes of the grid Marching Cubes runs on, computed when needed: the B-spline field at the voxels
// ((V[-1] + 4 V[0] + V[1]) / 6 per axis, edge-clamped, in double), relative to iso and sign-flipped
// so that inside is x >= 0. Streaming planes keeps the whole pass in cache-sized buffers: no
// volume-sized grid is allocated (first-touching one costs more than the triangulation).
class PlaneStream {
public:
    PlaneStream(const Volume& v, const Grid& G, const MarchingCubesOptions& opt)
        : v_(v), G_(G), sign_(opt.inside == Inside::greater ? 1.0 : -1.0), iso_(opt.iso), source_(opt.planes)
    {
        if (source_) {
            raw_.resize(std::size_t(v.nx) * std::size_t(v.ny));
            return;
        }
        for (auto& s : xy_) s.resize(std::size_t(v.nx) * std::size_t(v.ny));
        row_.resize(std::size_t(v.nx));
    }

    // Padded plane r into out (N0 * N1 values).
    void plane(int r, float* out)
    {
        const int N0 = G_.N[0], N1 = G_.N[1];
        const std::size_t n = std::size_t(N0) * std::size_t(N1);
        if (G_.pad && (r == 0 || r == G_.N[2] - 1)) {
            std::fill(out, out + n, -1.0f);
            return;
        }
        const int k = r - G_.pad;
        const int nx = v_.nx, ny = v_.ny, pad = G_.pad;
        if (pad) {
            std::fill(out, out + N0, -1.0f);
            std::fill(out + std::size_t(N1 - 1) * N0, out + n, -1.0f);
        }
        // Row j of the plane, between its padding; a value is written relative to the surface,
        // ties (x = 0) inside, and values within float rounding of it keep their side.
        auto row = [&](int j) {
            float* o = out + std::size_t(j + pad) * N0;
            if (pad) o[0] = o[N0 - 1] = -1.0f;
            return o + pad;
        };
        auto put = [](double rel) { return rel >= 0 ? std::max(float(rel), 0.0f) : std::min(float(rel), -1e-30f); };
        if (source_) {
            // The caller's plane, already relative to the surface.
            source_(k, raw_.data());
            for (int j = 0; j < ny; ++j) {
                float* o = row(j);
                const float* src = &raw_[std::size_t(j) * std::size_t(nx)];
                for (int i = 0; i < nx; ++i) o[i] = put(src[i]);
            }
            return;
        }
        const double* a = slice(std::max(k - 1, 0));
        const double* b = slice(k);
        const double* c = slice(std::min(k + 1, v_.nz - 1));
        for (int j = 0; j < ny; ++j) {
            float* o = row(j);
            const std::size_t base = std::size_t(j) * std::size_t(nx);
            for (int i = 0; i < nx; ++i) o[i] = put(sign_ * ((a[base + i] + 4.0 * b[base + i] + c[base + i]) / 6.0 - iso_));
        }
    }

private:
    // Raw slice k filtered along x and y, cached for the next two planes.
    const double* slice(int k)
    {
        const int slot = k % 3;
        if (key_[slot] == k) return xy_[slot].data();
        key_[slot] = k;
        const int nx = v_.nx, ny = v_.ny;
        const float* src = &v_.data[std::size_t(k) * std::size_t(nx) * std::size_t(ny)];
        std::vector<double>& dst = xy_[slot];
        // x pass into dst, then y pass in place with a rolling previous row.
        for (int j = 0; j < ny; ++j) {
            const float* r = src + std::size_t(j) * nx;
            double* d = &dst[std::size_t(j) * nx];
            for (int i = 0; i < nx; ++i) {
                const double l = r[i > 0 ? i - 1 : 0], m = r[i], h = r[i + 1 < nx ? i + 1 : nx - 1];
                d[i] = (l + 4.0 * m + h) / 6.0;
            }
        }
        std::vector<double>& prev = row_;
        std::copy(dst.begin(), dst.begin() + nx, prev.begin());   // row j-1 before filtering (j = 0: clamped)
        for (int j = 0; j < ny; ++j) {
            double* d = &dst[std::size_t(j) * nx];
            const double* next = &dst[std::size_t(j + 1 < ny ? j + 1 : ny - 1) * nx];
            for (int i = 0; i < nx; ++i) {
                const double m = d[i];
                d[i] = (prev[i] + 4.0 * m + next[i]) / 6.0;
                prev[i] = m;
            }
        }
        return dst.data();
    }

    const Volume& v_;
    const Grid& G_;
    double sign_, iso_;
    const std::function<void(int, float*)>& source_;
    std::vector<float> raw_;
    std::vector<double> xy_[3];
    int key_[3] = {-1, -1, -1};
    std::vector<double> row_;
};

inline bool in(float x) { return x >= 0; }

// Crossing edges of plane r (values cur; next: plane r + 1 or null), in the canonical order: for
// q, for p: the x edge, the y edge, the z edge (to plane r + 1) at (p, q). Fills ids (3 entries per
// point of the plane, written only where the edge crosses), the crossings in id order as 3 * point + axis,
// and each row's first and last point with a crossing (rmin > rmax: none). Returns the count.
struct PlaneEdges {
    std::vector<std::uint32_t> ids;
    std::vector<std::uint32_t> list;
    std::vector<int> rmin, rmax;
    std::vector<std::uint8_t> flags;   // per point: bit 0, 1, 2 for a crossing x, y, z edge; 8 bytes of slack at the end
};

// Whether any of the 8 bytes at p is non-zero (one load; the buffers have 8 bytes of slack).
inline bool any8(const std::uint8_t* p)
{
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    return w != 0;
}

std::uint32_t number_plane(const Grid& G, const float* cur, const float* next, std::uint32_t base, PlaneEdges& E)
{
    std::uint32_t n = base;
    const int N0 = G.N[0], N1 = G.N[1];
    E.list.clear();
    for (int q = 0; q < N1; ++q) {
        const float* c = cur + std::size_t(q) * N0;
        std::uint8_t* f = &E.flags[std::size_t(q) * N0];
        // Branch-free per row, so the compiler vectorizes it; then only the flagged points.
        for (int p = 0; p + 1 < N0; ++p) f[p] = std::uint8_t(in(c[p + 1]) != in(c[p]));
        f[N0 - 1] = 0;
        if (q + 1 < N1)
            for (int p = 0; p < N0; ++p) f[p] |= std::uint8_t((in(c[p + N0]) != in(c[p])) << 1);
        if (next)
            for (int p = 0; p < N0; ++p) f[p] |= std::uint8_t((in(next[std::size_t(q) * N0 + p]) != in(c[p])) << 2);
        int lo = N0, hi = -1;
        for (int p0 = 0; p0 < N0; p0 += 8) {
            if (!any8(f + p0)) continue;
            for (int p = p0; p < std::min(p0 + 8, N0); ++p) {
                const int e = f[p];
                if (!e) continue;   // ids are read only for crossing edges: none to write
                const std::size_t at = std::size_t(q) * N0 + p;
                std::uint32_t* o = &E.ids[3 * at];
                lo = std::min(lo, p), hi = p;
                if (e & 1) o[0] = n++, E.list.push_back(std::uint32_t(3 * at));
                if (e & 2) o[1] = n++, E.list.push_back(std::uint32_t(3 * at + 1));
                if (e & 4) o[2] = n++, E.list.push_back(std::uint32_t(3 * at + 2));
            }
        }
        E.rmin[std::size_t(q)] = lo, E.rmax[std::size_t(q)] = hi;
    }
    return n - base;
}
constexpr int kChunk = 8;   // slabs per chunk: fixed, so the output does not depend on the thread count

struct Chunk {
    Buffer<float> positions;
    Buffer<std::uint64_t> info;   // edge: lower sample's grid id | axis << 48 | inside << 50 | pad code << 51
    Buffer<std::uint32_t> tris;   // local ids, kNextFlag / kCenterFlag marked
    std::uint32_t centers = 0;   // loop-centre vertices, placed after projection
    std::size_t crossed = 0;
};

struct Scratch {
    PlaneStream stream;
    std::vector<float> P0, P1, P2;
    PlaneEdges lo, hi;
    std::vector<std::uint8_t> cand;   // per cell of a row: could it be crossed; 8 bytes of slack
    Scratch(const Volume& v, const Grid& G, const MarchingCubesOptions& opt, std::size_t n)
        : stream(v, G, opt), P0(n), P1(n), P2(n), cand(std::size_t(G.N[0]) + 8, 0)
    {
        for (PlaneEdges* e : {&lo, &hi}) {
            e->ids.resize(3 * n);
            e->flags.assign(n + 8, 0);
            e->rmin.resize(std::size_t(G.N[1]));
            e->rmax.resize(std::size_t(G.N[1]));
        }
    }
};

// The triangles of cell (p, q) of the slab between planes P0 and P1 (their edges' vertex ids in
// lo and hi), appended to C; none when the cell is not crossed.
inline void march_cell(int p, int q, int N0, const float* P0, const float* P1, const PlaneEdges& lo, const PlaneEdges& hi,
                       const std::array<mc::CaseTable, 256>& T, Chunk& C)
{
    float cx[8];
    int mask = 0;
    for (int k = 0; k < 8; ++k) {
        const std::size_t at = std::size_t(q + ((k >> 1) & 1)) * N0 + std::size_t(p + (k & 1));
        cx[k] = (k >> 2) & 1 ? P1[at] : P0[at];
        mask |= in(cx[k]) << k;
    }
    if (mask == 0 || mask == 255) return;
    ++C.crossed;
    const mc::CaseTable& ct = T[std::size_t(mask)];
    int sub = 0;
    for (std::size_t i = 0; i < ct.ambiguous_faces.size(); ++i) {
        // Asymptotic decider: the inside corners are joined through the face when
        // the product of the inside diagonal is at least the outside one's. The
        // products are the same floats in both cells sharing the face.
        const auto& fc = mc::kFaceCorners[std::size_t(ct.ambiguous_faces[i])];
        const float d0 = cx[fc[0]] * cx[fc[2]], d1 = cx[fc[1]] * cx[fc[3]];
        const bool joined = in(cx[fc[0]]) ? d0 >= d1 : d1 >= d0;
        sub |= int(joined) << i;
    }
    const mc::CaseEntry& e = ct.entries[std::size_t(sub)];
    std::uint32_t eid[13];
    for (int edge = 0; edge < 12; ++edge) {
        if (!((ct.edges >> edge) & 1)) continue;
        const int c0 = mc::kEdgeCorners[std::size_t(edge)][0];
        const int dp = c0 & 1, dq = (c0 >> 1) & 1, dr = (c0 >> 2) & 1;
        const std::vector<std::uint32_t>& pl = dr ? hi.ids : lo.ids;
        eid[edge] = pl[3 * (std::size_t(q + dq) * N0 + std::size_t(p + dp)) + std::size_t(mc::kEdgeAxis[std::size_t(edge)])];
    }
    if (e.center_vertex) {
        // The loop's own vertex, placed after projection (see below).
        eid[12] = kCenterFlag | C.centers++;
    }
    for (int k = 0; k < 3 * e.tri_count; ++k) C.tris.push_back(eid[e.tris[std::size_t(k)]]);
}

// Room for `more` elements past b's size, the capacity at least doubled, the memory checked first
// (twice the new capacity: another thread's chunk may be growing beside this one).
template <class T, class What>
void make_room(Buffer<T>& b, std::size_t more, const std::string& source, const What& what)
{
    if (b.capacity() - b.size() >= more) return;
    const std::size_t cap = std::max(b.size() + more, 2 * b.capacity());
    check_memory(source, 2 * std::uint64_t(cap) * sizeof(T), what());
    b.reserve(cap);
}

// Chunk c: the vertices of its planes (numbered from 0 in the canonical order) and the triangles
// of its slabs' cells; its top slab's cells refer to the next chunk's first plane, numbered the
// same way and flagged.
void march_chunk(int c, int chunks, const Volume& v, const Grid& G, const MarchingCubesOptions& opt, const Vec3& origin, Scratch& S, Chunk& C)
{
    const auto& T = mc::tables();
    const int N0 = G.N[0], N1 = G.N[1], N2 = G.N[2];
    const int slabs = std::max(N2 - 1, 0);
    PlaneEdges& lo = S.lo;
    PlaneEdges& hi = S.hi;
    PlaneStream& stream = S.stream;
    std::vector<float>& P0 = S.P0;
    std::vector<float>& P1 = S.P1;
    std::vector<float>& P2 = S.P2;
    const int s0 = c * kChunk, s1 = std::min(slabs, s0 + kChunk);
    const bool last_chunk = c + 1 == chunks;
    // Planes r, r + 1 and r + 2 (the last numbers plane r + 1's z edges).
    stream.plane(s0, P0.data());
    stream.plane(s0 + 1, P1.data());
    if (s0 + 2 < N2) stream.plane(s0 + 2, P2.data());
    std::uint32_t next_local = number_plane(G, P0.data(), P1.data(), 0, lo);
    // Vertices of plane r (ids in lo, values in P0, the plane above in P1), in id order.
    auto emit_plane = [&](int r) {
        for (const std::uint32_t e : lo.list) {
            const int axis = int(e % 3);
            const std::size_t at = e / 3;
            const int p = int(at % std::size_t(N0)), q = int(at / std::size_t(N0));
            int b[3] = {p, q, r};
            b[axis] += 1;
            const float xa = P0[at], xb = axis == 0 ? P0[at + 1] : axis == 1 ? P0[at + N0] : P1[at];
            const bool pa = G.is_pad(p, q, r), pb = G.is_pad(b[0], b[1], b[2]);
            // Cap vertices sit halfway to the padding: half a voxel outside the grid, so the
            // caps of two boundary planes meeting at a grid edge share no points. A sample
            // equal to iso is inside (x = 0), so its crossings would sit on it and every edge
            // leaving it would share one point: keep them 1e-4 of an edge away (the limit of
            // counting a tie as inside by an epsilon).
            const double t = pa || pb ? 0.5 : std::clamp(double(xa) / (double(xa) - double(xb)), 1e-4, 1 - 1e-4);
            Vec3 pos = origin + Vec3(p, q, r).cwiseProduct(v.spacing);
            pos[axis] += t * v.spacing[axis];
            C.positions.insert(C.positions.end(), {float(pos.x()), float(pos.y()), float(pos.z())});
            // Pad code: 0 none, else 1 + 2 axis + (1 when the padding is on the high side).
            const std::uint64_t padcode = pa || pb ? std::uint64_t(1 + 2 * axis + (pb ? 1 : 0)) : 0;
            if (opt.project) C.info.push_back(std::uint64_t(G.id(p, q, r)) | std::uint64_t(axis) << 48 | std::uint64_t(in(xa)) << 50 | padcode << 51);
        }
    };

    auto what = [&] { return "the surface's mesh (its slabs " + std::to_string(s0) + " to " + std::to_string(s1) + " of " + std::to_string(slabs) + ")"; };
    make_room(C.tris, std::size_t(next_local) * 2 * kChunk * 3, opt.source, what);
    make_room(C.positions, std::size_t(next_local) * kChunk * 3, opt.source, what);
    if (opt.project) make_room(C.info, std::size_t(next_local) * kChunk, opt.source, what);
    for (int r = s0; r != s1; ++r) {
        const bool top = r + 2 >= N2;   // plane r + 1 is the last: no z edges above it
        const bool foreign = r + 1 == s1 && !last_chunk;   // plane r + 1 is the next chunk's
        const std::uint32_t n_hi = number_plane(G, P1.data(), top ? nullptr : P2.data(), foreign ? 0 : next_local, hi);
        if (foreign)
            for (const std::uint32_t e : hi.list) hi.ids[e] |= kNextFlag;
        // Room for plane r's vertices and, generously, the slab's triangles (a closed mesh has
        // about 2 a vertex; here 4 for every vertex of the slab's two planes): the growth checked,
        // not left to push_back.
        make_room(C.positions, 3 * lo.list.size(), opt.source, what);
        if (opt.project) make_room(C.info, lo.list.size(), opt.source, what);
        make_room(C.tris, 3 * 4 * (lo.list.size() + hi.list.size()), opt.source, what);
        emit_plane(r);
        // Triangles of the slab's cells.
        for (int q = 0; q + 1 < N1; ++q) {
            // Only cells touching a crossing edge can be crossed: those between the first
            // and last crossing of the four rows around this row of cells.
            const std::size_t q0 = std::size_t(q), q1 = q0 + 1;
            const int pmin = std::max(0, std::min({lo.rmin[q0], lo.rmin[q1], hi.rmin[q0], hi.rmin[q1]}) - 1);
            const int pmax = std::min(N0 - 2, std::max({lo.rmax[q0], lo.rmax[q1], hi.rmax[q0], hi.rmax[q1]}));
            // A cell can be crossed only where a flag of one of its 8 corners is set (each
            // of its edges is flagged at one of them): cand[p] = the flags of cell p's
            // corners, or-ed, scanned 8 cells at a time.
            const std::uint8_t *l0 = &lo.flags[q0 * N0], *l1 = &lo.flags[q1 * N0], *h0 = &hi.flags[q0 * N0], *h1 = &hi.flags[q1 * N0];
            for (int p = pmin; p <= pmax; ++p) S.cand[std::size_t(p)] = l0[p] | l0[p + 1] | l1[p] | l1[p + 1] | h0[p] | h0[p + 1] | h1[p] | h1[p + 1];
            for (int p = pmin; p <= pmax; ++p) {
                if ((p - pmin) % 8 == 0 && !any8(&S.cand[std::size_t(p)])) {
                    p += 7;
                    continue;
                }
                if (!S.cand[std::size_t(p)]) continue;
                march_cell(p, q, N0, P0.data(), P1.data(), lo, hi, T, C);
            }
        }
        if (!foreign) next_local += n_hi;
        std::swap(lo, hi);
        P0.swap(P1);
        P1.swap(P2);
        if (r + 3 < N2) stream.plane(r + 3, P2.data());
    }
    // The top plane has no slab of its own: the last chunk emits its vertices (only the
    // unpadded grid has crossings there).
    if (last_chunk) emit_plane(N2 - 1);
}

// Onto the level set (docs/mapping.md §2), normals from the gradient. An edge vertex moves along its
// own edge: f equals the grid's values at the samples, so f - iso changes sign along the edge
// and a safeguarded Newton iteration inside that bracket finds the root. The vertex never
// leaves its edge, so projection cannot fold the mesh. Cap vertices keep their place and the
// boundary plane's normal; centre vertices are placed afterwards, at the mean of their loop.
// Without projection (opt.project false: the bare pass) the vertices stay on the grid's linear
// crossings and get no normals.
struct Projection {
    std::size_t failures = 0, caps = 0;
};
Projection project_vertices(Mesh& mesh, const std::vector<std::uint64_t>& info, const Volume& v, const Grid& G, const MarchingCubesOptions& opt,
                            const Vec3& origin, const Field& f)
{
    const int N1 = G.N[1];
    const std::size_t nv = opt.project ? mesh.vertex_count() : 0;
    if (opt.project) {
        reserve_huge(mesh.normals, nv * 3);
        mesh.normals.assign(nv * 3, 0.f);
    }
    const double sign = opt.inside == Inside::greater ? 1.0 : -1.0;
    const double h = f.min_spacing();
    std::atomic<std::size_t> failures{0}, caps{0};
    auto grid_pos = [&](std::size_t id) {
        const std::size_t p = id % G.sy, q = (id / G.sy) % std::size_t(N1), r = id / G.sz;
        return Vec3(origin + Vec3(double(p), double(q), double(r)).cwiseProduct(v.spacing));
    };
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 4096), [&](const tbb::blocked_range<std::size_t>& range) {
        std::size_t local_fail = 0, local_caps = 0;
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            float* P = &mesh.positions[3 * i];
            float* Nrm = &mesh.normals[3 * i];
            const std::uint64_t inf = info[i];
            const int padcode = int(inf >> 51);
            const int edge_ax = int((inf >> 48) & 3);
            if (padcode) {
                ++local_caps;
                const int code = padcode - 1;
                Vec3 n = Vec3::Zero();
                n[code / 2] = code % 2 ? 1.0 : -1.0;   // towards the padding: outward
                Nrm[0] = float(n.x()), Nrm[1] = float(n.y()), Nrm[2] = float(n.z());
                continue;
            }
            Vec3 x(P[0], P[1], P[2]);
            if (opt.project && edge_ax < 3) {
                const int axis = edge_ax;
                const Vec3 a = grid_pos(std::size_t(inf & ((std::uint64_t(1) << 48) - 1)));
                const double len = v.spacing[axis];
                auto at = [&](double t) {
                    Vec3 y = a;
                    y[axis] += t * len;
                    return y;
                };
                // Relative value, inside >= 0, and which end of the bracket is inside.
                const bool a_inside = ((inf >> 50) & 1) != 0;
                double lo = 0, hi = 1;   // g(lo) and g(hi) have the signs of the two ends
                double t = (x[axis] - a[axis]) / len;
                bool ok = false;
                for (int it = 0; it < 60; ++it) {
                    const FieldSample s = f.value_gradient(at(t));
                    const double g = sign * (s.value - opt.iso);
                    const double slope = sign * s.grad[axis] * len;   // dg/dt
                    if (std::abs(g) <= 1e-7 * s.grad.norm() * h) {
                        ok = true;
                        break;
                    }
                    if ((g >= 0) == a_inside)
                        lo = t;
                    else
                        hi = t;
                    double next = slope != 0 ? t - g / slope : 0.5 * (lo + hi);
                    if (!(next > std::min(lo, hi) && next < std::max(lo, hi))) next = 0.5 * (lo + hi);
                    if (std::abs(hi - lo) < 1e-12) {
                        ok = true;
                        break;
                    }
                    t = next;
                }
                // A tie (a sample equal to iso) puts the root on the sample itself, where every edge
                // leaving it would meet: keep 1e-4 of an edge away (within 1e-4 voxel of the level set).
                t = std::clamp(t, 1e-4, 1 - 1e-4);
                if (!ok) ++local_fail;
                x = at(t);
                P[0] = float(x.x()), P[1] = float(x.y()), P[2] = float(x.z());
            }
            const Vec3 n = outward_normal(f.value_gradient(x).grad, opt.inside);
            Nrm[0] = float(n.x()), Nrm[1] = float(n.y()), Nrm[2] = float(n.z());
        }
        failures += local_fail;
        caps += local_caps;
    });
    return {failures, caps};
}

// Centre vertices: the mean of their loop's final positions (each loop vertex is in two of the
// centre's triangles). Not on the level set, but inside their cell's loop, so nothing folds.
void place_centres(Mesh& mesh, std::uint32_t edge_vertices, std::size_t centers_total, const Field& f, const MarchingCubesOptions& opt)
{
    std::vector<double> sum(3 * centers_total, 0.0);
    std::vector<int> n(centers_total, 0);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t c = mesh.indices[3 * t + std::size_t(k)];
            if (c < edge_vertices) continue;
            for (int o = 1; o < 3; ++o) {
                const std::uint32_t w = mesh.indices[3 * t + std::size_t((k + o) % 3)];
                for (int d = 0; d < 3; ++d) sum[3 * (c - edge_vertices) + std::size_t(d)] += mesh.positions[3 * std::size_t(w) + std::size_t(d)];
                ++n[c - edge_vertices];
            }
        }
    for (std::size_t c = 0; c < centers_total; ++c) {
        float* P = &mesh.positions[3 * (edge_vertices + c)];
        for (int d = 0; d < 3; ++d) P[d] = float(sum[3 * c + std::size_t(d)] / n[c]);
        if (!opt.project) continue;
        const Vec3 nn = outward_normal(f.value_gradient(Vec3(P[0], P[1], P[2])).grad, opt.inside);
        float* Nrm = &mesh.normals[3 * (edge_vertices + c)];
        Nrm[0] = float(nn.x()), Nrm[1] = float(nn.y()), Nrm[2] = float(nn.z());
    }
}

}   // namespace

Mesh marching_cubes(const Volume& v, const MarchingCubesOptions& opt, MarchingCubesStats* stats)
{
    HOMOTEX_CHECK(!opt.planes || !opt.project, "a plane source has no field to project onto");
    HOMOTEX_CHECK(opt.planes || v.data.size() == v.size(), "volume without samples");
    Grid G;
    G.pad = opt.pad ? 1 : 0;
    G.N[0] = v.nx + 2 * G.pad, G.N[1] = v.ny + 2 * G.pad, G.N[2] = v.nz + 2 * G.pad;
    G.sy = std::size_t(G.N[0]);
    G.sz = std::size_t(G.N[0]) * std::size_t(G.N[1]);
    const int N0 = G.N[0], N1 = G.N[1], N2 = G.N[2];
    const std::size_t plane_size = std::size_t(N0) * std::size_t(N1);
    auto report = [&](double f) {
        if (opt.progress) opt.progress(f);
    };

    // One pass over fixed chunks of kChunk slabs (fixed, so the output does not depend on the
    // thread count). Chunk c owns the vertices of its planes (the last chunk also the top plane)
    // and numbers them from 0 in the canonical order; its top slab's cells refer to the next
    // chunk's first plane, numbered the same way and flagged. A prefix sum over the chunks then
    // turns local ids into global ones.
    const int slabs = std::max(N2 - 1, 0);
    const int chunks = (slabs + kChunk - 1) / kChunk;
    std::vector<Chunk> out(static_cast<std::size_t>(chunks));
    // Per-thread scratch, reused across chunks: allocating and first touching megabytes per chunk
    // would cost more than the work.
    tbb::enumerable_thread_specific<Scratch> scratch([&] { return Scratch(v, G, opt, plane_size); });
    const Vec3 origin = v.origin - double(G.pad) * v.spacing;
    std::atomic<int> chunks_done{0};
    const std::thread::id caller = std::this_thread::get_id();
    tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 1), [&](const tbb::blocked_range<int>& range) {
        Scratch& S = scratch.local();
        for (int c = range.begin(); c != range.end(); ++c) {
            march_chunk(c, chunks, v, G, opt, origin, S, out[std::size_t(c)]);
            const int done = ++chunks_done;
            if (std::this_thread::get_id() == caller) report(0.6 * double(done) / chunks);   // the caller's thread only
        }
    });

    // Global ids: chunk bases by prefix sum; centre vertices after all edge vertices. The chunks'
    // arrays are appended, not copied into arrays sized (and zeroed) first: first touching fresh
    // memory is most of the cost here.
    std::vector<std::uint32_t> base(std::size_t(chunks) + 1, 0), center_base(std::size_t(chunks) + 1, 0);
    std::size_t total = 0, crossed = 0;
    for (int c = 0; c < chunks; ++c) {
        const Chunk& C = out[std::size_t(c)];
        base[std::size_t(c) + 1] = base[std::size_t(c)] + std::uint32_t(C.positions.size() / 3);
        center_base[std::size_t(c) + 1] = center_base[std::size_t(c)] + C.centers;
        total += C.tris.size();
        crossed += C.crossed;
    }
    const std::uint32_t edge_vertices = base[std::size_t(chunks)];
    const std::size_t centers_total = center_base[std::size_t(chunks)];
    const std::uint64_t vertices = std::uint64_t(edge_vertices) + centers_total;
    check_memory(opt.source, vertices * (3 * sizeof(float) + (opt.project ? 3 * sizeof(float) + sizeof(std::uint64_t) : 0)) + total * sizeof(std::uint32_t),
                 "the surface's mesh (" + std::to_string(total / 3) + " triangles, " + std::to_string(vertices) + " vertices)");
    Mesh mesh;
    reserve_huge(mesh.positions, 3 * (std::size_t(edge_vertices) + centers_total));
    reserve_huge(mesh.indices, total);
    std::vector<std::uint64_t> info;
    if (opt.project) reserve_huge(info, std::size_t(edge_vertices) + centers_total);
    for (int c = 0; c < chunks; ++c) {
        Chunk& C = out[std::size_t(c)];
        mesh.positions.insert(mesh.positions.end(), C.positions.begin(), C.positions.end());
        info.insert(info.end(), C.info.begin(), C.info.end());
        const std::uint32_t own = base[std::size_t(c)], next = base[std::size_t(c) + 1], cen = edge_vertices + center_base[std::size_t(c)];
        for (const std::uint32_t id : C.tris)
            mesh.indices.push_back(id & kCenterFlag ? cen + (id & ~kCenterFlag) : id & kNextFlag ? next + (id & ~kNextFlag) : own + id);
        Buffer<float>().swap(C.positions);
        Buffer<std::uint64_t>().swap(C.info);
        Buffer<std::uint32_t>().swap(C.tris);
    }
    mesh.positions.resize(3 * (std::size_t(edge_vertices) + centers_total));   // centre vertices, placed below
    if (opt.project) info.resize(std::size_t(edge_vertices) + centers_total, std::uint64_t(3) << 48);

    // Onto the level set, then the centre vertices (project_vertices, place_centres).
    const Field f(v);
    const Projection pr = project_vertices(mesh, info, v, G, opt, origin, f);
    if (centers_total) place_centres(mesh, edge_vertices, centers_total, f, opt);
    report(1.0);
    if (stats) {
        stats->cells_crossed = crossed;
        stats->center_vertices = centers_total;
        stats->projection_failures = pr.failures;
        stats->cap_vertices = pr.caps;
    }
    return mesh;
}

}   // namespace homotex
