// Marching Cubes tables (Lorensen and Cline 1987) built from the cube itself. For each of the 256
// inside-corner masks and each setting of its ambiguous faces' decision bits:
//  1. on every face, join the crossings of its edges into segments (an ambiguous face: around the
//     outside corners when its inside corners are joined, around the inside corners otherwise);
//  2. orient each segment so that, seen from outside the cube, the inside corners are on its right;
//     the segments then chain into closed loops whose triangles face the outside (lower values);
//  3. triangulate each loop so that no diagonal joins two crossings of one face; failing that,
//     around a centre vertex.
#include "extract/mc_tables.h"

#include "core/error.h"

#include <Eigen/Dense>
#include <functional>
#include <mutex>

namespace homotex::mc {

const std::array<std::array<int, 2>, 12> kEdgeCorners = {{{0, 1},
                                                          {2, 3},
                                                          {4, 5},
                                                          {6, 7},   // along x
                                                          {0, 2},
                                                          {1, 3},
                                                          {4, 6},
                                                          {5, 7},   // along y
                                                          {0, 4},
                                                          {1, 5},
                                                          {2, 6},
                                                          {3, 7}}};   // along z
const std::array<int, 12> kEdgeAxis = {0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2};

namespace {
Eigen::Vector3d corner_pos(int c) { return Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1); }

std::array<std::array<int, 4>, 6> make_faces()
{
    std::array<std::array<int, 4>, 6> f{};
    for (int face = 0; face < 6; ++face) {
        const int axis = face / 2, side = face % 2;
        const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
        const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int k = 0; k < 4; ++k) f[face][k] = (side << axis) | (uv[k][0] << u) | (uv[k][1] << v);
    }
    return f;
}

int edge_between(int a, int b)
{
    for (int e = 0; e < 12; ++e)
        if ((kEdgeCorners[e][0] == a && kEdgeCorners[e][1] == b) || (kEdgeCorners[e][0] == b && kEdgeCorners[e][1] == a)) return e;
    return -1;
}

bool edge_on_face(int e, int face)
{
    const int axis = face / 2, side = face % 2;
    return ((kEdgeCorners[e][0] >> axis) & 1) == side && ((kEdgeCorners[e][1] >> axis) & 1) == side;
}

bool share_face(int e1, int e2)
{
    for (int f = 0; f < 6; ++f)
        if (edge_on_face(e1, f) && edge_on_face(e2, f)) return true;
    return false;
}

Eigen::Vector3d edge_mid(int e) { return 0.5 * (corner_pos(kEdgeCorners[e][0]) + corner_pos(kEdgeCorners[e][1])); }

