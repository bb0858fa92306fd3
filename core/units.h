// World units: what one unit of a volume or patch file is, in metres.
#pragma once

#include <string>

namespace homotex {

// Metres per world unit for a unit name: "mm" (and "unknown": medical volumes are mm) 1e-3,
// "cm" 1e-2, "m" 1, "um" 1e-6, "in" 0.0254 (patch files have no units). Throws InputError naming `what` for any other name.
double metres_per_unit(const std::string& units, const std::string& what = "--units");

}   // namespace homotex
