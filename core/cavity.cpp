#include "core/cavity.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>

namespace homotex {

CavityMode parse_cavity_mode(const std::string& s, const std::string& what)
{
    if (s == "intensity") return CavityMode::intensity;
    if (s == "depth") return CavityMode::depth;
    throw InputError(what, "use intensity or depth, got '" + s + "'");
}

CarvedField::CarvedField(const LevelSet& surface, const Image& cavity, const CavityParams& p)
    : ls_(surface), img_(cavity), p_(p), s_(surface.inside == Inside::greater ? 1.0 : -1.0)
{
    HOMOTEX_CHECK(p.mode != CavityMode::depth || p.depth > 0, "cavity depth");
    HOMOTEX_CHECK(p.mode != CavityMode::intensity || p.hi != p.lo, "cavity range");
    iso_n_ = (surface.iso - p.lo) / (p.hi - p.lo);
}

double CarvedField::intensity(const Vec3& x, const FieldSample& s) const
{
    // The frame needs the Hessian: s may come without it (value_gradient).
    FieldSample m;
    if (p_.mapping_field) m = p_.mapping_field->sample(x);
    if (!p_.mapping_field || !(m.grad.squaredNorm() > 0)) m = s.hess.isZero() ? ls_.field.sample(x) : s;
    if (!(m.grad.squaredNorm() > 0)) return 0;
    SurfaceFrame fr = frame_from_sample(x, m, ls_.inside);
    fr.P = fr.P.cwiseMax(p_.map.box.lo).cwiseMin(p_.map.box.hi);
    const Color c = shade_frame(fr, p_.map, img_);
    return std::clamp((double(c[0]) + double(c[1]) + double(c[2])) / 3, 0.0, 1.0);
}

int CarvedField::known(double f, double grad_norm, double margin, double* value) const
{
    if (p_.mode == CavityMode::depth) {
        if (!(grad_norm > 0)) {
            *value = s_ * (f - ls_.iso) >= 0 ? 1 : -1;
            return s_ * (f - ls_.iso) >= 0 ? 1 : -1;
        }
        // Outside the object g < 0 whatever p is. Inside, the first-order estimate can be off by
        // any factor (on a plateau of the field it is huge though the surface is near), so only
        // the walk in value() decides.
        const double d = s_ * (f - ls_.iso) / grad_norm;
        if (d < -margin) return *value = d, -1;
        return 0;
    }
    const double fn = (f - p_.lo) / (p_.hi - p_.lo);
    const double m = margin * grad_norm / std::abs(p_.hi - p_.lo);
    if (fn < iso_n_ - m) return *value = fn - iso_n_, -1;
    if (fn > 1 + m) return *value = fn - 1, 1;
    return 0;
}

int CarvedField::known_region(double lo, double hi, double grad, double margin) const
{
    // The object's side of iso, in the field's own sign.
    const double a = s_ * (lo - ls_.iso), b = s_ * (hi - ls_.iso);
    const double dmin = std::min(a, b), dmax = std::max(a, b);
    if (p_.mode == CavityMode::depth) {
        if (dmax < 0 && (grad == 0 || dmax / grad < -margin)) return -1;
        if (dmin > 0 && grad > 0 && dmin / grad > p_.depth + margin) return 1;
        return 0;
    }
    const double n0 = (lo - p_.lo) / (p_.hi - p_.lo), n1 = (hi - p_.lo) / (p_.hi - p_.lo);
    const double m = margin * grad / std::abs(p_.hi - p_.lo);
    if (std::max(n0, n1) < iso_n_ - m) return -1;
    if (std::min(n0, n1) > 1 + m) return 1;
    return 0;
}

double CarvedField::value(const Vec3& x, const FieldSample& s) const
{
    double v = 0;
    if (known(s.value, s.grad.norm(), 0, &v) != 0) return v;
    if (p_.mode == CavityMode::depth) {
        // In the carved zone the first-order estimate is not trusted: the distance is the walk
        // onto the level set. Where no walk reaches it within the depth and a voxel, x is deep
        // inside a plateau of the field (the filled interior of --outer), not below the surface.
        // (Outside, known() has returned already.)
        ProjectOptions po;
        po.max_distance = p_.depth + ls_.field.min_spacing();
        po.max_steps = 40;
        const std::optional<Vec3> P = project_to_level(ls_.field, ls_.iso, x, po);
        if (!P) return ls_.field.min_spacing();   // deeper than the carve reaches: inside
        const double d = (*P - x).norm();
        if (d > p_.depth) return d - p_.depth;   // inside for every p
        return d - p_.depth * intensity(x, s);
    }
    const double p = intensity(x, s);
    const double fn = (s.value - p_.lo) / (p_.hi - p_.lo);
    return fn - std::max(iso_n_, p);
}

std::vector<signed char> CarvedField::decide_blocks(const ValueBlocks& blocks, double margin) const
{
    std::vector<signed char> out(blocks.count());
    for (std::size_t i = 0; i < out.size(); ++i) {
        const ValueBlocks::Range& r = blocks.range(int(i));
        out[i] = static_cast<signed char>(known_region(r.lo, r.hi, r.grad, margin));
    }
    return out;
}

double CarvedField::value(const Vec3& x) const { return value(x, ls_.field.value_gradient(x)); }

CavityParams cavity_params(const CavitySpec& spec, double iso, Inside inside, const VolumeStats& st)
{
    CavityParams p;
    p.mode = spec.mode;
    p.depth = spec.depth;
    if (spec.range) {
        p.lo = (*spec.range)[0], p.hi = (*spec.range)[1];
        if ((inside == Inside::greater) != (p.hi > p.lo))
            throw InputError("--cavity-range", "HI must lie on the object's side of LO (above it for --inside greater)");
    } else {
        p.lo = iso;
        p.hi = inside == Inside::greater ? iso + 0.5 * (double(st.max) - iso) : iso - 0.5 * (iso - double(st.min));
        if (p.hi == p.lo) throw InputError("--cavity-range", "the object has no values beyond iso: give LO,HI");
    }
    return p;
}

}   // namespace homotex
