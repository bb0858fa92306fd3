// The outer surface only: the volume with every cavity the outside air cannot reach filled in, so
// the level set keeps the surface seen from outside (a head's skin, not the skull and brain within).
#pragma once

#include "core/frame.h"
#include "core/volume.h"

#include <string>

namespace homotex {

struct FillReport {
    double air_level = 0;   // samples beyond this (on the outside) count as air
    std::size_t exterior = 0;   // outside samples kept: the air reached from the grid's border, and its rim
    std::size_t filled = 0;   // outside samples the air does not reach: raised to just inside
};

// The exterior is the air reached from the grid's border: samples farther outside than the air
// level, a quarter of the way from the value next to the surface (outside_medium) to iso,
// 6-connected to the border, plus every outside sample within two steps of it (the partial-volume
// rim of the surface). Air is told apart from dark tissue this way: in a T1 MRI the skull and CSF
// lie below a skin iso too, and connect the skin to the brain through the airways, but the value
// next to the skin is the air's. At a CT's bone iso the value next to the bone is the soft
// tissue's, which so counts as outside; on a signed distance it is about a voxel outside, so the
// whole outside is exterior (docs/bake.md, "The visible surface"). Where no ray from the faces
// reaches the object, the data's extreme stands in for that value. Every other outside sample is
// set just inside (iso + 1% of the range beyond iso), so the cavities have no surface and the
// field near the exterior is unchanged. Deterministic.
// The value next to the outer surface on its outside: the median, over rays from every second
// sample of the six faces walking inwards, of the sample two steps before the first one inside.
double outside_medium(const Volume& v, double iso, Inside inside);

Volume fill_cavities(const Volume& v, double iso, Inside inside, FillReport* report = nullptr);

// Where the fill is doubtful, why, in one line (else empty): it filled more than half of the
// samples outside the object (its air level suits scans; on a distance field it fills nearly all).
std::string outer_fill_caution(const FillReport& r);

}   // namespace homotex
