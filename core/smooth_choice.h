// --pattern-smooth auto: the smallest smoothing of the volume at which the mapping keeps the
// pattern's size (docs/mapping.md, "Choosing the smoothing"). The paper's §4.2 takes the normal and
// curvature from a blurred copy of the volume; how blurred depends on the scan's noise and on the
// pattern's size, so the choice is measured, not guessed: docs/mapping.md §7's area scale at a fixed sample
// of surface points, for a few candidate widths, smallest first.
#pragma once

#include "core/bspline.h"
#include "core/frame.h"
#include "core/mapping.h"
#include "core/mapping_analysis.h"
#include "core/smooth.h"

#include <optional>
#include <string>
#include <vector>

namespace homotex {

// What "the pattern keeps its size" means, for this choice and for the bake's verdict: docs/mapping.md §7's
// area scale between these percentiles.
struct SizeBounds {
    double p5_min = 0.85;
    double p95_max = 1.20;
    double median_tolerance = 0.03;   // |median - 1|
    bool holds(const ScaleStats& s) const;
};

struct SmoothCandidate {
    double sigma = 0;   // world units; 0: the volume itself
    SmoothEdges edges = SmoothEdges::clamped;
    ScaleStats scale;
};

struct SmoothChoice {
    double sigma = 0;
    std::string reason;   // one line, for the summary and the report
    std::vector<SmoothCandidate> tried;   // in the order tried
    SmoothEdges edges = SmoothEdges::clamped;
    std::optional<Volume> smoothed;   // mapping_volume(v, sigma, edges)
    bool holds = false;   // the chosen sigma's sample is within the bounds
};

// The volume the mapping's frames are taken from at smoothing width sigma with `edges`:
// gaussian_smooth(v, sigma, edges) for sigma > 0; for 0, nothing (the level set's own field) when
// clamped, v continued by continue_beyond_faces (3 samples, trends over 3) when continued.
std::optional<Volume> mapping_volume(const Volume& v, double sigma, SmoothEdges edges);

// Whether any sample on the grid's six faces is inside the object (its surface meets the grid's border).
bool reaches_a_face(const Volume& v, const LevelSet& ls);

struct SmoothChoiceOptions {
    MappingParams map;   // box, density (1 / pattern size), kind
    int samples = 2048;   // surface points the scale is measured at
    SizeBounds bounds;
    // Candidate sigmas in pattern sizes, tried smallest first; 0 is the volume itself.
    std::vector<double> candidates = {0, 0.25, 0.5, 1, 1.5, 2, 3};
};

// Surface points of v's level set: the centres of an evenly strided selection of the grid cells
// whose corners lie on both sides of iso, projected onto the level set. Deterministic (the same
// points at any thread count); at most `most` points.
std::vector<Vec3> level_set_points(const Volume& v, const LevelSet& ls, int most);

// The scale statistics of the mapping at `points` with the normal and curvature from
// mapping_field (nothing: the surface's own), differences over `step` world units.
ScaleStats scale_at_points(const LevelSet& ls, const Field* mapping_field, const MappingParams& map, const std::vector<Vec3>& points, double step);

// The first candidate (smallest first) whose sample holds o.bounds; when none does, the one with the
// smallest spread (p95 / p5), with a reason that says so. v is the volume ls is the field of.
SmoothChoice choose_pattern_smooth(const Volume& v, const LevelSet& ls, const SmoothChoiceOptions& o);

// The mapping's field as bake and raycast make it: smoothed by a given width (world units; 0:
// the level set's own field), or, with no width, the choice of choose_pattern_smooth at the level
// set's own points. Holds the smoothed copy the field reads; neither copied nor moved.
// The copies of the volume PatternSmoothing(given, ...) holds at its peak (what memory estimates
// count): choosing the width (auto, no `given`) keeps the best copy so far beside the one being
// tried, a given width > 0 one copy, 0 none.
inline int smoothing_copies(const std::optional<double>& given) { return !given ? 2 : *given > 0 ? 1 : 0; }

struct PatternSmoothing {
    PatternSmoothing(std::optional<double> width, const Volume& v, const LevelSet& ls, const MappingParams& map);
    PatternSmoothing(const PatternSmoothing&) = delete;
    PatternSmoothing& operator=(const PatternSmoothing&) = delete;
    const Field* field() const { return field_ ? &*field_ : nullptr; }
    // "16 mm"-style width and its rule, for the summary line.
    std::string describe(const std::string& units) const;

    bool automatic = false;
    SmoothChoice choice;   // automatic: what was tried and why; else sigma alone
private:
    std::optional<Volume> smoothed_;
    std::optional<Field> field_;
};

}   // namespace homotex