CaseEntry build_entry(int mask, const std::vector<int>& amb, int sub)
{
    auto inside = [&](int c) { return ((mask >> c) & 1) != 0; };
    int next[12];
    for (int& n : next) n = -1;
    auto add_segment = [&](int face, int ea, int eb, int cut_corner) {
        // Orient: the cut-off corner is on the right when inside, on the left when outside,
        // seen along the face's outward normal.
        const int axis = face / 2;
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[axis] = face % 2 == 0 ? -1 : 1;
        const Eigen::Vector3d p = edge_mid(ea), q = edge_mid(eb);
        const double side = n.cross(q - p).dot(corner_pos(cut_corner) - p);
        const bool right = side < 0;
        if (right != inside(cut_corner)) std::swap(ea, eb);
        HOMOTEX_CHECK(next[ea] == -1, "two segments leave one crossing");
        next[ea] = eb;
    };
    for (int face = 0; face < 6; ++face) {
        const auto& q = kFaceCorners[face];
        int crossings = 0;
        for (int k = 0; k < 4; ++k) crossings += inside(q[k]) != inside(q[(k + 1) % 4]);
        if (crossings == 2) {
            int es[2], n = 0;
            for (int k = 0; k < 4; ++k)
                if (inside(q[k]) != inside(q[(k + 1) % 4])) es[n++] = edge_between(q[k], q[(k + 1) % 4]);
            int ref = -1;   // a corner on the inside side, for orientation
            for (int k = 0; k < 4; ++k)
                if (inside(q[k])) ref = q[k];
            // The segment cuts off the region holding `ref` or its complement; either way `ref`
            // is inside and must end up on the right.
            add_segment(face, es[0], es[1], ref);
        } else if (crossings == 4) {
            int bit = -1;
            for (std::size_t i = 0; i < amb.size(); ++i)
                if (amb[i] == face) bit = int(i);
            HOMOTEX_CHECK(bit >= 0, "ambiguous face not listed");
            const bool joined = (sub >> bit) & 1;
            // Joined: the inside corners connect through the face centre, so the segments cut off
            // the outside corners; separated: they cut off the inside corners.
            for (int k = 0; k < 4; ++k) {
                const int c = q[k];
                if (inside(c) == joined) continue;
                add_segment(face, edge_between(q[(k + 3) % 4], c), edge_between(c, q[(k + 1) % 4]), c);
            }
        }
    }
    CaseEntry entry;
    bool seen[12] = {};
    for (int start = 0; start < 12; ++start) {
        if (next[start] < 0 || seen[start]) continue;
        std::vector<int> loop;
        for (int e = start; !seen[e]; e = next[e]) {
            HOMOTEX_CHECK(next[e] >= 0, "open loop");
            seen[e] = true;
            loop.push_back(e);
        }
        const int L = int(loop.size());
        HOMOTEX_CHECK(L >= 3, "loop shorter than a triangle");
        // Any triangulation of the loop whose diagonals join no two crossings of one face: the
        // first found by splitting chain (i, j) at the lowest k (a standard polygon recursion).
        auto allowed = [&](int i, int j) { return j == i + 1 || (i == 0 && j == L - 1) || !share_face(loop[i], loop[j]); };
        std::vector<std::array<int, 3>> tri_loop;
        std::function<bool(int, int)> split = [&](int i, int j) -> bool {
            if (j == i + 1) return true;
            for (int k = i + 1; k < j; ++k) {
                if (!allowed(i, k) || !allowed(k, j)) continue;
                const std::size_t mark = tri_loop.size();
                tri_loop.push_back({i, k, j});
                if (split(i, k) && split(k, j)) return true;
                tri_loop.resize(mark);
            }
            return false;
        };
        const int root = split(0, L - 1) ? 0 : -1;
        auto push = [&](int a, int b, int c) {
            HOMOTEX_CHECK(entry.tri_count < 16, "too many triangles");
            entry.tris[entry.tri_count * 3 + 0] = std::uint8_t(a);
            entry.tris[entry.tri_count * 3 + 1] = std::uint8_t(b);
            entry.tris[entry.tri_count * 3 + 2] = std::uint8_t(c);
            ++entry.tri_count;
        };
        if (root >= 0) {
            for (const auto& t : tri_loop) push(loop[t[0]], loop[t[1]], loop[t[2]]);
        } else {
            HOMOTEX_CHECK(!entry.center_vertex, "two loops need a centre vertex");
            entry.center_vertex = true;
            for (int k = 0; k < L; ++k) push(loop[k], loop[(k + 1) % L], 12);
        }
    }
    return entry;
}

std::array<CaseTable, 256> g_tables;
int g_center_entries = 0;
std::once_flag g_once;

void build()
{
    for (int mask = 0; mask < 256; ++mask) {
        CaseTable& t = g_tables[mask];
        auto inside = [&](int c) { return ((mask >> c) & 1) != 0; };
        for (int e = 0; e < 12; ++e)
            if (inside(kEdgeCorners[e][0]) != inside(kEdgeCorners[e][1])) t.edges |= std::uint16_t(1u << e);
        for (int face = 0; face < 6; ++face) {
            const auto& q = kFaceCorners[face];
            int crossings = 0;
            for (int k = 0; k < 4; ++k) crossings += inside(q[k]) != inside(q[(k + 1) % 4]);
            if (crossings == 4) t.ambiguous_faces.push_back(face);
        }
        const int subs = 1 << t.ambiguous_faces.size();
        for (int sub = 0; sub < subs; ++sub) {
            t.entries.push_back(build_entry(mask, t.ambiguous_faces, sub));
            g_center_entries += t.entries.back().center_vertex;
        }
    }
}
}   // namespace

const std::array<std::array<int, 4>, 6> kFaceCorners = make_faces();

const std::array<CaseTable, 256>& tables()
{
    std::call_once(g_once, build);
    return g_tables;
}

int center_vertex_entries()
{
    tables();
    return g_center_entries;
}

}   // namespace homotex::mc
