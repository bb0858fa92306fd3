#include "cli/commands.h"

#include "core/error.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace homotex::cli {

std::vector<double> parse_list(const std::string& s, std::size_t n, const std::string& what)
{
    std::string t = s;
    for (char& c : t)
        if (c == ',' || c == 'x') c = ' ';
    std::istringstream in(t);
    std::vector<double> v;
    double x;
    while (in >> x) v.push_back(x);
    if (!in.eof() || v.size() != n) throw InputError(what, "expected " + std::to_string(n) + " numbers separated by commas, got '" + s + "'");
    return v;
}

Inside parse_inside(const std::string& s)
{
    if (s == "greater") return Inside::greater;
    if (s == "less") return Inside::less;
    throw InputError("--inside", "use greater or less, got '" + s + "'");
}

std::string format_number(double x)
{
    std::ostringstream s;
    s << x;
    return s.str();
}

double chosen_iso(const std::string& path, const std::optional<double>& given, const VolumeStats& st)
{
    if (given) return *given;
    if (!st.caution.empty()) std::fprintf(stderr, "homotex: warning: %s: %s\n", path.c_str(), st.caution.c_str());
    return double(st.suggested_iso);
}

std::string iso_label(double iso, bool given, const VolumeStats& st)
{
    std::ostringstream s;
    s << "iso " << iso;
    if (!given) s << " (suggested: " << describe(st.suggested_by) << ")";
    return s.str();
}

Volume fill_outer(const std::string& path, const Volume& v, double iso, Inside inside, FillReport* report)
{
    FillReport r;
    Volume out = fill_cavities(v, iso, inside, &r);
    if (const std::string c = outer_fill_caution(r); !c.empty()) std::fprintf(stderr, "homotex: warning: %s: %s\n", path.c_str(), c.c_str());
    if (report) *report = r;
    return out;
}

std::optional<double> parse_pattern_smooth(const std::string& s)
{
    if (s == "auto") return std::nullopt;
    char* end = nullptr;
    const double x = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != 0 || !std::isfinite(x) || x < 0) throw InputError("--pattern-smooth", "must be auto or a width >= 0, got '" + s + "'");
    return x;
}

void SupersampleOption::add_options(CLI::App* app)
{
    app->add_option("--extract-supersample", value,
                    "Fine samples per voxel along each axis for the level set's mesh, 1 .. 8, or auto: the smallest of 1, 2, 4, 8 at which the mesh lies "
                    "within a tenth of a voxel of the level set")
        ->capture_default_str();
}

std::optional<int> SupersampleOption::given() const
{
    if (value == "auto") return std::nullopt;
    if (value.size() == 1 && value[0] >= '1' && value[0] <= '8') return value[0] - '0';
    throw InputError("--extract-supersample", "must be auto or 1 .. 8, got '" + value + "'");
}

void SurfacesOption::add_options(CLI::App* app)
{
    CLI::Option* surfaces =
        app->add_option("--surfaces", value,
                        "outer: only the surface seen from outside (the cavities the outside air cannot reach are filled: a head's skin, not its skull "
                        "and brain); all: every surface of the level set")
            ->capture_default_str();
    app->add_flag("--outer", outer_flag, "The same as --surfaces outer")->excludes(surfaces);
}

bool SurfacesOption::outer() const
{
    if (value != "outer" && value != "all") throw InputError("--surfaces", "must be outer or all, got '" + value + "'");
    return outer_flag || value == "outer";
}

void VolumeInput::add_options(CLI::App* app, CLI::App* options)
{
    app->add_option(
           "volume", path,
           "Volume: .nii, .nii.gz, .hdr, .nrrd, .nhdr, .mha, .mhd, .vdb, DICOM (a folder, a slice of a series, a multi-frame file), or raw with --raw-dims")
        ->required();
    CLI::App* o = options ? options : app;
    o->add_option("--raw-dims", raw_dims, "Read VOLUME as headerless raw data with these dims, NX,NY,NZ");
    o->add_option("--raw-type", raw_type, "Raw voxel type: uint8 int8 uint16 int16 uint32 int32 uint64 int64 float32 float64")->capture_default_str();
    o->add_option("--raw-spacing", raw_spacing, "Raw sample spacing SX,SY,SZ in world units")->capture_default_str();
    o->add_option("--raw-endian", raw_endian, "Raw byte order: little or big")->capture_default_str();
    o->add_option("--raw-header", raw_header, "Raw header bytes to skip")->capture_default_str();
    o->add_option("--max-voxels", max_voxels, "Refuse volumes with more samples than this")->capture_default_str();
    o->add_option("--frame", frame, "The frame of a 4-D volume (NIfTI dim[4], an NRRD's or MetaImage's fourth axis) to read, from 0");
    o->add_option("--series", series, "The DICOM series (its Series Instance UID) to read from a folder that holds several");
    o->add_option("--grid", grid, "The grid (by name) to read from an OpenVDB file that holds several");
}

Volume VolumeInput::read() const
{
    ReadOptions opt;
    opt.max_voxels = max_voxels;
    opt.frame = frame;
    opt.series = series;
    opt.grid = grid;
    RawLayout raw;
    if (!raw_dims.empty()) {
        const auto d = parse_list(raw_dims, 3, "--raw-dims");
        for (int a = 0; a < 3; ++a) {
            if (d[a] != double(int(d[a]))) throw InputError("--raw-dims", "dims must be whole numbers, got '" + raw_dims + "'");
            raw.dims[a] = int(d[a]);
        }
        const auto sp = parse_list(raw_spacing, 3, "--raw-spacing");
        raw.spacing = Vec3(sp[0], sp[1], sp[2]);
        raw.type = parse_voxel_type(raw_type);
        if (raw_endian != "little" && raw_endian != "big") throw InputError("--raw-endian", "use little or big, got '" + raw_endian + "'");
        raw.big_endian = raw_endian == "big";
        raw.header_bytes = raw_header;
        opt.raw = &raw;
    }
    return read_volume(path, opt);
}

}   // namespace homotex::cli
