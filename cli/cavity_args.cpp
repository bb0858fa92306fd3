#include "cli/cavity_args.h"

#include "cli/commands.h"
#include "core/error.h"

namespace homotex::cli {

void CavityArgs::add_options(CLI::App* app)
{
    app->add_option("--cavity", image, "Carve the object with this image's intensity (docs/mapping.md §8), placed by the same mapping as the pattern");
    app->add_option("--cavity-mode", mode, "intensity (the transition zone normalised to 0..1, the paper's) or depth (world units below the surface)")
        ->capture_default_str();
    app->add_option("--cavity-depth", depth, "depth mode: world units carved where the intensity is 1");
    app->add_option("--cavity-range", range, "intensity mode: LO,HI, the transition zone in value units (default: iso to halfway to the object's extreme)");
    app->add_option("--supersample", supersample, "Fine samples per voxel along each axis for the carved surface, 1 .. 8")->capture_default_str();
}

void CavityArgs::check() const
{
    if (!given()) {
        if (mode != "intensity" || depth != 0 || !range.empty() || supersample != CarveOptions{}.supersample)
            throw InputError("--cavity", "the cavity options need --cavity IMG");
        return;
    }
    const CavityMode m = parse_cavity_mode(mode);
    if (supersample < 1 || supersample > 8) throw InputError("--supersample", "must be in 1 .. 8");
    if (m == CavityMode::depth && !(depth > 0)) throw InputError("--cavity-depth", "depth mode needs a positive --cavity-depth");
    if (m == CavityMode::intensity && depth != 0) throw InputError("--cavity-depth", "is for --cavity-mode depth");
    if (m == CavityMode::depth && !range.empty()) throw InputError("--cavity-range", "is for --cavity-mode intensity");
    if (!range.empty()) {
        const std::vector<double> r = parse_list(range, 2, "--cavity-range");
        if (!(r[0] != r[1])) throw InputError("--cavity-range", "LO and HI must differ");
    }
}

CavitySpec CavityArgs::spec() const
{
    CavitySpec s;
    s.mode = parse_cavity_mode(mode);
    s.depth = depth;
    if (!range.empty()) {
        const std::vector<double> r = parse_list(range, 2, "--cavity-range");
        s.range = {r[0], r[1]};
    }
    return s;
}

CavityParams CavityArgs::params(double iso, Inside inside, const VolumeStats& st) const { return cavity_params(spec(), iso, inside, st); }

}   // namespace homotex::cli
