// The `homotex` subcommands. Each add_* registers its subcommand and options on the app; the
// command runs from the callback and throws InputError on bad input (main prints it, exits 1).
#pragma once

#include "core/fill.h"
#include "core/smooth_choice.h"
#include "extract/fine_extract.h"
#include "extract/marching_cubes.h"
#include "core/frame.h"
#include "core/volume_io.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <string>

namespace homotex::cli {

// Options every command that reads a volume shares: raw layout and the size limit.
struct VolumeInput {
    std::string path;
    std::string raw_dims, raw_type = "uint8", raw_spacing = "1,1,1", raw_endian = "little";
    std::uint64_t raw_header = 0;
    std::uint64_t max_voxels = std::uint64_t(1) << 30;
    std::optional<std::uint64_t> frame;
    std::string series, grid;

    // The positional VOLUME into app, the reading options (raw layout, --max-voxels, --frame,
    // --series, --grid)
    // into `options` (an option group of app's; app itself when none is given).
    void add_options(CLI::App* app, CLI::App* options = nullptr);
    Volume read() const;
};

void add_info(CLI::App& app);
void add_models(CLI::App& app);
void add_pattern(CLI::App& app);
void add_probe(CLI::App& app);
void add_extract(CLI::App& app);
void add_bake(CLI::App& app);
void add_raycast(CLI::App& app);
void add_render(CLI::App& app);
void add_compare(CLI::App& app);

// Parses --inside: "greater" ({f >= iso}) or "less" ({f <= iso}); throws InputError otherwise.
Inside parse_inside(const std::string& s);

// --iso when given, else the volume's suggestion, with a warning naming `path` where the
// suggestion is doubtful (VolumeStats::caution).
double chosen_iso(const std::string& path, const std::optional<double>& given, const VolumeStats& st);
// "iso V" for the commands' summaries, with the rule that suggested V when --iso was not given.
std::string iso_label(double iso, bool given, const VolumeStats& st);

// --surfaces outer|all (and --outer, its synonym for outer): which surfaces a command keeps.
// `outer` (the default of bake and raycast) fills the cavities the outside cannot reach (fill_outer);
// `all` (extract's default) keeps every surface of the level set.
struct SurfacesOption {
    std::string value;
    bool outer_flag = false;
    explicit SurfacesOption(std::string default_value) : value(std::move(default_value)) {}
    void add_options(CLI::App* app);
    // Throws InputError for a value other than outer or all.
    bool outer() const;
};

// --pattern-smooth: "auto" (nothing) or a width >= 0 in world units; throws InputError otherwise.
std::optional<double> parse_pattern_smooth(const std::string& s);

// --extract-supersample auto|1..8: the level set extracted on a grid K times finer than the
// volume's (extract/fine_extract.h); auto: the smallest K of 1, 2, 4, 8 at which the mesh lies
// within a tenth of a voxel of the level set (surface_error's max), the fine grid at most 2^24
// cells.
struct SupersampleOption {
    std::string value = "auto";
    void add_options(CLI::App* app);
    // Nothing for auto; throws InputError for anything but auto or 1 .. 8.
    std::optional<int> given() const;
};
// fill_cavities, with a warning naming `path` when it fills more than half of the samples
// outside the object (its air level suits scans; on a distance field it fills nearly all).
Volume fill_outer(const std::string& path, const Volume& v, double iso, Inside inside, FillReport* report = nullptr);

// x as the shortest decimal that prints it (%g's way).
std::string format_number(double x);

// Parses "a,b,c" (or "a b c") into exactly n doubles; throws InputError naming `what`.
std::vector<double> parse_list(const std::string& s, std::size_t n, const std::string& what);

}   // namespace homotex::cli
