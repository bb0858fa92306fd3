// Marching Cubes case tables, generated at start-up from the cube's geometry rather than typed in,
// so that every entry follows the same two rules (see mc_tables.cpp):
//  - on a face whose four corners alternate (an ambiguous face) the inside corners are joined or
//    separated by a decision bit computed from the face's own four values (the asymptotic decider),
//    so the two cubes sharing the face always agree: the surface has no cracks;
//  - each loop of crossings is triangulated without a diagonal between two crossings on one face
//    (a diagonal the neighbouring cube could repeat, making an edge with four triangles); loops
//    where no such triangulation exists get a vertex of their own at the mean of the loop.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace homotex::mc {

// Corner c of a cell is at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1). Edge e joins corners
// kEdgeCorners[e][0] -> [1] along axis kEdgeAxis[e] (from the lower corner).
extern const std::array<std::array<int, 2>, 12> kEdgeCorners;
extern const std::array<int, 12> kEdgeAxis;
// Face f: axis f / 2, side f % 2 (0: the low side); its corners in cyclic order.
extern const std::array<std::array<int, 4>, 6> kFaceCorners;

struct CaseEntry {
    std::uint8_t tri_count = 0;
    bool center_vertex = false;   // index 12 in tris means the loop's own centre vertex
    std::array<std::uint8_t, 48> tris;   // up to 16 triangles of edge indices (12 = centre)
};

// The table for one inside-corner mask: which faces are ambiguous, and one entry per setting of
// their decision bits (bit i of the sub-index: ambiguous face i in ambiguous_faces order has its
// inside corners joined).
struct CaseTable {
    std::uint16_t edges = 0;   // bit e: edge e crosses the surface
    std::vector<int> ambiguous_faces;
    std::vector<CaseEntry> entries;
};

// The 256 cases, built on first use (thread-safe).
const std::array<CaseTable, 256>& tables();

// How many entries needed a centre vertex (0 in practice; reported by tests).
int center_vertex_entries();

}   // namespace homotex::mc
