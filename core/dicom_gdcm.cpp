// The DICOM module (core/dicom_module.h): series found with GDCM's Scanner, slices ordered by
// their Image Position Patient along the slice normal, pixels decoded by GDCM's ImageReader (every
// transfer syntax Debian's GDCM decodes: JPEG, JPEG-LS, JPEG 2000, RLE, deflate), and series or
// Enhanced multi-frame files written by its ImageWriter. docs/formats.md, DICOM, says what is read
// and refused.
#include "core/dicom_module.h"

#include <gdcmAttribute.h>
#include <gdcmDirectory.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageHelper.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>
#include <gdcmScanner.h>
#include <gdcmTrace.h>
#include <gdcmUIDGenerator.h>
#include <gdcmUIDs.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>
#include <vector>

namespace homotex {
namespace {

const gdcm::Tag series_uid_tag(0x0020, 0x000e), modality_tag(0x0008, 0x0060), description_tag(0x0008, 0x103e), position_tag(0x0020, 0x0032),
    orientation_tag(0x0020, 0x0037), frames_tag(0x0028, 0x0008);

// A problem with one file: returned as the module's error.
struct Failure {
    std::string file, problem;
};

// GDCM reports through gdcm::Trace; its errors are kept here (the first line completes a
// message), and its warnings apart (one of them is how it tells a truncated file).
std::ostringstream& gdcm_log()
{
    static std::ostringstream log;
    return log;
}

std::ostringstream& gdcm_warnings()
{
    static std::ostringstream log;
    return log;
}

std::string gdcm_says()
{
    std::string s = gdcm_log().str();
    gdcm_log().str("");
    const std::size_t at = s.find_first_not_of(" \r\n");
    if (at == std::string::npos) return "";
    // GDCM's lines read "Error: In FILE, line N, function F\nwhat"; the second line says what.
    std::istringstream in(s.substr(at));
    std::string line, what;
    while (std::getline(in, line))
        if (!line.empty() && line.rfind("Error:", 0) != 0 && line.rfind("Warning:", 0) != 0) {
            what = line;
            break;
        }
    return what.empty() ? "" : ": " + what;
}

// A multi-valued decimal string ("1.5\-2\3") of exactly n numbers, or an empty vector.
std::vector<double> numbers(const char* s, std::size_t n)
{
    std::vector<double> v;
    if (!s) return v;
    std::string t(s);
    std::replace(t.begin(), t.end(), '\\', ' ');
    std::istringstream in(t);
    double x;
    while (in >> x) v.push_back(x);
    if (v.size() != n || !std::all_of(v.begin(), v.end(), [](double y) { return std::isfinite(y); })) v.clear();
    return v;
}

std::string trimmed(const char* s)
{
    std::string t = s ? s : "";
    while (!t.empty() && (t.back() == ' ' || t.back() == '\0')) t.pop_back();
    return t;
}

using V3 = std::array<double, 3>;
V3 cross(const V3& a, const V3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

std::string transfer_syntax_name(const gdcm::TransferSyntax& ts)
{
    gdcm::UIDs uid;
    if (const char* s = gdcm::TransferSyntax::GetTSString(ts); s && uid.SetFromUID(s)) return uid.GetName();
    return "an unknown transfer syntax";
}

VoxelType voxel_type(const gdcm::PixelFormat& pf, const std::string& file)
{
    switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8: return VoxelType::u8;
    case gdcm::PixelFormat::INT8: return VoxelType::i8;
    case gdcm::PixelFormat::UINT16: return VoxelType::u16;
    case gdcm::PixelFormat::INT16: return VoxelType::i16;
    case gdcm::PixelFormat::UINT32: return VoxelType::u32;
    case gdcm::PixelFormat::INT32: return VoxelType::i32;
    case gdcm::PixelFormat::UINT64: return VoxelType::u64;
    case gdcm::PixelFormat::INT64: return VoxelType::i64;
    case gdcm::PixelFormat::FLOAT32: return VoxelType::f32;
    case gdcm::PixelFormat::FLOAT64: return VoxelType::f64;
    default:
        throw Failure{file,
                      std::string("DICOM pixels of ") + std::to_string(pf.GetBitsAllocated()) + " bits allocated (" + pf.GetScalarTypeAsString() +
                          "): homotex reads 8, 16, 32 and 64-bit integer and float samples"};
    }
}

// One file's image, read and checked: grey-scale, and (`want` given) of the same size in plane.
struct Decoded {
    gdcm::ImageReader reader;
    const gdcm::Image* image = nullptr;
    std::vector<char> buffer;
    VoxelType type = VoxelType::u8;
};

void decode(const std::string& file, Decoded& d, const std::int64_t* want)
{
    d.reader.SetFileName(file.c_str());
    gdcm_warnings().str("");
    if (!d.reader.Read()) throw Failure{file, "cannot read as a DICOM image" + gdcm_says()};
    // (GDCM reads a file cut short in its pixels, pads them, and says so only as a warning.)
    if (gdcm_warnings().str().find("Incomplete Pixel Data") != std::string::npos) throw Failure{file, "truncated: the file ends inside its pixel data"};
    const gdcm::Image& im = d.reader.GetImage();
    d.image = &im;
    if (im.GetPixelFormat().GetSamplesPerPixel() != 1)
        throw Failure{file,
                      "DICOM image of " + std::to_string(im.GetPixelFormat().GetSamplesPerPixel()) + " samples a pixel (" +
                          gdcm::PhotometricInterpretation::GetPIString(im.GetPhotometricInterpretation()) + "): homotex reads grey-scale volumes"};
    const std::int64_t w = im.GetDimension(0), h = im.GetDimension(1);
    if (want && (w != want[0] || h != want[1]))
        throw Failure{file,
                      "a slice of " + std::to_string(w) + " x " + std::to_string(h) + " pixels in a series of " + std::to_string(want[0]) + " x " +
                          std::to_string(want[1])};
    d.type = voxel_type(im.GetPixelFormat(), file);
    const unsigned long bytes = im.GetBufferLength();
    if (bytes == 0) throw Failure{file, "a DICOM image without pixel data"};
    d.buffer.resize(bytes);
    if (!im.GetBuffer(d.buffer.data()))
        throw Failure{file, "cannot decode the pixel data (" + transfer_syntax_name(im.GetTransferSyntax()) + ")" + gdcm_says()};
}

// The files of one series as the scanner saw them.
struct Series {
    std::vector<std::string> files;
    std::string modality, description;
};

std::string describe(const std::string& uid, const Series& s)
{
    std::string d = uid + " (" + (s.modality.empty() ? "no modality" : s.modality);
    if (!s.description.empty()) d += ", '" + s.description + "'";
    return d + ", " + std::to_string(s.files.size()) + (s.files.size() == 1 ? " file)" : " files)");
}

// Slices of one series in order along their normal, with the geometry they imply.
struct Ordered {
    std::vector<std::string> files;
    DicomGeometry geometry;
};

// The signed step between neighbouring slices along `normal`, from their positions (in the order
// they will be stacked; `names` name them in messages, `what` names the series): refused, as
// Failure naming `where`, when two share a position, when a gap is more than 1% (plus 1 um) off
// the median gap or runs the other way, or when the positions drift sideways off the normal (a
// gantry tilt). 1 for a single slice.
double checked_step(const std::vector<V3>& positions, const std::vector<std::string>& names, const V3& normal, const std::string& where,
                    const std::string& what)
{
    const std::size_t n = positions.size();
    if (n < 2) return 1;
    std::vector<double> along(n), gaps(n - 1);
    for (std::size_t k = 0; k < n; ++k) along[k] = dot(positions[k], normal);
    for (std::size_t k = 0; k + 1 < n; ++k) gaps[k] = along[k + 1] - along[k];
    const double extent = along[n - 1] - along[0], same = 1e-6 * std::max(1.0, std::abs(extent));
    // Repeated positions first (several volumes in one series), then the gaps against their
    // median: the odd one out is named.
    for (std::size_t k = 0; k + 1 < n; ++k)
        if (std::abs(gaps[k]) < same) {
            std::size_t count = 0;
            for (const double x : along) count += std::abs(x - along[k]) < same;
            std::ostringstream m;
            m << what << ": " << count << " slices share the position " << along[k]
              << " mm along the normal (several acquisitions, echoes or time points in one series): homotex reads one volume";
            throw Failure{where, m.str()};
        }
    std::vector<double> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double tolerance = 1e-3 + 0.01 * std::abs(median);   // positions are decimal strings, rounded by their writer
    for (std::size_t k = 0; k + 1 < n; ++k)
        if (std::abs(gaps[k] - median) > tolerance) {
            std::ostringstream m;
            m << "irregular slice spacing: " << std::abs(gaps[k]) << " mm " << (gaps[k] * median < 0 ? "backwards " : "") << "between " << names[k] << " and "
              << names[k + 1] << ", " << std::abs(median) << " mm between most of its " << n
              << " slices (a missing slice?); homotex reads evenly spaced slices";
            throw Failure{where, m.str()};
        }
    // The positions must advance along the normal: a sideways drift is a gantry tilt.
    const V3 d{positions[n - 1][0] - positions[0][0], positions[n - 1][1] - positions[0][1], positions[n - 1][2] - positions[0][2]};
    const double length = std::sqrt(dot(d, d)), off = std::sqrt(std::max(0.0, length * length - extent * extent));
    if (off > 1e-3 + 1e-3 * length) {
        std::ostringstream m;
        m << "the slices' positions move " << off << " mm sideways over " << std::abs(extent) << " mm along their normal (a gantry tilt of " << std::fixed
          << std::setprecision(1) << std::atan2(off, std::abs(extent)) * 180 / M_PI
          << " degrees): homotex reads untilted series; resample it first (e.g. 3D Slicer's Resample Scalar Volume)";
        throw Failure{where, m.str()};
    }
    return extent / double(n - 1);
}

Ordered order_slices(const std::string& folder, const Series& s, const gdcm::Scanner& scan)
{
    struct Slice {
        std::string file;
        V3 position;
        double along;
    };
    std::vector<Slice> slices;
    std::vector<double> iop0;
    for (const std::string& f : s.files) {
        const std::vector<double> iop = numbers(scan.GetValue(f.c_str(), orientation_tag), 6);
        const std::vector<double> ipp = numbers(scan.GetValue(f.c_str(), position_tag), 3);
        if (iop.empty()) throw Failure{f, "DICOM slice without a valid Image Orientation Patient (0020,0037): its place in the volume is unknown"};
        if (ipp.empty()) throw Failure{f, "DICOM slice without a valid Image Position Patient (0020,0032): its place in the volume is unknown"};
        if (iop0.empty()) iop0 = iop;
        for (int c = 0; c < 6; ++c)
            if (std::abs(iop[c] - iop0[c]) > 1e-4)
                throw Failure{
                    f, "its Image Orientation Patient differs from the series' first slice (" + s.files[0] + "): homotex reads series of parallel slices"};
        slices.push_back({f, {ipp[0], ipp[1], ipp[2]}, 0});
    }
    V3 row{iop0[0], iop0[1], iop0[2]}, col{iop0[3], iop0[4], iop0[5]};
    const double lr = std::sqrt(dot(row, row)), lc = std::sqrt(dot(col, col));
    if (lr < 1e-3 || lc < 1e-3) throw Failure{s.files[0], "Image Orientation Patient has a zero direction"};
    for (int a = 0; a < 3; ++a) row[a] /= lr, col[a] /= lc;
    V3 normal = cross(row, col);
    const double ln = std::sqrt(dot(normal, normal));
    if (std::abs(dot(row, col)) > 1e-3 || ln < 1e-3) throw Failure{s.files[0], "Image Orientation Patient's row and column directions are not perpendicular"};
    for (double& x : normal) x /= ln;
    for (Slice& sl : slices) sl.along = dot(sl.position, normal);
    std::sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.along < b.along || (a.along == b.along && a.file < b.file); });

