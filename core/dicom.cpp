// DICOM through the module (core/dicom_module.h): the volume's checks, allocation and sample
// conversion on this side, GDCM's work on the other.
#include "core/dicom_module.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/module.h"
#include "core/volume_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace homotex {

namespace {

const DicomModule& dicom_module(const std::string& path)
{
    return module_table<DicomModule>(path, "libhomotex_dicom.so", "homotex_dicom_api", dicom_module_abi, "DICOM needs GDCM");
}

// A stable Series Instance UID for `v`: "2.25." and a 64-bit FNV-1a hash of its geometry and
// samples, so that the same volume is written as the same files.
std::string content_uid(const Volume& v)
{
    std::uint64_t h = 1469598103934665603ull;
    const auto mix = [&](const void* p, std::size_t n) {
        for (std::size_t i = 0; i < n; ++i) h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
    };
    const int dims[3] = {v.nx, v.ny, v.nz};
    mix(dims, sizeof dims);
    mix(v.spacing.data(), 3 * sizeof(double));
    mix(v.origin.data(), 3 * sizeof(double));
    mix(v.axes.data(), 9 * sizeof(double));
    mix(v.data.data(), v.data.size() * sizeof(float));
    return "2.25." + std::to_string(h);
}

}   // namespace

namespace detail {

bool is_dicom_file(const std::string& path)
{
    if (ends_with_ci(path, ".dcm") || ends_with_ci(path, ".dicom") || ends_with_ci(path, ".ima")) return true;
    // Part 10 files: a 128-byte preamble, then "DICM".
    char head[132] = {};
    std::ifstream f(path, std::ios::binary);
    return f.read(head, sizeof head) && std::memcmp(head + 128, "DICM", 4) == 0;
}

Volume read_dicom(const std::string& path, const ReadOptions& opt)
{
    const DicomModule& m = dicom_module(path);
    Volume v;
    DicomSink sink;
    sink.begin = [&](const DicomGeometry& g) {
        begin_volume(v, path, g.dims, Vec3(g.spacing[0], g.spacing[1], g.spacing[2]), opt);
        v.units = "mm";   // (DICOM's patient coordinates are millimetres)
        set_lps_geometry(v, Eigen::Map<const Mat3>(g.axes), Vec3(g.origin[0], g.origin[1], g.origin[2]));
        v.format = g.format;
        v.orientation = g.orientation;
    };
    sink.samples = [&](std::int64_t first, std::int64_t slices, const void* samples, VoxelType type, double slope, double intercept) {
        const std::size_t plane = std::size_t(v.nx) * std::size_t(v.ny);
        HOMOTEX_CHECK(first >= 0 && first + slices <= v.nz, "slices past the volume");
        convert_samples(samples, type, plane * std::size_t(slices), slope, intercept, v.data.data() + plane * std::size_t(first));
    };
    std::string culprit, error;
    bool ok;
    {
        QuietStderr quiet;   // (the codecs' own lines: GDCM's errors are collected by the module)
        ok = m.read(path.c_str(), opt.series.c_str(), &sink, &culprit, &error);
    }
    if (!ok) throw InputError(culprit, error);
    return v;
}

}   // namespace detail

void write_dicom(const std::string& path, const Volume& v, const DicomWriteOptions& o)
{
    std::string target = path;
    while (target.size() > 1 && target.back() == '/') target.pop_back();
    if (!o.multiframe && std::filesystem::exists(target)) throw InputError(target, "exists: a DICOM series is written into a new folder");
    const DicomModule& m = dicom_module(target);

    // The samples as int16 with a rescale: integers in range as they are, else the range spread
    // over the 65535 steps (value = slope * sample + intercept).
    const auto [lo_it, hi_it] = std::minmax_element(v.data.begin(), v.data.end());
    const double lo = v.data.empty() ? 0 : *lo_it, hi = v.data.empty() ? 0 : *hi_it;
    const bool integral = lo >= -32768 && hi <= 32767 && std::all_of(v.data.begin(), v.data.end(), [](float x) { return x == std::round(x); });
    DicomOutput out;
    out.slope = integral || hi == lo ? 1 : (hi - lo) / 65535.0;
    out.intercept = integral ? 0 : hi == lo ? lo : lo + 32768 * out.slope;
    std::vector<std::int16_t> q(v.data.size());
    std::transform(v.data.begin(), v.data.end(), q.begin(),
                   [&](float x) { return std::int16_t(std::clamp(std::round((double(x) - out.intercept) / out.slope), -32768.0, 32767.0)); });
    out.samples = q.data();

    DicomGeometry& g = out.geometry;
    g.dims[0] = v.nx, g.dims[1] = v.ny, g.dims[2] = v.nz;
    Mat3 lps;
    Vec3 origin;
    detail::lps_geometry(v, lps, origin);
    for (int a = 0; a < 3; ++a) {
        g.spacing[a] = v.spacing[a];
        g.origin[a] = origin[a];
        for (int r = 0; r < 3; ++r) g.axes[3 * a + r] = lps(r, a);
    }
    out.multiframe = o.multiframe;
    out.transfer_syntax = o.transfer_syntax;
    out.series_uid = o.series_uid.empty() ? content_uid(v) : o.series_uid;
    out.modality = o.modality;
    out.description = o.description;
    write_atomically(target, [&](const std::string& tmp) {
        std::string culprit, error;
        if (!m.write(tmp.c_str(), &out, &culprit, &error)) throw InputError(culprit == tmp ? target : culprit, error);
    });
}

}   // namespace homotex
