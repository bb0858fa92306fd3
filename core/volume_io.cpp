// Volume reading: format dispatch, the checks every format shares, sample conversion, raw files.
#include "core/volume_io.h"

#include "core/error.h"
#include "core/file_util.h"
#include "core/huge_pages.h"
#include "core/memory.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace homotex {

namespace detail {
std::size_t type_size(VoxelType t)
{
    switch (t) {
    case VoxelType::u8:
    case VoxelType::i8: return 1;
    case VoxelType::u16:
    case VoxelType::i16: return 2;
    case VoxelType::u32:
    case VoxelType::i32:
    case VoxelType::f32: return 4;
    case VoxelType::u64:
    case VoxelType::i64:
    case VoxelType::f64: return 8;
    }
    return 1;
}
}   // namespace detail

namespace {
using detail::type_size;

template <class T>
void convert_typed(const void* src, std::size_t n, double slope, double inter, float* dst)
{
    const T* s = static_cast<const T*>(src);
    if (slope == 1.0 && inter == 0.0) {
        for (std::size_t i = 0; i < n; ++i) dst[i] = float(s[i]);
    } else {
        for (std::size_t i = 0; i < n; ++i) dst[i] = float(slope * double(s[i]) + inter);
    }
}

std::string dims_text(const std::int64_t d[3]) { return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]); }
}   // namespace

VoxelType parse_voxel_type(const std::string& s, const std::string& what)
{
    static const std::pair<const char*, VoxelType> names[] = {
        {"u8", VoxelType::u8},       {"uint8", VoxelType::u8},  {"i8", VoxelType::i8},       {"int8", VoxelType::i8},    {"u16", VoxelType::u16},
        {"uint16", VoxelType::u16},  {"i16", VoxelType::i16},   {"int16", VoxelType::i16},   {"u32", VoxelType::u32},    {"uint32", VoxelType::u32},
        {"i32", VoxelType::i32},     {"int32", VoxelType::i32}, {"u64", VoxelType::u64},     {"uint64", VoxelType::u64}, {"i64", VoxelType::i64},
        {"int64", VoxelType::i64},   {"f32", VoxelType::f32},   {"float32", VoxelType::f32}, {"float", VoxelType::f32},  {"f64", VoxelType::f64},
        {"float64", VoxelType::f64}, {"double", VoxelType::f64}};
    for (auto& [n, t] : names)
        if (s == n) return t;
    throw InputError(what, "unknown voxel type '" + s + "' (use uint8, int8, uint16, int16, uint32, int32, uint64, int64, float32 or float64)");
}

const char* voxel_type_name(VoxelType t)
{
    switch (t) {
    case VoxelType::u8: return "uint8";
    case VoxelType::i8: return "int8";
    case VoxelType::u16: return "uint16";
    case VoxelType::i16: return "int16";
    case VoxelType::u32: return "uint32";
    case VoxelType::i32: return "int32";
    case VoxelType::u64: return "uint64";
    case VoxelType::i64: return "int64";
    case VoxelType::f32: return "float32";
    case VoxelType::f64: return "float64";
    }
    return "?";
}

