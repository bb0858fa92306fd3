// Cavity mapping (docs/mapping.md §8, the paper's §4.3): the pattern's intensity p(x), evaluated with the
// mapping throughout the transition zone, carves the object. The carved solid is the set where
// the continuous field g below is >= 0; its zero set is the carved surface.
#pragma once

#include "core/mapping.h"
#include "core/value_blocks.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace homotex {

enum class CavityMode {
    // The paper's: the volume normalised so its transition zone [lo, hi] spans 0..1,
    // f_n = (f - lo) / (hi - lo) (hi on the object's side), and g = f_n - max(iso_n, p).
    // p = 0 leaves the surface where it was; p = 1 carves through the zone to f = hi.
    intensity,
    // For volumes whose transition zone is thin (MRI skin): carve to depth * p below the surface,
    // g = d - depth * p in world units, d the signed distance to the level set (positive on the
    // object's side). Outside, d is the estimate s (f - iso) / |grad f| (g < 0 there whatever p
    // is); inside, the length of the walk onto the level set (project_to_level): the estimate
    // can be off by any factor on a plateau of the field. A point from which no walk reaches the
    // level set within depth plus a voxel counts as deep inside.
    depth,
};

// "intensity" or "depth"; throws InputError naming `what` otherwise.
CavityMode parse_cavity_mode(const std::string& s, const std::string& what = "--cavity-mode");

struct CavityParams {
    CavityMode mode = CavityMode::depth;
    double depth = 0;   // depth mode: world units at p = 1; > 0
    double lo = 0, hi = 1;   // intensity mode: the transition zone in value units (hi on the object's side)
    MappingParams map;   // the mapping that places the cavity pattern (box, density, kind)
    const Field* mapping_field = nullptr;   // the frame's normal and shape operator from here (--pattern-smooth)
};

// g(x) for a level set, a cavity image (its intensity: the mean of R, G, B) and the parameters.
// Holds references: the level set, the image and any mapping field must outlive it.
// The carving's settings before the volume is known (--cavity-mode, --cavity-depth, --cavity-range).
struct CavitySpec {
    CavityMode mode = CavityMode::intensity;
    double depth = 0;   // depth mode: world units at p = 1
    std::optional<std::array<double, 2>> range;   // intensity mode: LO, HI; none: from iso to halfway to the object's extreme
};
// The parameters for the level set at iso of `stats`' volume (map and mapping_field left to the
// caller). Throws InputError naming --cavity-range when HI is not on the object's side of LO or
// the object has no values beyond iso.
CavityParams cavity_params(const CavitySpec& spec, double iso, Inside inside, const VolumeStats& stats);

class CarvedField {
public:
    CarvedField(const LevelSet& surface, const Image& cavity, const CavityParams& p);

    // g at x (>= 0: in the carved solid). Evaluates the pattern only where the surface's field
    // cannot decide the sign alone (see known()).
    double value(const Vec3& x) const;
    // g from a sample of the surface's field at x (value and gradient needed; the Hessian is taken
    // where the pattern must be evaluated, if the sample has none).
    double value(const Vec3& x, const FieldSample& s) const;
    // The pattern's intensity at x: the mapping evaluated with the frame of the level set through x.
    double intensity(const Vec3& x, const FieldSample& s) const;
    // Where g's sign follows from the field alone, to within `margin` world units of the carved
    // zone: +1 (inside for every p in [0,1]), -1 (outside), 0 (the pattern decides). `value` is
    // then a stand-in of that sign: g's bound nearer zero.
    int known(double f, double grad_norm, double margin, double* value) const;
    // The same for a whole region where f lies in [lo, hi] and |grad f| <= grad (ValueBlocks).
    int known_region(double lo, double hi, double grad, double margin) const;

    // known_region for every block of `blocks` (a ValueBlocks of the surface's volume).
    std::vector<signed char> decide_blocks(const ValueBlocks& blocks, double margin) const;

    const LevelSet& surface() const { return ls_; }
    const CavityParams& params() const { return p_; }

private:
    const LevelSet& ls_;
    const Image& img_;
    CavityParams p_;
    double s_;   // +1: the object is f >= iso
    double iso_n_;   // intensity mode: iso normalised
};

}   // namespace homotex
