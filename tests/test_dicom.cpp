// DICOM (core/dicom.cpp and its GDCM module): series and multi-frame files written with GDCM from
// known volumes, read back; the series chosen, the slices ordered and checked; bad input refused in
// one line naming the file.
#include "core/error.h"
#include "core/volume_io.h"
#include "test_util.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

using namespace homotex;
namespace fs = std::filesystem;

namespace {

// An oblique, shifted grid of whole-number values from -1000 to 1500 (a CT's range), 12 x 10 x 7.
Volume ct_like()
{
    Volume v;
    v.nx = 12, v.ny = 10, v.nz = 7;
    v.spacing = Vec3(0.7, 0.9, 2.5);
    v.origin = Vec3(-40, 12.5, 80);
    v.axes = Eigen::AngleAxisd(0.3, Vec3(1, -2, 0.5).normalized()).toRotationMatrix();
    v.data.resize(v.size());
    std::mt19937 rng(5);
    for (float& x : v.data) x = float(int(rng() % 2501) - 1000);
    return v;
}

void check_same_grid(const Volume& r, const Volume& v, double tolerance)
{
    CHECK(r.nx == v.nx);
    CHECK(r.ny == v.ny);
    CHECK(r.nz == v.nz);
    CHECK((r.spacing - v.spacing).norm() < tolerance);
    CHECK((r.axes - v.axes).norm() < tolerance);
    CHECK((r.axes * r.origin - v.axes * v.origin).norm() < tolerance);   // the first sample, in scanner space
    CHECK(r.units == "mm");
}

}   // namespace

TEST_CASE("DICOM: a series and a multi-frame file, raw and in every lossless transfer syntax, read back as the volume written", "[io][dicom]")
{
    test::TempDir dir("dicom");
    const Volume v = ct_like();
    // (DICOM's decimal strings hold 16 characters: the geometry comes back to about 1e-10.)
    for (const char* ts : {"raw", "rle", "jpeg-lossless", "jpeg-ls", "jpeg2000"}) {
        INFO(ts);
        DicomWriteOptions o;
        o.transfer_syntax = ts;
        const std::string folder = dir.file(std::string("series_") + ts);
        write_dicom(folder, v, o);
        CHECK(std::distance(fs::directory_iterator(folder), fs::directory_iterator()) == 7);
        const Volume r = read_volume(folder);
        check_same_grid(r, v, 1e-9);
        CHECK(r.data == v.data);
        CHECK(r.format.rfind("DICOM series 2.25.", 0) == 0);
        CHECK(r.format.find("(CT, 'homotex', 7 files), ") != std::string::npos);
        CHECK(r.orientation == "Image Orientation and Position Patient (LPS), turned into RAS; slices ordered along their normal");
        // One slice stands for its series: the same volume.
        const Volume one = read_volume(folder + "/IM00004.dcm");
        CHECK(one.data == v.data);
        CHECK(one.format == r.format);
    }
    CHECK(read_volume(dir.file("series_raw")).format.find("Explicit VR Little Endian") != std::string::npos);
    CHECK(read_volume(dir.file("series_jpeg-ls")).format.find("JPEG-LS Lossless") != std::string::npos);

    DicomWriteOptions multi;
    multi.multiframe = true;
    multi.modality = "MR";
    multi.description = "one file";
    write_dicom(dir.file("volume.dcm"), v, multi);
    const Volume m = read_volume(dir.file("volume.dcm"));
    check_same_grid(m, v, 1e-9);
    CHECK(m.data == v.data);
    CHECK(m.format.find("DICOM multi-frame file, series 2.25.") == 0);
    CHECK(m.format.find("(MR, 'one file', 1 file)") != std::string::npos);

    CHECK(m.orientation == "Image Orientation Patient and the frames' Plane Positions (LPS), turned into RAS");

    // A grid whose third axis runs against row x column: DICOM's slices step along the normal, so
    // it comes back with k reversed, every sample at its place.
    Volume left = v;
    left.axes.col(2) = -left.axes.col(2);
    write_dicom(dir.file("left"), left);
    write_dicom(dir.file("left.dcm"), left, multi);
    for (const char* name : {"left", "left.dcm"}) {
        INFO(name);
        const Volume r = read_volume(dir.file(name));
        REQUIRE(r.nz == v.nz);
        CHECK((r.axes.col(2) + left.axes.col(2)).norm() < 1e-9);
        double far = 0;
        for (int k = 0; k < v.nz; ++k)
            for (int j = 0; j < v.ny; j += 3)
                for (int i = 0; i < v.nx; i += 3) {
                    REQUIRE(r.at(i, j, k) == left.at(i, j, v.nz - 1 - k));
                    far = std::max(far, (r.axes * r.position(i, j, k) - left.axes * left.position(i, j, v.nz - 1 - k)).norm());
                }
        CHECK(far < 1e-9);
    }
    Volume sheared = v;
    sheared.axes.col(2) = (v.axes.col(2) + 0.2 * v.axes.col(0)).normalized();
    CHECK_THROWS_WITH(write_dicom(dir.file("sheared.dcm"), sheared, multi),
                      dir.file("sheared.dcm") + ": a multi-frame DICOM file holds frames along their normal; this grid's slices are sheared (write a series)");

    // The same volume, the same files (the UIDs come from the content).
    write_dicom(dir.file("again"), v);
    for (const auto& e : fs::directory_iterator(dir.file("again")))
        CHECK(test::file_bytes(e.path().string()) == test::file_bytes(dir.file("series_raw") + "/" + e.path().filename().string()));
}