namespace detail {

void convert_samples(const void* src, VoxelType t, std::size_t n, double slope, double inter, float* dst)
{
    switch (t) {
    case VoxelType::u8: convert_typed<std::uint8_t>(src, n, slope, inter, dst); break;
    case VoxelType::i8: convert_typed<std::int8_t>(src, n, slope, inter, dst); break;
    case VoxelType::u16: convert_typed<std::uint16_t>(src, n, slope, inter, dst); break;
    case VoxelType::i16: convert_typed<std::int16_t>(src, n, slope, inter, dst); break;
    case VoxelType::u32: convert_typed<std::uint32_t>(src, n, slope, inter, dst); break;
    case VoxelType::i32: convert_typed<std::int32_t>(src, n, slope, inter, dst); break;
    case VoxelType::u64: convert_typed<std::uint64_t>(src, n, slope, inter, dst); break;
    case VoxelType::i64: convert_typed<std::int64_t>(src, n, slope, inter, dst); break;
    case VoxelType::f32: convert_typed<float>(src, n, slope, inter, dst); break;
    case VoxelType::f64: convert_typed<double>(src, n, slope, inter, dst); break;
    }
}

std::uint64_t read_samples(Volume& v, VoxelType t, bool swap, double slope, double inter, const std::function<std::size_t(unsigned char*, std::size_t)>& read)
{
    const std::size_t ts = type_size(t), n = v.size();
    reserve_huge(v.data, n);
    v.data.resize(n);
    constexpr std::size_t piece = std::size_t(1) << 22;   // samples a read: 4 to 32 MB, whole samples
    std::vector<unsigned char> buf(std::min(n, piece) * ts);
    std::uint64_t got = 0;
    for (std::size_t done = 0; done < n;) {
        const std::size_t want = std::min(n - done, piece) * ts;
        const std::size_t r = read(buf.data(), want);
        got += r;
        if (r < want) break;
        if (swap && ts > 1)
            for (std::size_t i = 0; i < want; i += ts) std::reverse(buf.begin() + std::ptrdiff_t(i), buf.begin() + std::ptrdiff_t(i + ts));
        convert_samples(buf.data(), t, want / ts, slope, inter, v.data.data() + done);
        done += want / ts;
    }
    return got;
}

void set_lps_geometry(Volume& v, const Mat3& lps_axes, const Vec3& origin_lps)
{
    v.axes = (lps_to_ras.asDiagonal() * lps_axes).unaryExpr([](double x) { return x + 0.0; });   // (no -0 from a flipped 0)
    for (int a = 0; a < 3; ++a) v.axes.col(a).normalize();
    v.origin = v.axes.inverse() * lps_to_ras.cwiseProduct(origin_lps);
}

void lps_geometry(const Volume& v, Mat3& lps_axes, Vec3& origin_lps)
{
    const auto clean = [](double x) { return x + 0.0; };
    lps_axes = (lps_to_ras.asDiagonal() * v.axes).unaryExpr(clean);
    origin_lps = lps_to_ras.cwiseProduct(v.axes * v.origin).unaryExpr(clean);
}

void check_header(const std::string& path, const std::int64_t dims[3], const Vec3& spacing, const ReadOptions& opt)
{
    for (int a = 0; a < 3; ++a)
        if (dims[a] < 2) throw InputError(path, "dims " + dims_text(dims) + ": a volume needs at least 2 samples on every axis");
    const double voxels = double(dims[0]) * double(dims[1]) * double(dims[2]);
    if (voxels > double(opt.max_voxels)) {
        std::ostringstream s;
        s << "dims " << dims_text(dims) << " (" << voxels << " voxels) exceed the limit of " << opt.max_voxels << " voxels (--max-voxels)";
        throw InputError(path, s.str());
    }
    check_memory(path, std::uint64_t(voxels) * sizeof(float), "the volume (" + std::to_string(std::uint64_t(voxels)) + " voxels as float)");
    for (int a = 0; a < 3; ++a) {
        if (std::isfinite(spacing[a]) && spacing[a] > 0) continue;
        const char* kind = spacing[a] == 0 ? "zero" : spacing[a] < 0 ? "negative" : "invalid";
        std::ostringstream s;
        s << kind << " spacing along "
          << "xyz"[a] << " (" << spacing[a] << "); spacing must be positive";
        throw InputError(path, s.str());
    }
}

std::uint64_t chosen_frame(const std::string& path, std::uint64_t frames, const ReadOptions& opt)
{
    const std::string choices = frames > 1 ? "--frame 0 .. " + std::to_string(frames - 1) : "--frame 0";
    if (!opt.frame) {
        if (frames > 1) throw InputError(path, "a 4-D volume of " + std::to_string(frames) + " frames: choose one with " + choices);
        return 0;
    }
    if (*opt.frame >= frames)
        throw InputError(path,
                         "--frame " + std::to_string(*opt.frame) + ": the file has " + std::to_string(frames) + (frames == 1 ? " frame" : " frames") + " (" +
                             choices + ")");
    return *opt.frame;
}

void begin_volume(Volume& v, const std::string& path, const std::int64_t dims[3], const Vec3& spacing, const ReadOptions& opt)
{
    check_header(path, dims, spacing, opt);
    chosen_frame(path, 1, opt);
    v.nx = int(dims[0]), v.ny = int(dims[1]), v.nz = int(dims[2]);
    v.spacing = spacing;
    reserve_huge(v.data, v.size());
    v.data.resize(v.size());
}

std::string frame_suffix(std::uint64_t frame, std::uint64_t frames)
{
    return frames > 1 ? ", frame " + std::to_string(frame) + " of " + std::to_string(frames) : "";
}

void check_finite(const std::string& path, const Volume& v)
{
    std::size_t bad = 0, first = 0;
    for (std::size_t i = 0; i < v.data.size(); ++i)
        if (!std::isfinite(v.data[i])) {
            if (bad == 0) first = i;
            ++bad;
        }
    if (bad) {
        const std::size_t i = first % v.nx, j = (first / v.nx) % v.ny, k = first / (std::size_t(v.nx) * v.ny);
        std::ostringstream s;
        s << bad << " voxel" << (bad > 1 ? "s are" : " is") << " NaN or Inf (first at voxel " << i << "," << j << "," << k
          << "); fix the data or mask them before use";
        throw InputError(path, s.str());
    }
}

Volume read_raw(const std::string& path, const RawLayout& L, const ReadOptions& opt)
{
    const std::int64_t dims[3] = {L.dims[0], L.dims[1], L.dims[2]};
    check_header(path, dims, L.spacing, opt);
    chosen_frame(path, 1, opt);
    std::error_code ec;
    const auto fsize = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read: " + ec.message());
    const std::size_t n = std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]);
    const std::uint64_t need = L.header_bytes + n * type_size(L.type);
    std::ostringstream layout;
    layout << dims_text(dims) << " " << voxel_type_name(L.type) << " after " << L.header_bytes << " header bytes";
    if (fsize < need) throw InputError(path, "truncated: " + std::to_string(fsize) + " bytes, " + layout.str() + " needs " + std::to_string(need));
    if (fsize > need)
        throw InputError(path,
                         "size mismatch: " + std::to_string(fsize) + " bytes, " + layout.str() + " needs exactly " + std::to_string(need) +
                             " (check --raw-dims, --raw-type and --raw-header)");

    Volume v;
    v.nx = int(dims[0]), v.ny = int(dims[1]), v.nz = int(dims[2]);
    v.spacing = L.spacing;
    v.units = "unknown";
    v.format = std::string("raw ") + voxel_type_name(L.type) + (type_size(L.type) > 1 ? (L.big_endian ? " big-endian" : " little-endian") : "") +
        (L.header_bytes ? " after " + std::to_string(L.header_bytes) + " header bytes" : "");
    v.orientation = "none: --raw-spacing alone";
    std::ifstream in(path, std::ios::binary);
    in.seekg(std::streamoff(L.header_bytes));
    const bool host_big = std::endian::native == std::endian::big;
    const std::uint64_t got = read_samples(v, L.type, L.big_endian != host_big, 1.0, 0.0, [&](unsigned char* to, std::size_t bytes) {
        in.read(reinterpret_cast<char*>(to), std::streamsize(bytes));
        return std::size_t(in.gcount());
    });
    if (got < need - L.header_bytes) throw InputError(path, "read failed after " + std::to_string(got) + " bytes");
    return v;
}

}   // namespace detail