    std::vector<V3> positions;
    std::vector<std::string> names;
    for (const Slice& sl : slices) positions.push_back(sl.position), names.push_back(std::filesystem::path(sl.file).filename().string());
    const double step = checked_step(positions, names, normal, folder, "series " + describe(trimmed(scan.GetValue(s.files[0].c_str(), series_uid_tag)), s));
    const std::size_t n = slices.size();
    Ordered o;
    for (const Slice& sl : slices) o.files.push_back(sl.file);
    DicomGeometry& g = o.geometry;
    g.dims[2] = std::int64_t(n);
    g.spacing[2] = step;
    for (int r = 0; r < 3; ++r) g.axes[r] = row[r], g.axes[3 + r] = col[r], g.axes[6 + r] = normal[r], g.origin[r] = slices[0].position[r];
    return o;
}

// The Image Position Patient of every frame of an enhanced multi-frame file (Per-frame Functional
// Groups, Plane Position), in frame order; empty when any is missing.
std::vector<V3> frame_positions(const gdcm::DataSet& ds)
{
    const gdcm::Tag per_frame(0x5200, 0x9230), plane_position(0x0020, 0x9113);
    if (!ds.FindDataElement(per_frame)) return {};
    const gdcm::SmartPointer<gdcm::SequenceOfItems> frames = ds.GetDataElement(per_frame).GetValueAsSQ();
    if (!frames) return {};
    std::vector<V3> out;
    for (gdcm::SequenceOfItems::SizeType i = 1; i <= frames->GetNumberOfItems(); ++i) {
        const gdcm::DataSet& item = frames->GetItem(i).GetNestedDataSet();
        if (!item.FindDataElement(plane_position)) return {};
        const gdcm::SmartPointer<gdcm::SequenceOfItems> plane = item.GetDataElement(plane_position).GetValueAsSQ();
        if (!plane || plane->GetNumberOfItems() < 1) return {};
        const gdcm::DataSet& p = plane->GetItem(1).GetNestedDataSet();
        if (!p.FindDataElement(position_tag)) return {};
        gdcm::Attribute<0x0020, 0x0032> ipp;
        ipp.SetFromDataElement(p.GetDataElement(position_tag));
        const V3 x{ipp.GetValue(0), ipp.GetValue(1), ipp.GetValue(2)};
        if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) return {};
        out.push_back(x);
    }
    return out;
}

