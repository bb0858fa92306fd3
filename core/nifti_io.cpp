// NIfTI-1 and NIfTI-2 through nifticlib (libnifti2 reads both).
#include "core/error.h"
#include "core/file_util.h"
#include "core/volume_io.h"

#include <nifti2_io.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <vector>

namespace homotex::detail {

struct NimDeleter {
    void operator()(nifti_image* p) const { nifti_image_free(p); }
};
using NimPtr = std::unique_ptr<nifti_image, NimDeleter>;

static bool voxel_type_of(int dt, VoxelType& t)
{
    switch (dt) {
    case DT_UINT8: t = VoxelType::u8; return true;
    case DT_INT8: t = VoxelType::i8; return true;
    case DT_UINT16: t = VoxelType::u16; return true;
    case DT_INT16: t = VoxelType::i16; return true;
    case DT_UINT32: t = VoxelType::u32; return true;
    case DT_INT32: t = VoxelType::i32; return true;
    case DT_UINT64: t = VoxelType::u64; return true;
    case DT_INT64: t = VoxelType::i64; return true;
    case DT_FLOAT32: t = VoxelType::f32; return true;
    case DT_FLOAT64: t = VoxelType::f64; return true;
    default: return false;
    }
}

// A qform or sform code's meaning, as NIfTI names it.
static const char* xform_name(int code)
{
    switch (code) {
    case NIFTI_XFORM_SCANNER_ANAT: return "scanner";
    case NIFTI_XFORM_ALIGNED_ANAT: return "aligned";
    case NIFTI_XFORM_TALAIRACH: return "Talairach";
    case NIFTI_XFORM_MNI_152: return "MNI 152";
    case NIFTI_XFORM_TEMPLATE_OTHER: return "template";
    default: return "unknown code";
    }
}

static const char* units_name(int code)
{
    switch (code) {
    case NIFTI_UNITS_METER: return "m";
    case NIFTI_UNITS_MM: return "mm";
    case NIFTI_UNITS_MICRON: return "um";
    default: return "unknown";
    }
}

static int units_code(const std::string& u)
{
    if (u == "m") return NIFTI_UNITS_METER;
    if (u == "mm") return NIFTI_UNITS_MM;
    if (u == "um") return NIFTI_UNITS_MICRON;
    return NIFTI_UNITS_UNKNOWN;
}

// What nifticlib changes on reading, exactly as the file's header has it (nifti_read_header swaps
// to native order): pixdim[1..3] (a zero spacing becomes 1) and vox_offset (an invalid one becomes
// 348); and whether the voxels are in the same file (magic "n+1" / "n+2") or a separate .img.
struct StoredHeader {
    Vec3 pixdim;
    double vox_offset = 0;
    bool single_file = true;
};
static StoredHeader stored_header(const std::string& path)
{
    int version = 0;
    void* h = nullptr;
    {
        QuietStderr quiet;   // nifticlib prints "** ERROR ..." itself
        h = nifti_read_header(path.c_str(), &version, 0);
    }
    if (!h) throw InputError(path, "not a readable NIfTI file (bad or truncated header)");
    StoredHeader s;
    if (version == 2) {
        const auto* n2 = static_cast<const nifti_2_header*>(h);
        s.pixdim = Vec3(n2->pixdim[1], n2->pixdim[2], n2->pixdim[3]);
        s.vox_offset = double(n2->vox_offset);
        s.single_file = n2->magic[1] == '+';
    } else {
        const auto* n1 = static_cast<const nifti_1_header*>(h);
        s.pixdim = Vec3(n1->pixdim[1], n1->pixdim[2], n1->pixdim[3]);
        s.vox_offset = double(n1->vox_offset);
        s.single_file = n1->magic[1] == '+';
    }
    std::free(h);
    return s;
}

// The voxels of a NIfTI file into v (read_samples: a few MB at a time, never the file's bytes
// whole), read here, not by nifti_image_load (nifticlib silently replaces NaN and Inf floats by 0;
// homotex reports them, check_finite). Compressed files go through zlib itself, whose errors
// znzread would hide (it returns (size_t)-1, which a count compares as huge), and are read to
// their end so that zlib checks the stream's CRC and length. frame: a 4-D file's, whose voxels
// follow frame * v.size() voxels.
static void read_voxels(const std::string& path, const nifti_image& nim, std::uint64_t frame, VoxelType type, double slope, double inter, Volume& v)
{
    const std::uint64_t voxels = v.size(), bytes = voxels * std::uint64_t(nim.nbyper);
    const std::uint64_t offset = std::uint64_t(nim.iname_offset) + frame * bytes;   // (the frame's: frames follow each other)
    const bool swap = nim.nbyper > 1 && nim.byteorder != nifti_short_order();
    auto truncated = [&](std::uint64_t got) {
        return InputError(path,
                          "truncated: voxel data has " + std::to_string(got) + " of " + std::to_string(bytes) + " bytes (" + std::to_string(voxels) +
                              " voxels of " + std::to_string(nim.nbyper) + " bytes" + (frame > 0 ? ", frame " + std::to_string(frame) : "") + ")");
    };
    if (!nifti_is_gzfile(nim.iname)) {
        std::unique_ptr<std::FILE, int (*)(std::FILE*)> fp(std::fopen(nim.iname, "rb"), std::fclose);
        if (!fp) throw InputError(path, std::string("cannot open voxel data ") + nim.iname);
        std::uint64_t got = 0;
        if (::fseeko(fp.get(), off_t(offset), SEEK_SET) == 0)
            got = read_samples(v, type, swap, slope, inter, [&](unsigned char* to, std::size_t n) { return std::fread(to, 1, n, fp.get()); });
        if (got < bytes) throw truncated(got);
        return;
    }
    std::unique_ptr<gzFile_s, int (*)(gzFile)> gz(gzopen(nim.iname, "rb"), gzclose);
    if (!gz) throw InputError(path, std::string("cannot open voxel data ") + nim.iname);
    auto zlib_error = [&](std::uint64_t got) {
        int code = 0;
        const char* msg = gzerror(gz.get(), &code);
        if (code == Z_BUF_ERROR) return truncated(got);   // the compressed stream ends early
        std::string what = msg && *msg ? msg : "zlib error";
        if (const std::string prefix = std::string(nim.iname) + ": "; what.rfind(prefix, 0) == 0) what.erase(0, prefix.size());   // (zlib names the file)
        return InputError(
            path, "corrupt compressed data: " + what + (got > 0 ? " after " + std::to_string(got) + " of " + std::to_string(bytes) + " voxel bytes" : ""));
    };
    if (gzseek(gz.get(), z_off_t(offset), SEEK_SET) != z_off_t(offset)) {
        int code = 0;
        gzerror(gz.get(), &code);
        if (code == Z_OK || code == Z_BUF_ERROR) throw truncated(0);   // the stream ends before the frame
        throw zlib_error(0);
    }
    std::uint64_t got = 0;
    const std::uint64_t read = read_samples(v, type, swap, slope, inter, [&](unsigned char* to, std::size_t n) {
        std::size_t put = 0;
        while (put < n) {
            const int r = gzread(gz.get(), to + put, unsigned(n - put));
            if (r < 0) throw zlib_error(got + put);
            if (r == 0) break;
            put += std::size_t(r);
        }
        got += put;
        return put;
    });
    if (read < bytes) throw truncated(read);
    // The rest of the stream (the frames after this one, or one byte past the end), so that zlib
    // checks the stream's CRC and length.
    std::vector<unsigned char> rest(std::size_t(1) << 20);
    for (int r = 1; r > 0;)
        if ((r = gzread(gz.get(), rest.data(), unsigned(rest.size()))) < 0) throw zlib_error(got);
}

Volume read_nifti(const std::string& path, const ReadOptions& opt)
{
    nifti_set_debug_level(0);
    // Header first: every check that needs no data runs before any data is read.
    NimPtr nim;
    {
        QuietStderr quiet;   // nifticlib prints "** ERROR ..." itself, before homotex's line
        nim.reset(nifti_image_read(path.c_str(), 0));
    }
    if (!nim) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(path, ec);
        const bool gz = nifti_is_gzfile(path.c_str());
        if (!ec && size < 348 && !gz) throw InputError(path, "truncated: " + std::to_string(size) + " bytes, shorter than a NIfTI header (348)");
        throw InputError(path,
                         gz ? "not a readable NIfTI file (bad or truncated header, or corrupt compressed data)"
                            : "not a readable NIfTI file (bad or truncated header)");
    }
    VoxelType type;
    if (!voxel_type_of(nim->datatype, type))
        throw InputError(path,
                         std::string("unsupported datatype ") + nifti_datatype_string(nim->datatype) + " (code " + std::to_string(nim->datatype) +
                             "); homotex reads scalar integer and float volumes");
    for (int d = 5; d <= 7; ++d)
        if (nim->dim[0] >= d && nim->dim[d] > 1)
            throw InputError(path,
                             "has " + std::to_string(nim->dim[0]) + " dimensions (dim[" + std::to_string(d) + "] = " + std::to_string(nim->dim[d]) +
                                 "); homotex reads 3-D volumes and one frame of a 4-D one");
    const std::uint64_t frames = nim->dim[0] >= 4 && nim->dim[4] > 1 ? std::uint64_t(nim->dim[4]) : 1;
    const std::uint64_t frame = chosen_frame(path, frames, opt);
    const std::int64_t dims[3] = {nim->nx, nim->ny, nim->nz};
    // pixdim and vox_offset are checked as stored in the file: nifticlib replaces a zero spacing
    // by 1 and an invalid offset by 348 on reading (which would shift every voxel).
    const StoredHeader stored = stored_header(path);
    const Vec3 pixdim = stored.pixdim;
    check_header(path, dims, pixdim, opt);
    const double min_offset = stored.single_file ? (nim->nifti_type == NIFTI_FTYPE_NIFTI2_1 ? 544 : 352) : 0;
    if (!std::isfinite(stored.vox_offset) || stored.vox_offset < min_offset || stored.vox_offset > 9.0e18) {
        std::ostringstream m;
        m << "invalid vox_offset " << stored.vox_offset << " (the voxels' place in the file; at least " << min_offset << " in a single-file NIfTI)";
        throw InputError(path, m.str());
    }

