// The "blurred and shrunk down version of the drawn volume" of the paper's §4.2: a Gaussian-
// smoothed, subsampled copy of a volume, so the mapping's normal and shape operator do not follow
// scanner noise.
#pragma once

#include "core/volume.h"

namespace homotex {

// How a blur reads beyond the grid's faces.
enum class SmoothEdges {
    clamped,   // the edge samples repeated (docs/mapping.md §1's clamp): a surface continues at right angles to the face
    continued,   // continue_line: each line along its own trend, so a surface keeps the slope it meets the face with
};

// The volume convolved with a Gaussian of standard deviation sigma (world units) along each axis
// (sigma / spacing samples, truncated at 3 sigma, the lines read beyond their ends as `edges`
// says; continued: trends fitted over sigma) and kept at every k-th sample along that axis,
// k = max(1, floor(sigma / (2 spacing))): the blur removes what the finer grid could hold, and the
// B-spline field over the coarser grid stays smooth at the scale of sigma. The result covers the
// same world box from the same origin with spacing k * spacing, and then 3 more samples beyond
// every face, the edge samples repeated (clamped: the same field, as docs/mapping.md §1 clamps outside the
// grid) or continue_beyond_faces' (trends over 2 samples), so the points of the original box and a
// little beyond are evaluated from whole rows in memory, not through clamped indices (a third of
// the smoothed head's evaluations were). sigma <= 0 returns a copy. oneTBB-parallel; the result
// does not depend on the thread count.
//
// Which edges suit a scan is measured, not assumed (core/smooth_choice): a neck cut square to the
// face keeps its smoothed normals best clamped (T1 head: area scale p5 0.866 clamped, 0.78-0.84
// continued), a dose cloud cropped obliquely only continued (p95 1.76 clamped, 1.19 continued).
Volume gaussian_smooth(const Volume& v, double sigma, SmoothEdges edges = SmoothEdges::clamped);

// A line of len samples (line[i * stride]) continued n samples beyond both ends into ext[0, len +
// 2n) (ext[i + n] is sample i): beyond an end, the end sample plus the end's trend times the
// distance, the trend the slope of the least-squares line through the w samples next to it (w
// clamped to [2, len]; a line of one sample continues flat). A linear field stays linear, so a
// level set that crosses the end keeps its slope across it, where clamped samples bend it to meet
// the end at a right angle. (A mirror image, with or without the trend, carries what lies inside
// across the end: the head's jaw beneath its neck cut; measured worse on the head.)
void continue_line(const float* line, std::size_t stride, int len, int n, int w, double* ext);

// The volume continued n samples beyond every face by continue_line along each axis in turn (trends
// over w samples): origin moved n samples back, the same spacing, units and axes. For the mapping's
// field only; the surface itself is docs/mapping.md §1's clamped one. oneTBB-parallel.
Volume continue_beyond_faces(const Volume& v, int n, int w);

}   // namespace homotex
