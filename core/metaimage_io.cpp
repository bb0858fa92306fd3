// MetaImage (.mha: the header and the samples in one file; .mhd: a header naming its data file),
// ITK's and 3D Slicer's format: "Key = Value" lines, the last ElementDataFile, then the samples
// (raw or zlib-compressed). No Debian package carries the MetaIO library alone (ITK and VTK keep
// their own copies inside the toolkits), and the header is a handful of lines: read here, every
// count and size checked before it is used.
//
// Geometry: ITK's. Physical space is LPS; TransformMatrix (or Rotation, Orientation) lists the
// direction of the grid's i axis, then j's, then k's; Offset (or Position, Origin) is sample 0's
// position. Both are turned into RAS, the project's scanner frame, as NRRD's LPS is
// (docs/mapping.md, "Conventions in one place"). AnatomicalOrientation is reported, not used: ITK
// writes it from the matrix.
#include "core/error.h"
#include "core/file_util.h"
#include "core/memory.h"
#include "core/volume_io.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace homotex::detail {

namespace {

constexpr std::size_t header_most_lines = 1000;   // a header longer than this is not a MetaImage header
constexpr std::size_t header_most_line = 65536;   // bytes in one header line

std::string lower(std::string s)
{
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string trimmed(const std::string& s)
{
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

struct Header {
    std::map<std::string, std::string> fields;   // lower-case key -> value as written
    std::uint64_t data_offset = 0;   // where the samples start in the header's file (LOCAL)
    bool has(const std::string& key) const { return fields.count(key) != 0; }
    const std::string& at(const std::string& key) const { return fields.at(key); }
};

// The header's lines up to and including ElementDataFile.
Header read_header(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "cannot open for reading");
    Header h;
    std::string line;
    for (std::size_t n = 0; n < header_most_lines; ++n) {
        line.clear();
        char c;
        while (in.get(c) && c != '\n') {
            line.push_back(c);
            if (line.size() > header_most_line) throw InputError(path, "MetaImage header: a line longer than " + std::to_string(header_most_line) + " bytes");
        }
        if (!in && line.empty()) throw InputError(path, "MetaImage header: ends before ElementDataFile");
        const auto eq = line.find('=');
        if (eq == std::string::npos) {
            if (trimmed(line).empty()) continue;
            throw InputError(path, "MetaImage header: line " + std::to_string(n + 1) + " is not 'Key = Value'");
        }
        const std::string key = lower(trimmed(line.substr(0, eq)));
        h.fields[key] = trimmed(line.substr(eq + 1));
        if (key == "elementdatafile") {
            h.data_offset = std::uint64_t(in.tellg());
            std::error_code ec;
            if (!in) h.data_offset = std::filesystem::file_size(path, ec);
            return h;
        }
    }
    throw InputError(path, "MetaImage header: no ElementDataFile in its first " + std::to_string(header_most_lines) + " lines");
}

std::vector<double> numbers(const std::string& path, const Header& h, const std::string& key, std::size_t count, const std::string& name)
{
    std::istringstream s(h.at(key));
    std::vector<double> out;
    std::string word;
    while (s >> word) {
        char* end = nullptr;
        const double x = std::strtod(word.c_str(), &end);
        if (end == word.c_str() || *end) throw InputError(path, "MetaImage " + name + ": '" + word + "' is not a number");
        out.push_back(x);
    }
    if (out.size() != count) throw InputError(path, "MetaImage " + name + ": " + std::to_string(out.size()) + " values, expected " + std::to_string(count));
    for (const double x : out)
        if (!std::isfinite(x)) throw InputError(path, "MetaImage " + name + ": a value is not finite");
    return out;
}

bool flag(const std::string& path, const Header& h, const std::string& key, const std::string& name)
{
    if (!h.has(key)) return false;
    const std::string v = lower(h.at(key));
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    throw InputError(path, "MetaImage " + name + ": '" + h.at(key) + "' is neither True nor False");
}

VoxelType element_type(const std::string& path, const std::string& t)
{
    static const std::map<std::string, VoxelType> types = {
        {"MET_UCHAR", VoxelType::u8},  {"MET_CHAR", VoxelType::i8},    {"MET_USHORT", VoxelType::u16},    {"MET_SHORT", VoxelType::i16},
        {"MET_UINT", VoxelType::u32},  {"MET_INT", VoxelType::i32},    {"MET_LONG_LONG", VoxelType::i64}, {"MET_ULONG_LONG", VoxelType::u64},
        {"MET_FLOAT", VoxelType::f32}, {"MET_DOUBLE", VoxelType::f64},
    };
    if (const auto it = types.find(t); it != types.end()) return it->second;
    if (t == "MET_LONG" || t == "MET_ULONG")
        throw InputError(path, "MetaImage ElementType " + t + ": its size differs between writers; homotex reads MET_INT or MET_LONG_LONG");
    throw InputError(path, "MetaImage ElementType '" + t + "': homotex reads scalar integer and float volumes (MET_UCHAR .. MET_DOUBLE)");
}

bool file_is_local(const Header& h) { return lower(h.at("elementdatafile")) == "local"; }

// The data's file: the header's own for LOCAL, else the named file beside the header.
std::string data_file(const std::string& path, const Header& h)
{
    const std::string name = h.at("elementdatafile");
    if (file_is_local(h)) return path;
    if (lower(name).rfind("list", 0) == 0 || name.find('%') != std::string::npos)
        throw InputError(path, "MetaImage ElementDataFile '" + name + "': a list of slice files; homotex reads one data file or LOCAL");
    const std::filesystem::path p = std::filesystem::path(path).parent_path() / name;
    std::error_code ec;   // (the error_code forms: a name too long for the system is a missing file, not an exception)
    if (!std::filesystem::is_regular_file(p, ec)) throw InputError(path, "MetaImage ElementDataFile '" + name + "': no such file beside the header");
    return p.string();
}

// Inflates the zlib stream from `in` (at most `most` compressed bytes), `out` bytes at a time.
class Inflater {
public:
    Inflater(const std::string& path, std::ifstream& in, std::uint64_t most) : path_(path), in_(in), left_(most)
    {
        if (inflateInit(&z_) != Z_OK) throw InputError(path, "MetaImage: cannot start zlib");
    }
    ~Inflater() { inflateEnd(&z_); }
    Inflater(const Inflater&) = delete;
    Inflater& operator=(const Inflater&) = delete;

    // Up to `bytes` inflated bytes into `to`; fewer only at the stream's end.
    std::size_t read(unsigned char* to, std::size_t bytes)
    {
        z_.next_out = to;
        z_.avail_out = unsigned(bytes);
        while (z_.avail_out > 0 && !ended_) {
            if (z_.avail_in == 0) {
                const std::size_t want = std::size_t(std::min<std::uint64_t>(buf_.size(), left_));
                in_.read(reinterpret_cast<char*>(buf_.data()), std::streamsize(want));
                const std::size_t got = std::size_t(in_.gcount());
                if (got == 0) throw InputError(path_, "truncated: MetaImage compressed data ends before its samples");
                left_ -= got;
                z_.next_in = buf_.data();
                z_.avail_in = unsigned(got);
            }
            const int r = inflate(&z_, Z_NO_FLUSH);
            if (r == Z_STREAM_END)
                ended_ = true;
            else if (r != Z_OK)
                throw InputError(path_, std::string("MetaImage compressed data: ") + (z_.msg ? z_.msg : "corrupt zlib stream"));
        }
        return bytes - z_.avail_out;
    }

private:
    const std::string& path_;
    std::ifstream& in_;
    std::uint64_t left_;
    z_stream z_{};
    std::vector<unsigned char> buf_ = std::vector<unsigned char>(1 << 20);
    bool ended_ = false;
};

}   // namespace

Volume read_metaimage(const std::string& path, const ReadOptions& opt)
{
    // 1. The header: what the samples are and where.
    const Header h = read_header(path);
    if (h.has("objecttype") && lower(h.at("objecttype")) != "image")
        throw InputError(path, "MetaImage ObjectType '" + h.at("objecttype") + "': homotex reads images");
    if (!h.has("ndims")) throw InputError(path, "MetaImage header: no NDims");
    const std::vector<double> nd = numbers(path, h, "ndims", 1, "NDims");
    if (nd[0] != 3 && nd[0] != 4) throw InputError(path, "MetaImage NDims " + h.at("ndims") + ": homotex reads 3-D volumes and one frame of a 4-D one");
    const std::size_t ndims = std::size_t(nd[0]);
    if (!h.has("dimsize")) throw InputError(path, "MetaImage header: no DimSize");
    const std::vector<double> size = numbers(path, h, "dimsize", ndims, "DimSize");
    for (const double s : size)
        if (s < 1 || s != std::floor(s) || s > 2147483647.0) throw InputError(path, "MetaImage DimSize: '" + h.at("dimsize") + "' is not a size");
    if (h.has("elementnumberofchannels") && numbers(path, h, "elementnumberofchannels", 1, "ElementNumberOfChannels")[0] != 1)
        throw InputError(path, "MetaImage ElementNumberOfChannels " + h.at("elementnumberofchannels") + ": homotex reads scalar volumes");
    if (h.has("binarydata") && !flag(path, h, "binarydata", "BinaryData"))
        throw InputError(path, "MetaImage BinaryData False (text samples): homotex reads binary data");
    if (!h.has("elementtype")) throw InputError(path, "MetaImage header: no ElementType");
    const VoxelType type = element_type(path, h.at("elementtype"));
    const bool msb = flag(path, h, "binarydatabyteordermsb", "BinaryDataByteOrderMSB") || flag(path, h, "elementbyteordermsb", "ElementByteOrderMSB");
    const bool compressed = flag(path, h, "compresseddata", "CompressedData");

    // 2. The geometry, in RAS.
    const std::int64_t dims[3] = {std::int64_t(size[0]), std::int64_t(size[1]), std::int64_t(size[2])};
    const std::string spacing_key = h.has("elementspacing") ? "elementspacing" : h.has("elementsize") ? "elementsize" : "";
    Vec3 spacing = Vec3::Ones();
    if (!spacing_key.empty()) {
        const std::vector<double> s = numbers(path, h, spacing_key, ndims, spacing_key == "elementspacing" ? "ElementSpacing" : "ElementSize");
        spacing = Vec3(s[0], s[1], s[2]);
    }
    check_header(path, dims, spacing, opt);
    const std::uint64_t frames = ndims == 4 ? std::uint64_t(size[3]) : 1;
    const std::uint64_t frame = chosen_frame(path, frames, opt);
    Mat3 lps = Mat3::Identity();   // the grid's axes, columns, in LPS
    for (const char* key : {"transformmatrix", "rotation", "orientation"})
        if (h.has(key)) {
            const std::vector<double> m = numbers(path, h, key, ndims * ndims, "TransformMatrix");
            for (int a = 0; a < 3; ++a)
                for (int r = 0; r < 3; ++r) lps(r, a) = m[std::size_t(a) * ndims + std::size_t(r)];
            break;
        }
    if (std::abs(lps.determinant()) < 1e-6) throw InputError(path, "MetaImage TransformMatrix: the axes' directions are not independent");
    Vec3 origin_lps = Vec3::Zero();
    for (const char* key : {"offset", "position", "origin"})
        if (h.has(key)) {
            const std::vector<double> o = numbers(path, h, key, ndims, "Offset");
            origin_lps = Vec3(o[0], o[1], o[2]);
            break;
        }
    Volume v;
    v.nx = int(dims[0]), v.ny = int(dims[1]), v.nz = int(dims[2]);
    v.spacing = spacing;
    v.units = "mm";   // (MetaImage has no units field; ITK's are millimetres)
    set_lps_geometry(v, lps, origin_lps);
    v.format = std::string("MetaImage, ") + (compressed ? "zlib" : "raw") + " data" + (file_is_local(h) ? "" : " in " + h.at("elementdatafile")) +
        frame_suffix(frame, frames);
    v.orientation = "TransformMatrix and Offset in LPS, turned into RAS" +
        (h.has("anatomicalorientation") ? " (AnatomicalOrientation " + h.at("anatomicalorientation") + ")" : std::string());

    // 3. The samples: the chosen frame's, converted to float a piece at a time.
    const std::string file = data_file(path, h);
    std::uint64_t offset = file == path ? h.data_offset : 0;
    bool at_end = false;   // HeaderSize -1: the samples are the data file's last bytes
    if (file != path && h.has("headersize")) {
        const double hs = numbers(path, h, "headersize", 1, "HeaderSize")[0];
        if (hs >= 0 && hs == std::floor(hs))
            offset = std::uint64_t(hs);
        else if (hs == -1 && !compressed)
            at_end = true;
        else
            throw InputError(path, "MetaImage HeaderSize " + h.at("headersize") + ": not a byte count (or -1 for raw data at the file's end)");
    }
    const std::uint64_t voxels = v.size(), frame_bytes = voxels * type_size(type);
    // (The frames' bytes counted without wrapping: DimSize's fourth entry is the file's word.)
    if (frames > (std::numeric_limits<std::uint64_t>::max() >> 1) / frame_bytes)
        throw InputError(path, "MetaImage DimSize " + h.at("dimsize") + ": more frames than any file holds");
    std::error_code ec;
    const std::uint64_t file_size = std::filesystem::file_size(file, ec);
    if (ec) throw InputError(path, "cannot read " + file + ": " + ec.message());
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(path, "cannot open " + file);
    const bool host_big = std::endian::native == std::endian::big;
    std::uint64_t got = 0;
    if (compressed) {
        if (offset > file_size) throw InputError(path, "truncated: the MetaImage header runs to the file's end");
        std::uint64_t most = file_size - offset;
        if (h.has("compresseddatasize")) {
            const double c = numbers(path, h, "compresseddatasize", 1, "CompressedDataSize")[0];
            if (c < 1 || c != std::floor(c)) throw InputError(path, "MetaImage CompressedDataSize " + h.at("compresseddatasize") + ": not a byte count");
            if (c > double(most))
                throw InputError(path,
                                 "truncated: MetaImage CompressedDataSize " + h.at("compresseddatasize") + ", " + std::to_string(most) + " bytes of data");
            most = std::uint64_t(c);
        }
        in.seekg(std::streamoff(offset));
        Inflater z(path, in, most);
        std::vector<unsigned char> skip(1 << 20);
        for (std::uint64_t left = frame * frame_bytes; left > 0;) {   // the frames before the one chosen
            const std::size_t n = z.read(skip.data(), std::size_t(std::min<std::uint64_t>(left, skip.size())));
            if (n == 0) throw InputError(path, "truncated: MetaImage compressed data ends before frame " + std::to_string(frame));
            left -= n;
        }
        got = read_samples(v, type, msb != host_big, 1.0, 0.0, [&](unsigned char* to, std::size_t bytes) { return z.read(to, bytes); });
    } else {
        const std::uint64_t need = frames * frame_bytes;
        if (at_end) offset = file_size >= need ? file_size - need : 0;
        if (offset + need > file_size)
            throw InputError(path,
                             "truncated: " + std::to_string(file_size - std::min(offset, file_size)) + " bytes of samples, " + std::to_string(need) +
                                 " needed (" + std::to_string(frames * voxels) + " " + voxel_type_name(type) + ")");
        in.seekg(std::streamoff(offset + frame * frame_bytes));
        got = read_samples(v, type, msb != host_big, 1.0, 0.0, [&](unsigned char* to, std::size_t bytes) {
            in.read(reinterpret_cast<char*>(to), std::streamsize(bytes));
            return std::size_t(in.gcount());
        });
    }
    if (got < frame_bytes)
        throw InputError(path, "truncated: MetaImage data ends after " + std::to_string(got) + " of " + std::to_string(frame_bytes) + " bytes");
    return v;
}

}   // namespace homotex::detail