// The scan of `files` for the tags that group and order them; the files that are DICOM with a
// Series Instance UID, by series (ordered by UID: the same choice and the same error every run).
std::map<std::string, Series> find_series(const std::vector<std::string>& files, gdcm::Scanner& scan)
{
    for (const gdcm::Tag& t : {series_uid_tag, modality_tag, description_tag, position_tag, orientation_tag, frames_tag}) scan.AddTag(t);
    scan.Scan(files);
    std::map<std::string, Series> by_uid;
    for (const std::string& f : files) {
        if (!scan.IsKey(f.c_str())) continue;
        const std::string uid = trimmed(scan.GetValue(f.c_str(), series_uid_tag));
        if (uid.empty()) continue;   // (a DICOMDIR, a structured report without a series ...)
        Series& s = by_uid[uid];
        s.files.push_back(f);
        if (s.modality.empty()) s.modality = trimmed(scan.GetValue(f.c_str(), modality_tag));
        if (s.description.empty()) s.description = trimmed(scan.GetValue(f.c_str(), description_tag));
    }
    for (auto& [uid, s] : by_uid) std::sort(s.files.begin(), s.files.end());
    return by_uid;
}

std::int64_t frames_of(const gdcm::Scanner& scan, const std::string& file)
{
    const char* s = scan.GetValue(file.c_str(), frames_tag);
    return s ? std::max(1L, std::strtol(s, nullptr, 10)) : 1;
}