TEST_CASE("DICOM: Rescale Slope and Intercept are applied, and values that are not whole numbers are written with a rescale", "[io][dicom]")
{
    test::TempDir dir("dicom_rescale");
    Volume v = ct_like();
    for (float& x : v.data) x = x * 0.125f + 3.0f;   // eighths: not int16 as they are
    write_dicom(dir.file("s"), v);
    const Volume r = read_volume(dir.file("s"));
    double worst = 0;
    for (std::size_t i = 0; i < v.size(); ++i) worst = std::max(worst, double(std::abs(r.data[i] - v.data[i])));
    const double step = 2500 * 0.125 / 65535;   // the range over int16's steps
    CHECK(worst <= 0.5 * step * 1.0001);
    CHECK(worst > 0);   // (rounded to the steps: not a copy of the floats)
}

TEST_CASE("DICOM: the series of a folder chosen by --series, else the folder's series listed", "[io][dicom]")
{
    test::TempDir dir("dicom_series");
    const Volume a = ct_like();
    Volume b = ct_like();
    b.nz = 3;
    b.data.resize(b.size());
    DicomWriteOptions oa, ob;
    oa.series_uid = "1.2.826.0.1.3680043.2.1125.1";
    oa.description = "skin";
    ob.series_uid = "1.2.826.0.1.3680043.2.1125.2";
    ob.modality = "MR";
    write_dicom(dir.file("study/a"), a, oa);
    write_dicom(dir.file("b"), b, ob);
    fs::create_directories(dir.file("study/b"));
    for (const auto& e : fs::directory_iterator(dir.file("b"))) fs::copy_file(e.path(), dir.file("study/b") / e.path().filename());
    std::ofstream(dir.file("study/notes.txt")) << "not DICOM";
    const std::string study = dir.file("study");
    CHECK(test::read_error(study) ==
          study +
              ": holds 2 series; choose one with --series UID: 1.2.826.0.1.3680043.2.1125.1 (CT, 'skin', 7 files); "
              "1.2.826.0.1.3680043.2.1125.2 (MR, 'homotex', 3 files)");
    ReadOptions pick;
    pick.series = ob.series_uid;
    const Volume rb = read_volume(study, pick);
    CHECK(rb.nz == 3);
    CHECK(rb.data == b.data);
    pick.series = "1.2.3";
    CHECK(test::read_error(study, pick) ==
          study +
              ": no series 1.2.3 here; the series are: 1.2.826.0.1.3680043.2.1125.1 (CT, 'skin', 7 files); "
              "1.2.826.0.1.3680043.2.1125.2 (MR, 'homotex', 3 files)");
    // A slice stands for its own series; --series for another is refused.
    pick.series = oa.series_uid;
    const std::string slice_b = dir.file("study/b/IM00001.dcm");
    CHECK(test::read_error(slice_b, pick) == slice_b + ": --series " + oa.series_uid + ": this file belongs to series " + ob.series_uid);
    CHECK(read_volume(slice_b).data == b.data);
    // --series on another format.
    write_nifti(dir.file("v.nii"), a);
    CHECK(test::read_error(dir.file("v.nii"), pick) == dir.file("v.nii") + ": --series " + oa.series_uid + ": not DICOM (--series chooses a DICOM series)");
}