namespace homotex {

void write_metaimage(const std::string& path, const Volume& v, bool compressed)
{
    if (v.data.size() != v.size() || v.size() == 0) throw InputError(path, "refusing to write an empty volume");
    // The samples as stored: float32, little-endian (this machine's order, said in the header).
    std::vector<unsigned char> data(v.data.size() * sizeof(float));
    std::memcpy(data.data(), v.data.data(), data.size());
    if (compressed) {
        uLongf n = compressBound(uLong(data.size()));
        std::vector<unsigned char> z(n);
        if (compress2(z.data(), &n, data.data(), uLong(data.size()), 6) != Z_OK) throw InputError(path, "cannot compress the samples");
        z.resize(n);
        data.swap(z);
    }
    Mat3 lps;
    Vec3 origin;
    detail::lps_geometry(v, lps, origin);   // (no "-0" in the header)
    std::ostringstream h;
    h.precision(17);
    h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = " << (std::endian::native == std::endian::big ? "True" : "False")
      << "\nCompressedData = " << (compressed ? "True" : "False") << "\n";
    if (compressed) h << "CompressedDataSize = " << data.size() << "\n";
    h << "TransformMatrix =";
    for (int a = 0; a < 3; ++a)
        for (int r = 0; r < 3; ++r) h << " " << lps(r, a);
    h << "\nOffset = " << origin.x() << " " << origin.y() << " " << origin.z() << "\nCenterOfRotation = 0 0 0\nElementSpacing = " << v.spacing.x() << " "
      << v.spacing.y() << " " << v.spacing.z() << "\nDimSize = " << v.nx << " " << v.ny << " " << v.nz
      << "\nElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        const std::string text = h.str();
        out.write(text.data(), std::streamsize(text.size()));
        out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
        if (!out) throw InputError(path, "cannot write");
    });
}

}   // namespace homotex
