// NRRD (.nrrd, .nhdr with detached data; raw and gzip encodings) through teem's nrrd library.
#include "core/error.h"
#include "core/file_util.h"
#include "core/memory.h"
#include "core/volume_io.h"

#include <teem/nrrd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>
#include <memory>

namespace homotex::detail {

namespace {
struct NrrdDeleter {
    void operator()(Nrrd* p) const { nrrdNuke(p); }
};
struct NrrdNixer {   // frees the struct, not the data it wraps
    void operator()(Nrrd* p) const { nrrdNix(p); }
};
struct NioDeleter {
    void operator()(NrrdIoState* p) const { nrrdIoStateNix(p); }
};

// teem's error text is a stack of lines "[nrrd] function: message"; the deepest one says what
// is wrong with the file.
std::string teem_error()
{
    char* err = biffGetDone(NRRD);
    std::string s = err ? err : "";
    std::free(err);
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    std::size_t nl = s.rfind('\n');
    std::string last = nl == std::string::npos ? s : s.substr(nl + 1);
    std::size_t colon = last.find(": ");
    if (last.rfind("[nrrd]", 0) == 0 && colon != std::string::npos) last = last.substr(colon + 2);
    return last.empty() ? "unreadable NRRD file" : last;
}

bool voxel_type_of(int t, VoxelType& out)
{
    switch (t) {
    case nrrdTypeChar: out = VoxelType::i8; return true;
    case nrrdTypeUChar: out = VoxelType::u8; return true;
    case nrrdTypeShort: out = VoxelType::i16; return true;
    case nrrdTypeUShort: out = VoxelType::u16; return true;
    case nrrdTypeInt: out = VoxelType::i32; return true;
    case nrrdTypeUInt: out = VoxelType::u32; return true;
    case nrrdTypeLLong: out = VoxelType::i64; return true;
    case nrrdTypeULLong: out = VoxelType::u64; return true;
    case nrrdTypeFloat: out = VoxelType::f32; return true;
    case nrrdTypeDouble: out = VoxelType::f64; return true;
    default: return false;
    }
}

// The signs that turn coordinates in a 3-D NRRD space into RAS.
Vec3 space_to_ras(int space)
{
    switch (space) {
    case nrrdSpaceLeftPosteriorSuperior:
    case nrrdSpaceScannerXYZ: return lps_to_ras;
    case nrrdSpaceLeftAnteriorSuperior:
    case nrrdSpace3DLeftHanded: return Vec3(-1, 1, 1);
    default: return Vec3(1, 1, 1);   // RAS, 3-D right-handed, or no named space
    }
}

// Colour kinds: an axis of them is a colour's channels, not frames.
bool is_colour(int kind) { return kind == nrrdKindRGBColor || kind == nrrdKindRGBAColor || kind == nrrdKindHSVColor || kind == nrrdKindXYZColor; }

// The refusal of axis `a`, of a kind that cannot be one of the grid's (RGB-color, a 3-vector, ...).
InputError not_spatial(const std::string& path, int a, int kind)
{
    return InputError(
        path, "axis " + std::to_string(a) + " is of kind " + airEnumStr(nrrdKind, kind) + ", not a spatial axis; homotex reads single 3-D scalar volumes");
}

// The axis of a 4-D NRRD that is not spatial: a length-1 axis 0, else the one axis whose kind is
// not a domain kind (time, list, vector ...), else the one axis without a space direction where
// the others have one. Refuses a colour axis and a file where no single axis is told apart.
int frame_axis_of(const std::string& path, const Nrrd* n)
{
    if (n->axis[0].size == 1) return 0;
    std::vector<int> by_kind, by_direction;
    for (int a = 0; a < 4; ++a) {
        const int kind = n->axis[a].kind;
        if (is_colour(kind)) throw not_spatial(path, a, kind);
        if (kind == nrrdKindTime || (kind != nrrdKindUnknown && !nrrdKindIsDomain(kind))) by_kind.push_back(a);   // (teem counts time as a domain kind)
        if (n->spaceDim > 0 && !std::isfinite(n->axis[a].spaceDirection[0])) by_direction.push_back(a);
    }
    if (by_kind.size() == 1) return by_kind[0];
    if (by_kind.empty() && by_direction.size() == 1) return by_direction[0];
    throw InputError(
        path,
        "has 4 axes and no one of them is told apart as the frames' (a kind such as time or list, or no space direction); homotex reads 3-D scalar volumes and one frame of a 4-D one");
}

// The three spatial axes, the spacing and directions of each, the origin.
struct NrrdGeometry {
    unsigned spatial[3] = {0, 1, 2};   // the file's axes that are the grid's x, y, z
    int frame_axis = -1;   // a 4-D file's other axis (a length-1 axis 0, time, a list ...)
    std::uint64_t frames = 1;
    std::int64_t dims[3] = {0, 0, 0};
    Vec3 spacing = Vec3::Ones();
    Mat3 axes = Mat3::Identity();
    Vec3 scanner_origin = Vec3::Zero();
    std::string units = "unknown";
    std::string orientation;   // Volume::orientation
};

// spacings_given: the header has a "spacings" field (where "nan" means the axis has none).
NrrdGeometry geometry(const std::string& path, const Nrrd* n, bool spacings_given)
{
    NrrdGeometry g;
    if (n->dim == 4) {
        g.frame_axis = frame_axis_of(path, n);
        for (unsigned a = 0, s = 0; a < 4; ++a)
            if (int(a) != g.frame_axis) g.spatial[s++] = a;
        g.frames = n->axis[g.frame_axis].size;
    } else if (n->dim != 3) {
        throw InputError(path, "has " + std::to_string(n->dim) + " axes; homotex reads 3-D scalar volumes and one frame of a 4-D one");
    }
    const unsigned sdim = n->spaceDim;
    if (sdim != 0 && sdim != 3) throw InputError(path, "space dimension " + std::to_string(sdim) + " (expected 3)");
    for (unsigned a = 0; a < 3; ++a) {
        const NrrdAxisInfo& ax = n->axis[g.spatial[a]];
        g.dims[a] = std::int64_t(ax.size);
        if (ax.kind != nrrdKindUnknown && !nrrdKindIsDomain(ax.kind)) throw not_spatial(path, int(g.spatial[a]), ax.kind);
        if (spacings_given && std::isnan(ax.spacing) && n->spaceDim == 0)
            throw InputError(path, "spacings: axis " + std::to_string(g.spatial[a]) + " has none (nan); give every spatial axis its spacing");
        double sp = 1.0;
        double vec[NRRD_SPACE_DIM_MAX];
        const int status = nrrdSpacingCalculate(n, g.spatial[a], &sp, vec);
        if (status == nrrdSpacingStatusDirection) {
            g.axes.col(a) = Vec3(vec[0], vec[1], vec[2]);
        } else if (status == nrrdSpacingStatusScalarNoSpace) {
            // spacing as given (may be invalid: checked with the others)
        } else if (status == nrrdSpacingStatusNone) {
            sp = 1.0;   // no spacing in the file: unit samples
        } else {
            sp = ax.spacing;
        }
        // A negative "spacings" entry is reported as such, not folded into a flip.
        if (status == nrrdSpacingStatusScalarNoSpace || status == nrrdSpacingStatusScalarWithSpace) sp = ax.spacing;
        g.spacing[a] = sp;
    }
    if (sdim == 3) {
        for (int r = 0; r < 3; ++r) g.scanner_origin[r] = std::isfinite(n->spaceOrigin[r]) ? n->spaceOrigin[r] : 0.0;
        if (n->spaceUnits[0] && *n->spaceUnits[0]) g.units = n->spaceUnits[0];
        // The directions and the origin turned from the file's space into RAS, the project's
        // scanner frame (NIfTI's): LPS (DICOM's, 3D Slicer's and ITK's) and scanner-xyz (the same
        // as LPS for a patient lying as usual) flip x and y, LAS flips x; a 3-D right-handed space
        // is taken as it is, a left-handed one mirrored in x (docs/mapping.md, "Conventions in one place").
        const Vec3 flip = space_to_ras(n->space);
        g.axes = flip.asDiagonal() * g.axes;
        g.scanner_origin = flip.cwiseProduct(g.scanner_origin);
        g.orientation = n->space == nrrdSpaceUnknown
            ? "space directions in no named space, taken as RAS"
            : std::string("space ") + airEnumStr(nrrdSpace, n->space) + (flip == Vec3(1, 1, 1) ? "" : ", turned into RAS");
    } else {
        g.orientation = "none: spacings and axis mins alone";
        for (unsigned a = 0; a < 3; ++a) {
            const NrrdAxisInfo& ax = n->axis[g.spatial[a]];
            if (std::isfinite(ax.min)) g.scanner_origin[a] = ax.min;
            if (ax.units && *ax.units) g.units = ax.units;
        }
    }
    if (g.units == "millimeter" || g.units == "millimeters") g.units = "mm";
    if (g.units == "meter" || g.units == "meters") g.units = "m";
    if (g.units == "micron" || g.units == "microns" || g.units == "micrometer") g.units = "um";
    return g;
}
}   // namespace

Volume read_nrrd(const std::string& path, const ReadOptions& opt)
{
    // Header only, so the checks run before any data is read.
    std::unique_ptr<Nrrd, NrrdDeleter> hdr(nrrdNew());
    std::unique_ptr<NrrdIoState, NioDeleter> nio(nrrdIoStateNew());
    nrrdIoStateSet(nio.get(), nrrdIoStateSkipData, AIR_TRUE);
    int failed = 0;
    {
        QuietStderr quiet;   // teem prints warnings itself ("finished reading raw data, but file not at EOF")
        failed = nrrdLoad(hdr.get(), path.c_str(), nio.get());
    }
    if (failed) throw InputError(path, "NRRD header: " + teem_error());
    VoxelType type;
    if (!voxel_type_of(hdr->type, type))
        throw InputError(path, std::string("unsupported NRRD type ") + airEnumStr(nrrdType, hdr->type) + "; homotex reads scalar integer and float volumes");
    NrrdGeometry g = geometry(path, hdr.get(), nio->seen[nrrdField_spacings] != 0);
    check_header(path, g.dims, g.spacing, opt);
    if (std::abs(g.axes.determinant()) < 1e-6) throw InputError(path, "space directions are not independent");
    const std::uint64_t frame = chosen_frame(path, g.frames, opt);
    const std::uint64_t voxels = std::uint64_t(g.dims[0]) * std::uint64_t(g.dims[1]) * std::uint64_t(g.dims[2]);
    // teem reads the whole file's samples as stored (every frame) before they are converted.
    check_memory(path, g.frames * voxels * type_size(type) + voxels * sizeof(float),
                 g.frames > 1 ? "the file's " + std::to_string(g.frames) + " frames as stored and one as float" : "the volume as stored and as float");

    std::unique_ptr<Nrrd, NrrdDeleter> n(nrrdNew());
    {
        QuietStderr quiet;
        failed = nrrdLoad(n.get(), path.c_str(), nullptr);
    }
    if (failed) {
        const std::string e = teem_error();
        const bool short_read = e.find("got only") != std::string::npos || e.find("hit EOF") != std::string::npos;
        throw InputError(path, std::string(short_read ? "truncated: " : "") + "NRRD data: " + e);
    }

    Volume v;
    v.nx = int(g.dims[0]), v.ny = int(g.dims[1]), v.nz = int(g.dims[2]);
    v.spacing = g.spacing;
    v.axes = g.axes;
    v.origin = g.axes.inverse() * g.scanner_origin;
    v.units = g.units;
    v.format = std::string("NRRD, ") + nio->encoding->name + " encoding" + frame_suffix(frame, g.frames);
    v.orientation = g.orientation;
    // The frame's samples: a block of them when the frames' axis is the slowest, else gathered
    // at the axis's stride.
    const std::size_t ts = type_size(type);
    std::uint64_t stride = 1;
    for (int a = 0; a < g.frame_axis; ++a) stride *= n->axis[a].size;
    const auto* bytes = static_cast<const unsigned char*>(n->data);
    v.data.resize(v.size());
    if (g.frame_axis < 0 || g.frame_axis == 3 || g.frames == 1) {
        convert_samples(bytes + frame * voxels * ts, type, v.size(), 1.0, 0.0, v.data.data());
        return v;
    }
    // Sample s of the frame (s counted along the spatial axes) sits at its index below the frames'
    // axis, plus the frame, plus the rest above it.
    std::vector<unsigned char> gathered(voxels * ts);
    for (std::uint64_t i = 0; i < voxels; ++i) {
        const std::uint64_t below = i % stride, above = i / stride;
        std::memcpy(&gathered[i * ts], bytes + ((above * g.frames + frame) * stride + below) * ts, ts);
    }
    convert_samples(gathered.data(), type, v.size(), 1.0, 0.0, v.data.data());
    return v;
}

}   // namespace homotex::detail

