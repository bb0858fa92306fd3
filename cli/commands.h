// The `homotex` subcommands. Each add_* registers its subcommand and options on the app; the
// command runs from the callback and throws InputError on bad input (main prints it, exits 1).
#pragma once

#include "core/fill.h"
#include "core/frame.h"
#include "core/volume_io.h"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace homotex::cli {

// Options every command that reads a volume shares: raw layout and the size limit.
struct VolumeInput {
    std::string path;
    std::string raw_dims, raw_type = "uint8", raw_spacing = "1,1,1", raw_endian = "little";
    std::uint64_t raw_header = 0;
    std::uint64_t max_voxels = std::uint64_t(1) << 30;

    void add_options(CLI::App* app);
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

// Throws InputError naming `path` when iso lies outside the volume's value range [st.min, st.max].
void check_iso_in_range(const std::string& path, double iso, const VolumeStats& st);
// "iso V" for the commands' summaries, with the rule that suggested V when --iso was not given.
std::string iso_label(double iso, bool given, const VolumeStats& st);

// --outer: fill_cavities, with a warning naming `path` when it fills more than half of the samples
// outside the object (its air level suits scans; on a distance field it fills nearly all).
Volume fill_outer(const std::string& path, const Volume& v, double iso, Inside inside, FillReport* report = nullptr);

// Parses "a,b,c" (or "a b c") into exactly n doubles; throws InputError naming `what`.
std::vector<double> parse_list(const std::string& s, std::size_t n, const std::string& what);

}  // namespace homotex::cli