void read_dicom(const std::string& path, const std::string& wanted, const DicomSink& sink)
{
    // 1. The files: a folder's (with its subfolders), or the one file given. A single-frame file
    //    stands for its series: the files of its folder with its Series Instance UID.
    const bool folder = std::filesystem::is_directory(path);
    std::vector<std::string> files;
    if (folder) {
        gdcm::Directory dir;
        dir.Load(path, true);
        files = dir.GetFilenames();
        if (files.empty()) throw Failure{path, "an empty folder: no DICOM files in it or below it"};
    } else {
        files = {path};
    }
    auto scan = std::make_unique<gdcm::Scanner>();
    std::map<std::string, Series> series = find_series(files, *scan);
    std::string where = path, series_uid = wanted;
    if (!folder) {
        if (series.empty()) throw Failure{path, "not a DICOM image file (no Series Instance UID)" + gdcm_says()};
        if (frames_of(*scan, path) == 1) {
            const std::string own = series.begin()->first;
            if (!series_uid.empty() && series_uid != own) throw Failure{path, "--series " + series_uid + ": this file belongs to series " + own};
            series_uid = own;
            where = std::filesystem::path(path).parent_path().string();
            if (where.empty()) where = ".";
            gdcm::Directory dir;
            dir.Load(where, false);
            scan = std::make_unique<gdcm::Scanner>();
            series = find_series(dir.GetFilenames(), *scan);
        }
    }

    // 2. The series.
    if (series.empty())
        throw Failure{path,
                      "no DICOM image files in this folder or below it (" + std::to_string(files.size()) + (files.size() == 1 ? " file" : " files") +
                          " looked at)"};
    auto chosen = series.end();
    if (!series_uid.empty()) {
        chosen = series.find(series_uid);
    } else if (series.size() == 1) {
        chosen = series.begin();
    }
    if (chosen == series.end()) {
        std::string list;
        for (const auto& [uid, s] : series) list += (list.empty() ? "" : "; ") + describe(uid, s);
        if (!series_uid.empty()) throw Failure{path, "no series " + series_uid + " here; the series are: " + list};
        throw Failure{path, "holds " + std::to_string(series.size()) + " series; choose one with --series UID: " + list};
    }
    const Series& s = chosen->second;

    // 3. The geometry: one multi-frame file's own, or the slices' positions.
    Ordered o;
    const bool multiframe = s.files.size() == 1 && frames_of(*scan, s.files[0]) > 1;
    for (const std::string& f : s.files)
        if (frames_of(*scan, f) > 1 && !multiframe) throw Failure{f, "a multi-frame file in a series of several files: give the file itself"};
    Decoded first;
    if (multiframe) {
        decode(s.files[0], first, nullptr);
        const gdcm::Image& im = *first.image;
        if (im.GetNumberOfDimensions() != 3) throw Failure{s.files[0], "a multi-frame DICOM file whose frames GDCM does not stack as a volume"};
        o.files = s.files;
        DicomGeometry& g = o.geometry;
        g.dims[2] = im.GetDimension(2);
        for (int a = 0; a < 3; ++a) g.spacing[a] = im.GetSpacing(a), g.origin[a] = im.GetOrigin(a);
        const double* dc = im.GetDirectionCosines();
        const V3 row{dc[0], dc[1], dc[2]}, col{dc[3], dc[4], dc[5]}, normal = cross(row, col);
        V3 k_axis = normal;
        // The frames' own positions (Enhanced CT, MR ...: Plane Position in the per-frame
        // functional groups), checked as a series' slices are, give the step and its direction;
        // else the spacing GDCM reads (Spacing Between Slices).
        const std::vector<V3> positions = frame_positions(first.reader.GetFile().GetDataSet());
        if (positions.size() == std::size_t(g.dims[2]) && g.dims[2] > 1) {
            std::vector<std::string> names;
            for (std::size_t k = 0; k < positions.size(); ++k) names.push_back("frame " + std::to_string(k + 1));
            const double step = checked_step(positions, names, normal, s.files[0], "the file");
            g.spacing[2] = std::abs(step);
            if (step < 0)
                for (double& x : k_axis) x = -x;
            for (int a = 0; a < 3; ++a) g.origin[a] = positions[0][a];
            g.orientation = "Image Orientation Patient and the frames' Plane Positions (LPS), turned into RAS";
        } else {
            g.orientation = "Image Orientation and Position Patient (LPS), turned into RAS; the spacing between frames from the file";
        }
        for (int r = 0; r < 3; ++r) g.axes[r] = row[r], g.axes[3 + r] = col[r], g.axes[6 + r] = k_axis[r];
    } else {
        o = order_slices(where, s, *scan);
        decode(o.files[0], first, nullptr);
        // In plane, the image's own spacing (Pixel Spacing, rows and columns in DICOM's order).
        for (int a = 0; a < 2; ++a) o.geometry.spacing[a] = first.image->GetSpacing(a);
        o.geometry.orientation = "Image Orientation and Position Patient (LPS), turned into RAS; slices ordered along their normal";
    }
    DicomGeometry& g = o.geometry;
    g.dims[0] = first.image->GetDimension(0), g.dims[1] = first.image->GetDimension(1);
    g.format = std::string(multiframe ? "DICOM multi-frame file, series " : "DICOM series ") + describe(chosen->first, s) + ", " +
        transfer_syntax_name(first.image->GetTransferSyntax());

    // 4. The samples, slice by slice in order (each file's own rescale).
    sink.begin(g);
    for (std::size_t k = 0; k < o.files.size(); ++k) {
        Decoded d;
        Decoded& slice = k == 0 ? first : d;
        if (k > 0) decode(o.files[k], slice, g.dims);
        const gdcm::Image& im = *slice.image;
        sink.samples(std::int64_t(k), multiframe ? g.dims[2] : 1, slice.buffer.data(), slice.type, im.GetSlope(), im.GetIntercept());
        if (k == 0) std::vector<char>().swap(first.buffer);
    }
}