    // Orientation: sform if present, else qform, else pixdim alone. The matrix's columns are the
    // i, j, k steps in scanner space; their lengths are the spacing, their directions `axes`.
    Volume v;
    v.nx = int(dims[0]), v.ny = int(dims[1]), v.nz = int(dims[2]);
    v.units = units_name(nim->xyz_units);
    const nifti_dmat44* m = nim->sform_code > 0 ? &nim->sto_xyz : nim->qform_code > 0 ? &nim->qto_xyz : nullptr;
    v.format = std::string(nim->nifti_type == NIFTI_FTYPE_NIFTI2_1 || nim->nifti_type == NIFTI_FTYPE_NIFTI2_2 ? "NIfTI-2" : "NIfTI-1") +
        (nifti_is_gzfile(nim->iname) ? ", gzip" : "") + frame_suffix(frame, frames);
    v.orientation = m ? std::string(nim->sform_code > 0 ? "sform (" : "qform (") + xform_name(nim->sform_code > 0 ? nim->sform_code : nim->qform_code) + ")"
                      : "none: pixdim alone";
    if (m) {
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                if (!std::isfinite(m->m[r][c]))
                    throw InputError(path,
                                     std::string("the ") + (nim->sform_code > 0 ? "sform" : "qform") + " orientation has a NaN or Inf entry (row " +
                                         std::to_string(r) + ", column " + std::to_string(c) + ")");
        Mat3 M;
        Vec3 offset;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) M(r, c) = m->m[r][c];
            offset[r] = m->m[r][3];
        }
        for (int c = 0; c < 3; ++c) {
            v.spacing[c] = M.col(c).norm();
            if (!(v.spacing[c] > 0)) throw InputError(path, "degenerate orientation matrix (a zero column)");
            v.axes.col(c) = M.col(c) / v.spacing[c];
        }
        if (std::abs(v.axes.determinant()) < 1e-6) throw InputError(path, "degenerate orientation matrix (axes not independent)");
        v.origin = v.axes.inverse() * offset;   // scanner = axes * world
    } else {
        v.spacing = pixdim;
    }

    double slope = nim->scl_slope, inter = nim->scl_inter;
    if (!std::isfinite(slope) || slope == 0.0) slope = 1.0, inter = 0.0;   // NIfTI: slope 0 means unscaled
    if (!std::isfinite(inter)) inter = 0.0;
    read_voxels(path, *nim, frame, type, slope, inter, v);
    return v;
}

}   // namespace homotex::detail

