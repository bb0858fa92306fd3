#include "core/units.h"

#include "core/error.h"

namespace homotex {

double metres_per_unit(const std::string& units, const std::string& what)
{
    if (units == "mm" || units == "unknown") return 1e-3;
    if (units == "cm") return 1e-2;
    if (units == "m") return 1.0;
    if (units == "um") return 1e-6;
    if (units == "in") return 0.0254;
    throw InputError(what, "unknown unit '" + units + "' (use mm, cm, m, um or in)");
}

}   // namespace homotex