Volume read_volume(const std::string& path, const ReadOptions& opt)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
    const bool folder = std::filesystem::is_directory(path, ec);
    if (folder && opt.raw) throw InputError(path, "is a folder, not a raw volume file");
    if (!folder) {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw InputError(path, "cannot open for reading");
    }
    const bool nifti = ends_with_ci(path, ".nii") || ends_with_ci(path, ".nii.gz") || ends_with_ci(path, ".hdr") || ends_with_ci(path, ".hdr.gz");
    const bool nrrd = ends_with_ci(path, ".nrrd") || ends_with_ci(path, ".nhdr"), metaimage = ends_with_ci(path, ".mha") || ends_with_ci(path, ".mhd");
    const bool vdb = !opt.raw && !folder && ends_with_ci(path, ".vdb");
    const bool dicom = !opt.raw && (folder || (!nifti && !nrrd && !metaimage && !vdb && detail::is_dicom_file(path)));
    if (!opt.series.empty() && !dicom) throw InputError(path, "--series " + opt.series + ": not DICOM (--series chooses a DICOM series)");
    if (!opt.grid.empty() && !vdb) throw InputError(path, "--grid " + opt.grid + ": not an OpenVDB file (--grid chooses a grid of a .vdb)");
    Volume v;
    if (opt.raw) {
        v = detail::read_raw(path, *opt.raw, opt);
    } else if (dicom) {
        v = detail::read_dicom(path, opt);
    } else if (nifti) {
        v = detail::read_nifti(path, opt);
    } else if (nrrd) {
        v = detail::read_nrrd(path, opt);
    } else if (metaimage) {
        v = detail::read_metaimage(path, opt);
    } else if (vdb) {
        v = detail::read_vdb(path, opt);
    } else {
        throw InputError(
            path,
            "unknown volume format (expected .nii, .nii.gz, .hdr, .nrrd, .nhdr, .mha, .mhd, .vdb, or DICOM: a folder, a .dcm file or a file starting with "
            "DICOM's preamble; for raw data give --raw-dims and --raw-type)");
    }
    detail::check_finite(path, v);
    return v;
}

}   // namespace homotex