namespace homotex {

void write_nrrd(const std::string& path, const Volume& v, bool gzip)
{
    if (!ends_with_ci(path, ".nrrd")) throw InputError(path, "NRRD output must end in .nrrd");
    write_atomically(path, [&](const std::string& tmp) {
        std::unique_ptr<Nrrd, detail::NrrdNixer> n(nrrdNew());
        if (nrrdWrap_va(n.get(), const_cast<float*>(v.data.data()), nrrdTypeFloat, 3, size_t(v.nx), size_t(v.ny), size_t(v.nz)))
            throw InputError(path, "NRRD: " + detail::teem_error());
        nrrdSpaceSet(n.get(), nrrdSpaceRightAnteriorSuperior);   // named, so that readers that assume LPS (ITK, 3D Slicer) do not
        const Vec3 o = v.axes * v.origin;
        const double origin[3] = {o.x(), o.y(), o.z()};
        nrrdSpaceOriginSet(n.get(), origin);
        for (int a = 0; a < 3; ++a) {
            const Vec3 d = v.axes.col(a) * v.spacing[a];
            for (int r = 0; r < 3; ++r) n->axis[a].spaceDirection[r] = d[r];
            n->axis[a].kind = nrrdKindSpace;
        }
        for (int a = 0; a < 3; ++a) n->spaceUnits[a] = airStrdup(v.units.c_str());
        std::unique_ptr<NrrdIoState, detail::NioDeleter> nio(nrrdIoStateNew());
        nio->encoding = gzip ? nrrdEncodingGzip : nrrdEncodingRaw;
        const int rc = nrrdSave(tmp.c_str(), n.get(), nio.get());
        if (rc) throw InputError(path, "NRRD: " + detail::teem_error());
    });
}

}   // namespace homotex
