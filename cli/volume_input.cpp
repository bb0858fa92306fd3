#include "cli/commands.h"

#include "core/error.h"

#include <cstdio>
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
    if (!in.eof() || v.size() != n)
        throw InputError(what, "expected " + std::to_string(n) + " numbers separated by commas, got '" + s + "'");
    return v;
}

Inside parse_inside(const std::string& s)
{
    if (s == "greater") return Inside::greater;
    if (s == "less") return Inside::less;
    throw InputError("--inside", "use greater or less, got '" + s + "'");
}

void check_iso_in_range(const std::string& path, double iso, const VolumeStats& st)
{
    if (iso >= st.min && iso <= st.max) return;
    std::ostringstream s;
    s << "iso " << iso << " is outside the data range [" << st.min << ", " << st.max << "]";
    throw InputError(path, s.str());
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
    const std::size_t outside = r.filled + r.exterior;
    if (outside > 0 && double(r.filled) > 0.5 * double(outside))
        std::fprintf(stderr,
                     "homotex: warning: %s: --outer filled %.0f%% of the samples outside the object: its air level (a quarter of the way from the "
                     "extreme value to iso) is made for scans, and this volume's outside is not air of that kind (a distance field?); leave --outer out\n",
                     path.c_str(), 100.0 * double(r.filled) / double(outside));
    if (report) *report = r;
    return out;
}

void VolumeInput::add_options(CLI::App* app)
{
    app->add_option("volume", path, "Volume file: .nii, .nii.gz, .hdr, .nrrd, .nhdr, or raw with --raw-dims")->required();
    app->add_option("--raw-dims", raw_dims, "Read VOLUME as headerless raw data with these dims, NX,NY,NZ");
    app->add_option("--raw-type", raw_type, "Raw voxel type: uint8 int8 uint16 int16 uint32 int32 uint64 int64 float32 float64")->capture_default_str();
    app->add_option("--raw-spacing", raw_spacing, "Raw sample spacing SX,SY,SZ in world units")->capture_default_str();
    app->add_option("--raw-endian", raw_endian, "Raw byte order: little or big")->capture_default_str();
    app->add_option("--raw-header", raw_header, "Raw header bytes to skip")->capture_default_str();
    app->add_option("--max-voxels", max_voxels, "Refuse volumes with more samples than this")->capture_default_str();
}

Volume VolumeInput::read() const
{
    ReadOptions opt;
    opt.max_voxels = max_voxels;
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

}  // namespace homotex::cli