gdcm::TransferSyntax::TSType transfer_syntax(const std::string& name)
{
    if (name == "raw" || name.empty()) return gdcm::TransferSyntax::ExplicitVRLittleEndian;
    if (name == "rle") return gdcm::TransferSyntax::RLELossless;
    if (name == "jpeg-lossless") return gdcm::TransferSyntax::JPEGLosslessProcess14_1;
    if (name == "jpeg-ls") return gdcm::TransferSyntax::JPEGLSLossless;
    if (name == "jpeg2000") return gdcm::TransferSyntax::JPEG2000Lossless;
    throw Failure{"", "unknown DICOM transfer syntax '" + name + "' (raw, rle, jpeg-lossless, jpeg-ls or jpeg2000)"};
}

template <std::uint16_t G, std::uint16_t E>
void put(gdcm::DataSet& ds, const std::string& value)
{
    gdcm::Attribute<G, E> a;
    a.SetValue(value.c_str());
    ds.Replace(a.GetAsDataElement());
}

// One file: `slices` slices from `first` on (a single-frame image, or all of them multi-frame).
void write_file(const std::string& file, const DicomOutput& out, std::int64_t first, std::int64_t slices, const std::string& instance_uid, int number)
{
    const DicomGeometry& g = out.geometry;
    gdcm::ImageWriter w;
    gdcm::Image& im = w.GetImage();
    im.SetNumberOfDimensions(out.multiframe ? 3 : 2);
    im.SetDimension(0, unsigned(g.dims[0]));
    im.SetDimension(1, unsigned(g.dims[1]));
    if (out.multiframe) im.SetDimension(2, unsigned(slices));
    im.SetPixelFormat(gdcm::PixelFormat::INT16);
    im.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
    im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
    for (unsigned a = 0; a < 3; ++a) {
        im.SetSpacing(a, g.spacing[a]);
        im.SetOrigin(a, g.origin[a] + double(first) * g.spacing[2] * g.axes[6 + a]);   // (one at a time: SetOrigin(double*) sets only 2 on a 2-D image)
    }
    im.SetDirectionCosines(g.axes);
    im.SetSlope(out.slope);
    im.SetIntercept(out.intercept);
    const std::size_t plane = std::size_t(g.dims[0]) * std::size_t(g.dims[1]);
    gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
    pixels.SetByteValue(reinterpret_cast<const char*>(out.samples + plane * std::size_t(first)), std::uint32_t(plane * std::size_t(slices) * 2));
    im.SetDataElement(pixels);

    gdcm::DataSet& ds = w.GetFile().GetDataSet();
    const bool mr = out.modality == "MR";
    put<0x0008, 0x0016>(ds,
                        out.multiframe ? (mr ? "1.2.840.10008.5.1.4.1.1.4.1" : "1.2.840.10008.5.1.4.1.1.2.1")
                                       : (mr ? "1.2.840.10008.5.1.4.1.1.4" : "1.2.840.10008.5.1.4.1.1.2"));
    put<0x0008, 0x0018>(ds, instance_uid);
    put<0x0020, 0x000d>(ds, out.series_uid + ".1");   // study
    put<0x0020, 0x000e>(ds, out.series_uid);
    put<0x0020, 0x0052>(ds, out.series_uid + ".2");   // frame of reference
    put<0x0008, 0x0060>(ds, out.modality);
    put<0x0008, 0x103e>(ds, out.description);
    gdcm::Attribute<0x0020, 0x0013> instance_number;   // (an integer string)
    instance_number.SetValue(number);
    ds.Replace(instance_number.GetAsDataElement());
    put<0x0010, 0x0010>(ds, "homotex^volume");
    // The instance's creation and the study's date and time, which GDCM would fill with the
    // clock's, left empty: the same volume, the same files.
    put<0x0008, 0x0012>(ds, "");
    put<0x0008, 0x0013>(ds, "");
    put<0x0008, 0x0020>(ds, "");
    put<0x0008, 0x0030>(ds, "");

    const gdcm::TransferSyntax::TSType ts = transfer_syntax(out.transfer_syntax);
    gdcm::ImageChangeTransferSyntax change;
    if (ts != gdcm::TransferSyntax::ExplicitVRLittleEndian) {
        change.SetTransferSyntax(ts);
        change.SetInput(im);
        if (!change.Change()) throw Failure{file, "cannot encode the pixels as " + transfer_syntax_name(ts) + gdcm_says()};
        w.SetImage(change.GetOutput());
    }
    w.SetFileName(file.c_str());
    if (!w.Write()) throw Failure{file, "cannot write" + gdcm_says()};
}

