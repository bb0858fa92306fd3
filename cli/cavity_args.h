// The cavity options `bake` and `raycast` share (docs/mapping.md §8).
#pragma once

#include "core/cavity.h"
#include "core/volume.h"
#include "extract/carve.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace homotex::cli {

struct CavityArgs {
    std::string image, mode = "intensity", range;
    double depth = 0;
    int supersample = CarveOptions{}.supersample;

    void add_options(CLI::App* app);
    bool given() const { return !image.empty(); }
    // Checks the options that need no data (throws InputError naming the option).
    void check() const;
    // --cavity-mode, --cavity-depth and --cavity-range, parsed.
    CavitySpec spec() const;
    // The parameters for a level set of `stats`' volume: intensity mode's zone from --cavity-range,
    // default from iso to halfway to the object's extreme value.
    CavityParams params(double iso, Inside inside, const VolumeStats& stats) const;
};

}   // namespace homotex::cli