namespace homotex {

using detail::NimPtr;
using detail::units_code;

void write_nifti(const std::string& path, const Volume& v)
{
    nifti_set_debug_level(0);
    if (!(ends_with_ci(path, ".nii") || ends_with_ci(path, ".nii.gz"))) throw InputError(path, "NIfTI output must end in .nii or .nii.gz");
    write_atomically(path, [&](const std::string& tmp) {
        const std::int64_t dims[8] = {3, v.nx, v.ny, v.nz, 1, 1, 1, 1};
        NimPtr nim(nifti_make_new_nim(dims, DT_FLOAT32, 0));
        if (!nim) throw InputError(path, "cannot create NIfTI image");
        nim->pixdim[1] = nim->dx = v.spacing.x();
        nim->pixdim[2] = nim->dy = v.spacing.y();
        nim->pixdim[3] = nim->dz = v.spacing.z();
        nim->xyz_units = units_code(v.units);
        nifti_dmat44 m{};
        const Vec3 offset = v.axes * v.origin;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) m.m[r][c] = v.axes(r, c) * v.spacing[c];
            m.m[r][3] = offset[r];
        }
        m.m[3][3] = 1;
        nim->sform_code = nim->qform_code = NIFTI_XFORM_SCANNER_ANAT;
        nim->sto_xyz = m;
        nim->qto_xyz = m;
        nifti_dmat44_to_quatern(m, &nim->quatern_b, &nim->quatern_c, &nim->quatern_d, &nim->qoffset_x, &nim->qoffset_y, &nim->qoffset_z, nullptr, nullptr,
                                nullptr, &nim->qfac);
        nim->data = const_cast<float*>(v.data.data());   // written, not modified
        if (nifti_set_filenames(nim.get(), tmp.c_str(), 0, 1) != 0) {
            nim->data = nullptr;
            throw InputError(path, "cannot name NIfTI output");
        }
        nifti_image_write(nim.get());
        nim->data = nullptr;
        std::error_code ec;
        if (!std::filesystem::exists(tmp, ec) || std::filesystem::file_size(tmp, ec) == 0) throw InputError(path, "cannot write NIfTI file");
    });
}

}   // namespace homotex
