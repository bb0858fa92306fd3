// The DICOM module's interface: DICOM files and folders are read (and, for the tests and for users
// converting data, written) by libhomotex_dicom.so through GDCM, loaded by core/dicom.cpp with
// core/module.h the first time DICOM is read or written. Linked into homotex, GDCM's libraries and
// dictionary cost every command 32 ms of start-up (docs/measurements.md, 2026-12-22, session 21).
//
// The module knows DICOM and nothing of homotex's volumes: it finds the series, orders its slices
// and decodes their pixels; core/dicom.cpp checks the size, allocates the volume and converts the
// samples, through the callbacks of DicomSink.
#pragma once

#include "core/volume_io.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace homotex {

// A series' geometry in DICOM's patient frame (LPS, millimetres): sample (i, j, k) sits at
// origin + i * spacing[0] * axis(0) + j * spacing[1] * axis(1) + k * spacing[2] * axis(2), the
// axes unit columns of `axes` (column-major: axes[3 * a + r] is axis a's row r).
struct DicomGeometry {
    std::int64_t dims[3] = {0, 0, 0};
    double spacing[3] = {1, 1, 1};
    double axes[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    double origin[3] = {0, 0, 0};
    // For info and the report: "DICOM series UID (CT, 'description'), 181 files, JPEG-LS
    // Lossless", and how the geometry was found.
    std::string format, orientation;
};

// What the module calls while it reads. Both may throw (an InputError: the module lets it pass,
// holding nothing).
struct DicomSink {
    // Once, before any pixel is decoded: checks the size and allocates.
    std::function<void(const DicomGeometry&)> begin;
    // `slices` whole slices of samples from slice `first` on (k order), in the host's byte order,
    // to be turned into values with value = slope * sample + intercept.
    std::function<void(std::int64_t first, std::int64_t slices, const void* samples, VoxelType type, double slope, double intercept)> samples;
};

// A volume to write: int16 samples (x fastest, then y, then slices) with their rescale.
struct DicomOutput {
    DicomGeometry geometry;
    const std::int16_t* samples = nullptr;
    double slope = 1, intercept = 0;
    bool multiframe = false;   // one Enhanced CT/MR file; else one file a slice in a folder
    std::string transfer_syntax;   // "raw", "rle", "jpeg-lossless", "jpeg-ls", "jpeg2000"
    std::string series_uid, modality, description;
};

// What the module exports under the C name "homotex_dicom_api". Both return false with *error set
// (ready to follow "FILE: ") and *culprit the file it concerns (the slice, or the path given).
struct DicomModule {
    std::size_t abi;
    // `path`: a folder (searched with its subfolders) or a file; `series`: a Series Instance UID,
    // or empty for the only one.
    bool (*read)(const char* path, const char* series, const DicomSink* sink, std::string* culprit, std::string* error);
    // `path`: the folder to fill (created) or, multi-frame, the file.
    bool (*write)(const char* path, const DicomOutput* out, std::string* culprit, std::string* error);
};

constexpr std::size_t dicom_module_abi = (sizeof(DicomSink) * 1000 + sizeof(std::string)) * 1000 + sizeof(DicomOutput);

}   // namespace homotex