void write_dicom(const std::string& path, const DicomOutput& out)
{
    if (out.series_uid.empty() || out.series_uid.size() > 60) throw Failure{path, "a DICOM series UID of 1 to 60 characters is needed"};
    if (out.multiframe) {
        // GDCM places frame k at origin + k * spacing * (row x column): a grid whose third axis
        // runs the other way is written from its last slice, and a sheared one cannot be.
        const DicomGeometry& g = out.geometry;
        const V3 row{g.axes[0], g.axes[1], g.axes[2]}, col{g.axes[3], g.axes[4], g.axes[5]}, k_axis{g.axes[6], g.axes[7], g.axes[8]};
        const double c = dot(cross(row, col), k_axis);
        if (std::abs(c) < 1 - 1e-9)
            throw Failure{path, "a multi-frame DICOM file holds frames along their normal; this grid's slices are sheared (write a series)"};
        if (c > 0) return write_file(path, out, 0, g.dims[2], out.series_uid + ".3", 1);
        DicomOutput flipped = out;
        const std::size_t plane = std::size_t(g.dims[0]) * std::size_t(g.dims[1]), n = std::size_t(g.dims[2]);
        std::vector<std::int16_t> samples(plane * n);
        for (std::size_t k = 0; k < n; ++k) std::copy_n(out.samples + plane * (n - 1 - k), plane, samples.begin() + std::ptrdiff_t(plane * k));
        flipped.samples = samples.data();
        for (int r = 0; r < 3; ++r) {
            flipped.geometry.origin[r] = g.origin[r] + double(n - 1) * g.spacing[2] * k_axis[r];
            flipped.geometry.axes[6 + r] = -k_axis[r];
        }
        return write_file(path, flipped, 0, g.dims[2], out.series_uid + ".3", 1);
    }
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) throw Failure{path, "cannot create the folder: " + ec.message()};
    for (std::int64_t k = 0; k < out.geometry.dims[2]; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "IM%05lld.dcm", static_cast<long long>(k + 1));
        write_file((std::filesystem::path(path) / name).string(), out, k, 1, out.series_uid + ".3." + std::to_string(k + 1), int(k + 1));
    }
}

