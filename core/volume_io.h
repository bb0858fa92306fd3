// Reading and writing volumes: NIfTI-1/2 (.nii, .nii.gz, .hdr/.img) through nifticlib, NRRD
// (.nrrd, .nhdr; raw and gzip encodings) through teem, MetaImage (.mha, .mhd; raw and zlib data;
// core/metaimage_io.cpp), DICOM (a folder of slices, one slice standing for its series, or a
// multi-frame file) through GDCM (core/dicom_module.h), OpenVDB (.vdb: one float or double grid,
// densified; core/vdb_module.h), and headerless raw files.
//
// Every reader either returns a complete, valid Volume or throws InputError with one line
// "PATH: problem". Valid means: 3-D, every spacing finite and > 0, at most max_voxels samples, and
// every sample finite (NaN/Inf voxels are reported, never used). Values are converted to float
// after applying the file's scaling (NIfTI scl_slope/scl_inter).
#pragma once

#include "core/volume.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace homotex {

enum class VoxelType { u8, i8, u16, i16, u32, i32, u64, i64, f32, f64 };

// Layout of a headerless raw file: samples x-fastest, header_bytes skipped at the start.
struct RawLayout {
    int dims[3] = {0, 0, 0};
    Vec3 spacing = Vec3::Ones();   // world units per sample
    VoxelType type = VoxelType::u8;
    bool big_endian = false;
    std::uint64_t header_bytes = 0;
};

struct ReadOptions {
    std::uint64_t max_voxels = std::uint64_t(1) << 30;   // refuse larger grids (4 GiB as float)
    const RawLayout* raw = nullptr;   // set: read the file as raw, whatever its name
    // A 4-D file's frame (0-based), read as the volume: NIfTI's dim[4], an NRRD's one non-spatial
    // axis. A 4-D file of more than one frame without it is refused, naming how many it has; a
    // 3-D file has the one frame 0.
    std::optional<std::uint64_t> frame;
    // DICOM: the Series Instance UID to read from a folder of several series (empty: the folder's
    // only series; several without it are refused, listed).
    std::string series;
    // OpenVDB: the grid to read by name (empty: the file's only float or double grid).
    std::string grid;
};

Volume read_volume(const std::string& path, const ReadOptions& opt = {});

// Parses "u8", "uint8", "int16", "float32", "f64", ... Throws InputError naming `what` on failure.
VoxelType parse_voxel_type(const std::string& s, const std::string& what = "--raw-type");
const char* voxel_type_name(VoxelType t);

// Writes float32 NIfTI-1 (.nii or .nii.gz by the name), origin as qform and sform, units from
// v.units. Written to a temporary name beside `path` and renamed when complete.
void write_nifti(const std::string& path, const Volume& v);

// Writes a float32 MetaImage (.mha: header and samples in one file), raw or zlib-compressed, with
// TransformMatrix and Offset in LPS as ITK writes them. Same atomic-rename rule.
void write_metaimage(const std::string& path, const Volume& v, bool compressed);

// How write_dicom writes: a folder of one file a slice (IM00001.dcm ...), CT or MR Image Storage,
// or one Enhanced CT or MR multi-frame file; the pixels raw (Explicit VR Little Endian) or
// losslessly compressed ("rle", "jpeg-lossless", "jpeg-ls", "jpeg2000"). An empty series UID is
// made from the volume's content (the same volume, the same files).
struct DicomWriteOptions {
    bool multiframe = false;
    std::string transfer_syntax = "raw";
    std::string series_uid, modality = "CT", description = "homotex";
};

// Writes `v` as DICOM, int16 samples: whole numbers in int16's range as they are (Rescale Slope 1,
// Intercept 0), other values spread over the 65536 steps with a rescale (rounded to a step). The
// geometry in DICOM's LPS. `path` is the folder (which must not exist) or, multi-frame, the file.
// Same atomic-rename rule (the folder appears complete or not at all).
void write_dicom(const std::string& path, const Volume& v, const DicomWriteOptions& o = {});

// Writes a float NRRD (.nrrd), raw or gzip encoded, with space origin and directions. Used by tests
// and by users converting data; same atomic-rename rule.
void write_nrrd(const std::string& path, const Volume& v, bool gzip);

namespace detail {
// The signs that turn LPS coordinates (DICOM's, ITK's, 3D Slicer's: NRRD's left-posterior-superior
// space, MetaImage's physical space) into RAS, the project's scanner frame, and back.
inline const Vec3 lps_to_ras{-1, -1, 1};
// Checks shared by all readers: dims, spacing, voxel limit, and the memory the volume needs as
// float (core/memory.h), before data is read.
void check_header(const std::string& path, const std::int64_t dims[3], const Vec3& spacing, const ReadOptions& opt);
// The frame to read of a file with `frames` frames (opt.frame, or 0 for a file of one); refuses
// a missing or out-of-range --frame, naming how many frames there are.
std::uint64_t chosen_frame(const std::string& path, std::uint64_t frames, const ReadOptions& opt);
// ", frame F of N" for one frame of a 4-D file (the format's last words), else empty.
std::string frame_suffix(std::uint64_t frame, std::uint64_t frames);
// For a reader handed its grid by a module: checks the header (check_header) and the frame (a
// 3-D volume's only one), then sets v's dims and spacing and allocates its samples (huge pages).
void begin_volume(Volume& v, const std::string& path, const std::int64_t dims[3], const Vec3& spacing, const ReadOptions& opt);
// The volume's axes and origin from a grid's axes (columns, any length) and origin in LPS, and
// back: v's axes (unit columns) and its first sample's position in LPS, with no -0 entries.
void set_lps_geometry(Volume& v, const Mat3& lps_axes, const Vec3& origin_lps);
void lps_geometry(const Volume& v, Mat3& lps_axes, Vec3& origin_lps);
// A DICOM file by its name (.dcm, .dicom, .ima) or its Part 10 preamble ("DICM" at byte 128).
bool is_dicom_file(const std::string& path);
// Throws if any sample is NaN or Inf, naming the count and the first voxel.
void check_finite(const std::string& path, const Volume& v);
Volume read_nifti(const std::string& path, const ReadOptions& opt);
Volume read_nrrd(const std::string& path, const ReadOptions& opt);
Volume read_metaimage(const std::string& path, const ReadOptions& opt);
// `path`: a folder, a slice or a multi-frame file.
Volume read_dicom(const std::string& path, const ReadOptions& opt);
// A level set's values negated (inside positive), its format saying so.
Volume read_vdb(const std::string& path, const ReadOptions& opt);
Volume read_raw(const std::string& path, const RawLayout& layout, const ReadOptions& opt);
// Converts n samples of type t (native byte order) to float with y = slope * x + inter.
void convert_samples(const void* src, VoxelType t, std::size_t n, double slope, double inter, float* dst);
std::size_t type_size(VoxelType t);
// The file's samples into v.data (sized here: v.size() floats, in huge pages), read by `read`
// (read(buffer, bytes) returns how many bytes it put there: fewer only at the data's end; it
// throws on an error) a few MB at a time, each piece byte-swapped when `swap` and converted with
// y = slope * x + inter: the file's bytes are never held whole. Returns the bytes read, fewer
// than v.size() * type_size(t) when the data ends early.
std::uint64_t read_samples(Volume& v, VoxelType t, bool swap, double slope, double inter, const std::function<std::size_t(unsigned char*, std::size_t)>& read);
}   // namespace detail

}   // namespace homotex