TEST_CASE("DICOM: a missing slice, a gantry tilt, repeated positions and mixed orientations are refused in one line", "[io][dicom]")
{
    test::TempDir dir("dicom_bad_series");
    const Volume v = ct_like();
    write_dicom(dir.file("gap"), v);
    fs::remove(dir.file("gap/IM00004.dcm"));
    CHECK(test::read_error(dir.file("gap")) ==
          dir.file("gap") +
              ": irregular slice spacing: 5 mm between IM00003.dcm and IM00005.dcm, 2.5 mm between most of its 6 slices "
              "(a missing slice?); homotex reads evenly spaced slices");

    Volume tilted = v;   // the slices' positions step along a direction 12 degrees off their normal
    tilted.axes.col(2) = (v.axes.col(2) + std::tan(12 * M_PI / 180) * v.axes.col(1)).normalized();
    write_dicom(dir.file("tilt"), tilted);
    const std::string tilt = test::read_error(dir.file("tilt"));
    CHECK(tilt.rfind(dir.file("tilt") + ": the slices' positions move ", 0) == 0);
    CHECK(tilt.find("(a gantry tilt of 12.0 degrees): homotex reads untilted series; resample it first") != std::string::npos);

    write_dicom(dir.file("twice"), v);
    fs::copy_file(dir.file("twice/IM00002.dcm"), dir.file("twice/IM00002b.dcm"));
    const std::string twice = test::read_error(dir.file("twice"));
    INFO(twice);
    CHECK(twice.find(": 2 slices share the position ") != std::string::npos);
    CHECK(twice.find("(several acquisitions, echoes or time points in one series): homotex reads one volume") != std::string::npos);

    DicomWriteOptions same;
    same.series_uid = "1.2.826.0.1.3680043.2.1125.9";
    write_dicom(dir.file("mixed"), v, same);
    Volume turned = v;
    turned.axes = Mat3::Identity();
    write_dicom(dir.file("turned"), turned, same);
    fs::copy_file(dir.file("turned/IM00007.dcm"), dir.file("mixed/IM00008.dcm"));
    CHECK(test::read_error(dir.file("mixed")) ==
          dir.file("mixed/IM00008.dcm") + ": its Image Orientation Patient differs from the series' first slice (" + dir.file("mixed/IM00001.dcm") +
              "): homotex reads series of parallel slices");
}

TEST_CASE("bad DICOM input: one line naming the file", "[io][dicom]")
{
    test::TempDir dir("dicom_bad");
    fs::create_directories(dir.file("empty"));
    CHECK(test::read_error(dir.file("empty")) == dir.file("empty") + ": an empty folder: no DICOM files in it or below it");
    fs::create_directories(dir.file("text"));
    std::ofstream(dir.file("text/a.txt")) << "hello";
    std::ofstream(dir.file("text/b.txt")) << "world";
    CHECK(test::read_error(dir.file("text")) == dir.file("text") + ": no DICOM image files in this folder or below it (2 files looked at)");
    std::ofstream(dir.file("junk.dcm")) << "not DICOM at all";
    CHECK(test::read_error(dir.file("junk.dcm")) == dir.file("junk.dcm") + ": not a DICOM image file (no Series Instance UID)");

    const Volume v = ct_like();
    write_dicom(dir.file("s"), v);
    const std::string slice = test::file_bytes(dir.file("s/IM00003.dcm"));
    std::ofstream(dir.file("s/IM00003.dcm"), std::ios::binary) << slice.substr(0, slice.size() - 100);   // pixel data cut short
    const std::string cut = test::read_error(dir.file("s"));
    INFO(cut);
    CHECK(cut.rfind(dir.file("s/IM00003.dcm") + ": ", 0) == 0);
    CHECK(cut.find('\n') == std::string::npos);

    ReadOptions small;
    small.max_voxels = 100;
    write_dicom(dir.file("t"), v);
    CHECK(test::read_error(dir.file("t"), small) == dir.file("t") + ": dims 12x10x7 (840 voxels) exceed the limit of 100 voxels (--max-voxels)");
    CHECK_THROWS_WITH(write_dicom(dir.file("t"), v), dir.file("t") + ": exists: a DICOM series is written into a new folder");
}

TEST_CASE("GDCM: not linked by the executable, loaded in its module when DICOM is read", "[io][dicom]")
{
    CHECK(test::homotex_libraries().find("gdcm") == std::string::npos);
    test::TempDir dir("dicom_module");
    const Volume v = ct_like();
    write_nifti(dir.file("v.nii"), v);
    const bool before = test::library_loaded("libgdcmMSFF");   // (an earlier test case in this process may have loaded it)
    read_volume(dir.file("v.nii"));
    CHECK(test::library_loaded("libgdcmMSFF") == before);
    write_dicom(dir.file("s"), v);
    CHECK(test::library_loaded("libgdcmMSFF"));
    CHECK(test::library_loaded("libhomotex_dicom.so"));
}