// Runs `f`, turning its Failure into the module's error; GDCM's errors go to the log meanwhile.
template <class F>
bool guarded(const char* path, std::string* culprit, std::string* error, F&& f)
{
    gdcm::Trace::DebugOff();
    gdcm::Trace::SetErrorStream(gdcm_log());
    gdcm::Trace::SetWarningStream(gdcm_warnings());
    gdcm_log().str("");
    // Rescale Slope and Intercept are applied whatever the SOP class (GDCM by default reads them
    // for CT and a few others only).
    gdcm::ImageHelper::SetForceRescaleInterceptSlope(true);
    try {
        f();
        return true;
    } catch (const Failure& e) {
        *culprit = e.file.empty() ? path : e.file;
        *error = e.problem;
    } catch (const std::bad_alloc&) {
        *culprit = path;
        *error = "out of memory while reading DICOM";
    }
    return false;
}

bool read_entry(const char* path, const char* series, const DicomSink* sink, std::string* culprit, std::string* error)
{
    return guarded(path, culprit, error, [&] { read_dicom(path, series ? series : "", *sink); });
}

bool write_entry(const char* path, const DicomOutput* out, std::string* culprit, std::string* error)
{
    return guarded(path, culprit, error, [&] { write_dicom(path, *out); });
}

const DicomModule api{dicom_module_abi, read_entry, write_entry};

}   // namespace
}   // namespace homotex

extern "C" __attribute__((visibility("default"))) const homotex::DicomModule* homotex_dicom_api() { return &homotex::api; }
