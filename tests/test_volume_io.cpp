// core/volume_io: each reader on good files, and on each kind of bad file (one line naming it).
#include "core/error.h"
#include "core/memory.h"
#include "core/volume_io.h"
#include "models/volumes.h"
#include "test_util.h"

#include <nifti2_io.h>

#include <catch2/catch.hpp>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

using namespace homotex;

namespace {
Volume small_volume()
{
    Volume v;
    v.nx = 5, v.ny = 4, v.nz = 3;
    v.spacing = Vec3(0.5, 0.75, 2.0);
    v.origin = Vec3(-10, 20, 3.5);
    v.units = "mm";
    v.data.resize(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) v.data[i] = float(i) * 1.5f - 7.f;
    return v;
}

void write_bytes(const std::string& p, const std::string& b)
{
    std::ofstream out(p, std::ios::binary);
    out << b;
}
template <class T>
void patch(std::string& bytes, std::size_t offset, T value)
{
    std::memcpy(&bytes[offset], &value, sizeof(T));
}

void check_same(const Volume& a, const Volume& b)
{
    REQUIRE(a.nx == b.nx);
    REQUIRE(a.ny == b.ny);
    REQUIRE(a.nz == b.nz);
    CHECK((a.spacing - b.spacing).norm() < 1e-6);
    CHECK((a.origin - b.origin).norm() < 1e-5);
    CHECK(a.units == b.units);
    CHECK(a.data == b.data);
}

// A NIfTI file of the given datatype written by nifticlib itself, values 0..n-1, scaled.
void write_typed_nifti(const std::string& path, int datatype, double slope, double inter, int version = 1)
{
    const std::int64_t dims[8] = {3, 4, 3, 2, 1, 1, 1, 1};
    nifti_image* nim = nifti_make_new_nim(dims, datatype, 1);
    REQUIRE(nim);
    for (std::int64_t i = 0; i < nim->nvox; ++i) {
        switch (datatype) {
        case DT_UINT8: static_cast<std::uint8_t*>(nim->data)[i] = std::uint8_t(i); break;
        case DT_INT8: static_cast<std::int8_t*>(nim->data)[i] = std::int8_t(-i); break;
        case DT_INT16: static_cast<std::int16_t*>(nim->data)[i] = std::int16_t(-100 * i); break;
        case DT_UINT16: static_cast<std::uint16_t*>(nim->data)[i] = std::uint16_t(1000 * i); break;
        case DT_INT32: static_cast<std::int32_t*>(nim->data)[i] = std::int32_t(-70000 * i); break;
        case DT_UINT32: static_cast<std::uint32_t*>(nim->data)[i] = std::uint32_t(70000 * i); break;
        case DT_INT64: static_cast<std::int64_t*>(nim->data)[i] = -i; break;
        case DT_UINT64: static_cast<std::uint64_t*>(nim->data)[i] = std::uint64_t(i); break;
        case DT_FLOAT32: static_cast<float*>(nim->data)[i] = float(i) * 0.25f; break;
        case DT_FLOAT64: static_cast<double*>(nim->data)[i] = double(i) * 0.125; break;
        default: break;
        }
    }
    nim->scl_slope = slope;
    nim->scl_inter = inter;
    nim->pixdim[1] = nim->dx = 1.5;
    nim->pixdim[2] = nim->dy = 2.5;
    nim->pixdim[3] = nim->dz = 3.5;
    nim->xyz_units = NIFTI_UNITS_METER;
    nim->qform_code = 0;   // no orientation: spacing from pixdim, origin 0
    nim->sform_code = 0;
    nim->nifti_type = version == 2 ? NIFTI_FTYPE_NIFTI2_1 : NIFTI_FTYPE_NIFTI1_1;
    REQUIRE(nifti_set_filenames(nim, path.c_str(), 0, 1) == 0);
    nifti_image_write(nim);
    nifti_image_free(nim);
}

double expected_value(int datatype, std::int64_t i)
{
    switch (datatype) {
    case DT_UINT8: return double(i);
    case DT_INT8: return -double(i);
    case DT_INT16: return -100.0 * i;
    case DT_UINT16: return 1000.0 * i;
    case DT_INT32: return -70000.0 * i;
    case DT_UINT32: return 70000.0 * i;
    case DT_INT64: return -double(i);
    case DT_UINT64: return double(i);
    case DT_FLOAT32: return 0.25 * i;
    case DT_FLOAT64: return 0.125 * i;
    }
    return 0;
}
}   // namespace

TEST_CASE("NIfTI round trip: .nii and .nii.gz keep dims, spacing, origin, units and samples", "[io]")
{
    test::TempDir dir("nii");
    const Volume v = small_volume();
    for (const char* name : {"v.nii", "v.nii.gz"}) {
        write_nifti(dir.file(name), v);
        check_same(read_volume(dir.file(name)), v);
    }
    CHECK(dir.count() == 2);   // no temporary files left
}

TEST_CASE("NIfTI: every common datatype, scl_slope/scl_inter, pixdim, units, NIfTI-2", "[io]")
{
    test::TempDir dir("types");
    for (int dt : {DT_UINT8, DT_INT8, DT_INT16, DT_UINT16, DT_INT32, DT_UINT32, DT_INT64, DT_UINT64, DT_FLOAT32, DT_FLOAT64}) {
        for (int version : {1, 2}) {
            const std::string p = dir.file(std::to_string(dt) + "_v" + std::to_string(version) + ".nii");
            const double slope = dt == DT_FLOAT32 ? 0.0 : 2.0, inter = dt == DT_FLOAT32 ? 0.0 : -3.0;   // slope 0: unscaled
            write_typed_nifti(p, dt, slope, inter, version);
            INFO(nifti_datatype_string(dt) << " NIfTI-" << version);
            const Volume v = read_volume(p);
            CHECK(v.nx == 4);
            CHECK(v.ny == 3);
            CHECK(v.nz == 2);
            CHECK((v.spacing - Vec3(1.5, 2.5, 3.5)).norm() < 1e-6);
            CHECK(v.units == "m");
            for (std::int64_t i = 0; i < 24; ++i) {
                const double x = expected_value(dt, i);
                CHECK(v.data[std::size_t(i)] == Approx(slope == 0 ? x : slope * x + inter));
            }
        }
    }
}

TEST_CASE("NRRD round trip: raw and gzip encodings, detached headers, big-endian shorts", "[io]")
{
    test::TempDir dir("nrrd");
    const Volume v = small_volume();
    write_nrrd(dir.file("raw.nrrd"), v, false);
    write_nrrd(dir.file("gz.nrrd"), v, true);
    check_same(read_volume(dir.file("raw.nrrd")), v);
    check_same(read_volume(dir.file("gz.nrrd")), v);
    // A detached header (.nhdr) with per-axis spacings and big-endian signed shorts.
    std::string data;
    for (int i = 0; i < 24; ++i) {
        const std::int16_t x = std::int16_t(i * 300 - 2000);
        data.push_back(char((std::uint16_t(x) >> 8) & 0xff));
        data.push_back(char(std::uint16_t(x) & 0xff));
    }
    write_bytes(dir.file("d.raw"), data);
    write_bytes(dir.file("d.nhdr"),
                "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 3 2\nspacings: 0.5 0.25 2\n"
                "axis mins: 1 2 3\nendian: big\nencoding: raw\ndata file: d.raw\n\n");
    const Volume d = read_volume(dir.file("d.nhdr"));
    CHECK(d.nx == 4);
    CHECK((d.spacing - Vec3(0.5, 0.25, 2)).norm() < 1e-12);
    CHECK((d.origin - Vec3(1, 2, 3)).norm() < 1e-12);
    for (int i = 0; i < 24; ++i) CHECK(d.data[std::size_t(i)] == float(i * 300 - 2000));
}

TEST_CASE("NRRD space: LPS, scanner-xyz, LAS and 3-D right-handed files read as the same RAS volume as the NIfTI", "[io]")
{
    test::TempDir dir("nrrd_space");
    // A volume rotated in the scanner (RAS); as NIfTI it reads back within the sform's float32.
    Volume v = small_volume();
    v.axes = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    write_nifti(dir.file("ref.nii"), v);
    const Volume nifti = read_volume(dir.file("ref.nii"));
    CHECK((nifti.axes - v.axes).norm() < 1e-6);
    CHECK((nifti.origin - v.origin).norm() < 1e-5);
    CHECK(nifti.data == v.data);
    std::string data(v.data.size() * sizeof(float), '\0');
    std::memcpy(data.data(), v.data.data(), data.size());
    write_bytes(dir.file("data.raw"), data);
    // The same scan as each space would hold it: directions and origin in that space's signs.
    const struct {
        const char* space;
        Vec3 from_ras;
    } spaces[] = {{"left-posterior-superior", Vec3(-1, -1, 1)},
                  {"scanner-xyz", Vec3(-1, -1, 1)},
                  {"left-anterior-superior", Vec3(-1, 1, 1)},
                  {"right-anterior-superior", Vec3(1, 1, 1)},
                  {"3D-right-handed", Vec3(1, 1, 1)}};
    for (const auto& sp : spaces) {
        INFO(sp.space);
        char line[512];
        std::string h = std::string("NRRD0004\ntype: float\ndimension: 3\nspace: ") + sp.space + "\nsizes: 5 4 3\nspace directions:";
        for (int a = 0; a < 3; ++a) {
            const Vec3 d = sp.from_ras.cwiseProduct(v.axes.col(a) * v.spacing[a]);
            std::snprintf(line, sizeof line, " (%.17g,%.17g,%.17g)", d.x(), d.y(), d.z());
            h += line;
        }
        const Vec3 o = sp.from_ras.cwiseProduct(v.axes * v.origin);
        std::snprintf(line, sizeof line, "\nspace origin: (%.17g,%.17g,%.17g)\n", o.x(), o.y(), o.z());
        h += line;
        h += "space units: \"mm\" \"mm\" \"mm\"\nendian: little\nencoding: raw\ndata file: data.raw\n\n";
        write_bytes(dir.file("v.nhdr"), h);
        const Volume r = read_volume(dir.file("v.nhdr"));
        CHECK((r.axes - v.axes).norm() < 1e-9);
        CHECK((r.origin - v.origin).norm() < 1e-9);
        CHECK((r.spacing - v.spacing).norm() < 1e-9);
        CHECK(r.units == "mm");
        CHECK(r.data == v.data);
        CHECK(r.format == "NRRD, raw encoding");
        CHECK(r.orientation == std::string("space ") + sp.space + (sp.from_ras == Vec3(1, 1, 1) ? "" : ", turned into RAS"));
    }
    // homotex's own NRRD names its space, so that readers assuming LPS read it right.
    write_nrrd(dir.file("own.nrrd"), v, false);
    CHECK(test::file_bytes(dir.file("own.nrrd")).find("\nspace: right-anterior-superior\n") != std::string::npos);
    const Volume own = read_volume(dir.file("own.nrrd"));
    CHECK((own.axes - v.axes).norm() < 1e-9);
    CHECK((own.origin - v.origin).norm() < 1e-9);
}

TEST_CASE("MetaImage: .mha raw and zlib, an ITK-style .mhd in LPS with big-endian shorts, 4-D frames, read as the NIfTI's RAS volume", "[io]")
{
    test::TempDir dir("metaimage");
    Volume v = small_volume();
    v.axes = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    // homotex's own, both ways.
    for (const bool compressed : {false, true}) {
        INFO(compressed);
        write_metaimage(dir.file("own.mha"), v, compressed);
        const Volume r = read_volume(dir.file("own.mha"));
        CHECK((r.axes - v.axes).norm() < 1e-12);
        CHECK((r.origin - v.origin).norm() < 1e-12);
        CHECK((r.spacing - v.spacing).norm() < 1e-12);
        CHECK(r.data == v.data);
        CHECK(r.units == "mm");
        CHECK(r.format == std::string("MetaImage, ") + (compressed ? "zlib" : "raw") + " data");
        CHECK(r.orientation == "TransformMatrix and Offset in LPS, turned into RAS");
    }
    // As ITK writes a scan: a detached header, the directions and origin in LPS, big-endian
    // signed shorts after a 7-byte preamble in the data file.
    std::string data = "garbage";
    for (int i = 0; i < 60; ++i) {
        const std::uint16_t x = std::uint16_t(std::int16_t(i * 37 - 1000));
        data.push_back(char(x >> 8)), data.push_back(char(x & 0xff));
    }
    write_bytes(dir.file("scan.raw"), data);
    const Vec3 to_lps(-1, -1, 1);
    std::ostringstream h;
    h.precision(17);
    h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = True\nCompressedData = False\nTransformMatrix =";
    for (int a = 0; a < 3; ++a)
        for (int r = 0; r < 3; ++r) h << " " << to_lps[r] * v.axes(r, a);
    const Vec3 o = to_lps.cwiseProduct(v.axes * v.origin);
    h << "\nOffset = " << o.x() << " " << o.y() << " " << o.z() << "\nCenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\nElementSpacing = 0.5 0.75 2\n"
      << "DimSize = 5 4 3\nHeaderSize = 7\nElementType = MET_SHORT\nElementDataFile = scan.raw\n";
    write_bytes(dir.file("scan.mhd"), h.str());
    const Volume itk = read_volume(dir.file("scan.mhd"));
    CHECK((itk.axes - v.axes).norm() < 1e-12);
    CHECK((itk.origin - v.origin).norm() < 1e-12);
    for (int i = 0; i < 60; ++i) CHECK(itk.data[std::size_t(i)] == float(i * 37 - 1000));
    CHECK(itk.format == "MetaImage, raw data in scan.raw");
    CHECK(itk.orientation == "TransformMatrix and Offset in LPS, turned into RAS (AnatomicalOrientation RAI)");
    // 4-D: frames along the fourth axis; --frame picks one, without it the error counts them.
    std::string frames;
    for (int f = 0; f < 3; ++f)
        for (int i = 0; i < 60; ++i) frames.push_back(char(10 * f + i % 7));
    write_bytes(dir.file("series.mha"),
                "ObjectType = Image\nNDims = 4\nDimSize = 5 4 3 3\nElementSpacing = 1 1 1 2.5\nTransformMatrix = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"
                "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n" +
                    frames);
    CHECK_THROWS_WITH(read_volume(dir.file("series.mha")), dir.file("series.mha") + ": a 4-D volume of 3 frames: choose one with --frame 0 .. 2");
    ReadOptions second;
    second.frame = 1;
    const Volume f1 = read_volume(dir.file("series.mha"), second);
    CHECK(f1.format == "MetaImage, raw data, frame 1 of 3");
    for (int i = 0; i < 60; ++i) CHECK(f1.data[std::size_t(i)] == float(10 + i % 7));
}

TEST_CASE("bad MetaImage files: one line naming the file", "[io]")
{
    test::TempDir dir("bad_metaimage");
    write_metaimage(dir.file("good.mha"), small_volume(), true);
    const std::string good = test::file_bytes(dir.file("good.mha"));
    const std::size_t at = good.find("ElementDataFile = LOCAL\n") + std::strlen("ElementDataFile = LOCAL\n");
    std::string corrupt = good;
    for (std::size_t i = at + 2; i < corrupt.size(); ++i) corrupt[i] = char(corrupt[i] ^ 0x5a);
    auto with = [&](const std::string& from, const std::string& to) {
        std::string s = good;
        s.replace(s.find(from), from.size(), to);
        return s;
    };
    std::string with_cut_unsized = good.substr(0, at + 20);
    with_cut_unsized.erase(with_cut_unsized.find("CompressedDataSize"),
                           with_cut_unsized.find('\n', with_cut_unsized.find("CompressedDataSize")) - with_cut_unsized.find("CompressedDataSize") + 1);
    const std::string hdr = "ObjectType = Image\nNDims = 3\nDimSize = 5 4 3\nElementType = MET_UCHAR\n";
    const struct {
        const char* name;
        std::string bytes;
        std::string says;
    } cases[] = {
        {"cut.mha", good.substr(0, at + 20), ": truncated: MetaImage CompressedDataSize "},
        {"cut_unsized.mha", with_cut_unsized, ": truncated: MetaImage compressed data ends before its samples"},
        {"corrupt.mha", corrupt, ": MetaImage compressed data: "},
        {"raw_cut.mha", hdr + "ElementDataFile = LOCAL\n" + std::string(50, 'x'), ": truncated: 50 bytes of samples, 60 needed (60 uint8)"},
        {"long.mha", with("MET_FLOAT", "MET_LONG"),
         ": MetaImage ElementType MET_LONG: its size differs between writers; homotex reads MET_INT or MET_LONG_LONG"},
        {"rgb.mha", hdr + "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\n", ": MetaImage ElementNumberOfChannels 3: homotex reads scalar volumes"},
        {"list.mhd", hdr + "ElementDataFile = LIST\nslice0.raw\n",
         ": MetaImage ElementDataFile 'LIST': a list of slice files; homotex reads one data file or LOCAL"},
        {"none.mhd", hdr + "ElementDataFile = missing.raw\n", ": MetaImage ElementDataFile 'missing.raw': no such file beside the header"},
        {"nodims.mha", "ObjectType = Image\nNDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n", ": MetaImage header: no DimSize"},
        {"twod.mha", "NDims = 2\nDimSize = 5 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
         ": MetaImage NDims 2: homotex reads 3-D volumes and one frame of a 4-D one"},
        {"nan.mha", with("ElementSpacing = 0.5", "ElementSpacing = nan"), ": MetaImage ElementSpacing: a value is not finite"},
        {"flat.mha", hdr + "TransformMatrix = 1 0 0 1 0 0 0 0 1\nElementDataFile = LOCAL\n" + std::string(60, 'x'),
         ": MetaImage TransformMatrix: the axes' directions are not independent"},
        {"text.mha", "not a header at all\n", ": MetaImage header: line 1 is not 'Key = Value'"},
        {"endless.mha", hdr, ": MetaImage header: ends before ElementDataFile"},
    };
    for (const auto& c : cases) {
        INFO(c.name);
        write_bytes(dir.file(c.name), c.bytes);
        CHECK_THROWS_WITH(read_volume(dir.file(c.name)), Catch::StartsWith(dir.file(c.name) + c.says));
        try {
            read_volume(dir.file(c.name));
        } catch (const InputError& e) {
            CHECK(std::string(e.what()).find('\n') == std::string::npos);
        }
    }
}

TEST_CASE("4-D volumes: --frame picks one frame of a NIfTI (plain and gzip) or an NRRD (frames' axis last or first), else the error counts them", "[io]")
{
    test::TempDir dir("frames");
    // 3 frames of 4 x 3 x 2: frame f's sample i is 100 f + i.
    const std::int64_t dims[8] = {4, 4, 3, 2, 3, 1, 1, 1};
    nifti_image* nim = nifti_make_new_nim(dims, DT_FLOAT32, 1);
    REQUIRE(nim);
    for (std::int64_t f = 0; f < 3; ++f)
        for (std::int64_t i = 0; i < 24; ++i) static_cast<float*>(nim->data)[f * 24 + i] = float(100 * f + i);
    for (const char* name : {"series.nii", "series.nii.gz"}) {
        REQUIRE(nifti_set_filenames(nim, dir.file(name).c_str(), 0, 1) == 0);
        nifti_image_write(nim);
    }
    nifti_image_free(nim);
    // The same as NRRDs: the frames' axis last (time), and first (a list, as a DWI's gradients).
    std::string last, first;
    for (int f = 0; f < 3; ++f)
        for (int i = 0; i < 24; ++i) {
            const float x = float(100 * f + i);
            last.append(reinterpret_cast<const char*>(&x), 4);
        }
    for (int i = 0; i < 24; ++i)
        for (int f = 0; f < 3; ++f) {
            const float x = float(100 * f + i);
            first.append(reinterpret_cast<const char*>(&x), 4);
        }
    write_bytes(dir.file("last.nrrd"),
                "NRRD0004\ntype: float\ndimension: 4\nsizes: 4 3 2 3\nkinds: domain domain domain time\nendian: little\nencoding: raw\n\n" + last);
    write_bytes(dir.file("first.nrrd"),
                "NRRD0004\ntype: float\ndimension: 4\nspace: left-posterior-superior\nsizes: 3 4 3 2\n"
                "space directions: none (1,0,0) (0,1,0) (0,0,1)\nkinds: list domain domain domain\nendian: little\nencoding: raw\n\n" +
                    first);
    for (const char* name : {"series.nii", "series.nii.gz", "last.nrrd", "first.nrrd"}) {
        INFO(name);
        const std::string path = dir.file(name);
        CHECK_THROWS_WITH(read_volume(path), path + ": a 4-D volume of 3 frames: choose one with --frame 0 .. 2");
        ReadOptions opt;
        for (std::uint64_t f = 0; f < 3; ++f) {
            opt.frame = f;
            const Volume v = read_volume(path, opt);
            REQUIRE((v.nx == 4 && v.ny == 3 && v.nz == 2));
            CHECK(v.format.find(", frame " + std::to_string(f) + " of 3") != std::string::npos);
            for (int i = 0; i < 24; ++i) CHECK(v.data[std::size_t(i)] == float(100 * int(f) + i));
        }
        opt.frame = 3;
        CHECK_THROWS_WITH(read_volume(path, opt), path + ": --frame 3: the file has 3 frames (--frame 0 .. 2)");
    }
    // A 3-D file has the one frame 0; a 4-D NRRD whose frames' axis cannot be told apart is refused.
    write_nifti(dir.file("three.nii"), small_volume());
    ReadOptions opt;
    opt.frame = 0;
    CHECK(read_volume(dir.file("three.nii"), opt).data == small_volume().data);
    opt.frame = 1;
    CHECK_THROWS_WITH(read_volume(dir.file("three.nii"), opt), dir.file("three.nii") + ": --frame 1: the file has 1 frame (--frame 0)");
    write_bytes(dir.file("plain4.nrrd"), "NRRD0004\ntype: float\ndimension: 4\nsizes: 4 3 2 3\nendian: little\nencoding: raw\n\n" + last);
    CHECK_THROWS_WITH(read_volume(dir.file("plain4.nrrd")),
                      Catch::StartsWith(dir.file("plain4.nrrd") + ": has 4 axes and no one of them is told apart as the frames'"));
}

TEST_CASE("raw files: dims, type, spacing and byte order as given", "[io]")
{
    test::TempDir dir("raw");
    std::string le, be;
    for (int i = 0; i < 2 * 3 * 4; ++i) {
        const std::uint16_t x = std::uint16_t(i * 1000 + 7);
        le.push_back(char(x & 0xff)), le.push_back(char(x >> 8));
        be.push_back(char(x >> 8)), be.push_back(char(x & 0xff));
    }
    std::string with_header = "HDR!";
    with_header += le;
    write_bytes(dir.file("le.raw"), with_header);
    write_bytes(dir.file("be.raw"), be);
    RawLayout L;
    L.dims[0] = 2, L.dims[1] = 3, L.dims[2] = 4;
    L.type = VoxelType::u16;
    L.spacing = Vec3(1, 2, 3);
    L.header_bytes = 4;
    ReadOptions opt;
    opt.raw = &L;
    const Volume a = read_volume(dir.file("le.raw"), opt);
    L.header_bytes = 0;
    L.big_endian = true;
    const Volume b = read_volume(dir.file("be.raw"), opt);
    for (int i = 0; i < 24; ++i) {
        CHECK(a.data[std::size_t(i)] == float(i * 1000 + 7));
        CHECK(b.data[std::size_t(i)] == float(i * 1000 + 7));
    }
    CHECK(a.spacing == Vec3(1, 2, 3));
    CHECK(a.at(1, 2, 3) == float(23 * 1000 + 7));   // x fastest
    L.dims[2] = 5;
    CHECK_THROWS_WITH(read_volume(dir.file("be.raw"), opt), dir.file("be.raw") + ": truncated: 48 bytes, 2x3x5 uint16 after 0 header bytes needs 60");
    L.dims[2] = 3;
    CHECK_THROWS_WITH(read_volume(dir.file("be.raw"), opt), Catch::StartsWith(dir.file("be.raw") + ": size mismatch: 48 bytes"));
    CHECK_THROWS_WITH(parse_voxel_type("complex"), Catch::StartsWith("--raw-type: unknown voxel type 'complex'"));
}

TEST_CASE("bad volume files: one line naming the file and the problem", "[io]")
{
    test::TempDir dir("bad");
    const Volume v = small_volume();
    write_nifti(dir.file("good.nii"), v);
    const std::string good = test::file_bytes(dir.file("good.nii"));
    write_bytes(dir.file("volume.xyz"), good);
    auto variant = [&](const std::string& name, const std::function<void(std::string&)>& edit) {
        std::string b = good;
        edit(b);
        write_bytes(dir.file(name), b);
        return dir.file(name);
    };
    struct Case {
        std::string path, message;
    };
    const std::vector<Case> cases = {
        {dir.file("missing.nii"), ": no such file"},
        {dir.file("volume.xyz"), ": unknown volume format"},
        {variant("short.nii", [](std::string& b) { b.resize(100); }), ": truncated: 100 bytes, shorter than a NIfTI header (348)"},
        {variant("cut.nii", [](std::string& b) { b.resize(b.size() - 40); }), ": truncated: "},
        {variant("complex.nii", [](std::string& b) { patch<std::int16_t>(b, 70, DT_COMPLEX64), patch<std::int16_t>(b, 72, 64); }),
         ": unsupported datatype COMPLEX64"},
        {variant("zero.nii", [](std::string& b) { patch<float>(b, 80, 0.f); }), ": zero spacing along x (0); spacing must be positive"},
        {variant("negative.nii", [](std::string& b) { patch<float>(b, 84, -1.f); }), ": negative spacing along y (-1); spacing must be positive"},
        {variant("huge.nii", [](std::string& b) { patch<std::int16_t>(b, 42, 30000), patch<std::int16_t>(b, 44, 30000), patch<std::int16_t>(b, 46, 30000); }),
         ": dims 30000x30000x30000 (2.7e+13 voxels) exceed the limit of 1073741824 voxels (--max-voxels)"},
        {variant("flat.nii", [](std::string& b) { patch<std::int16_t>(b, 46, 1); }), ": dims 5x4x1: a volume needs at least 2 samples on every axis"},
        {variant("time.nii", [](std::string& b) { patch<std::int16_t>(b, 40, 4), patch<std::int16_t>(b, 48, 3); }),
         ": a 4-D volume of 3 frames: choose one with --frame 0 .. 2"},
        {variant("five.nii", [](std::string& b) { patch<std::int16_t>(b, 40, 5), patch<std::int16_t>(b, 50, 2); }), ": has 5 dimensions (dim[5] = 2)"},
        {variant("nan.nii",
                 [](std::string& b) {
                     const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
                     patch<float>(b, 352 + 4 * 7, nan), patch<float>(b, 352 + 4 * 9, inf);
                 }),
         ": 2 voxels are NaN or Inf (first at voxel 2,1,0); fix the data or mask them before use"},
        // vox_offset (byte 108) as stored: nifticlib would read 348 instead, every voxel one off.
        {variant("offset0.nii", [](std::string& b) { patch<float>(b, 108, 0.f); }), ": invalid vox_offset 0 (the voxels' place in the file; at least 352"},
        {variant("offset_neg.nii", [](std::string& b) { patch<float>(b, 108, -16.f); }), ": invalid vox_offset -16 "},
        {variant("offset_nan.nii", [](std::string& b) { patch<float>(b, 108, std::numeric_limits<float>::quiet_NaN()); }), ": invalid vox_offset nan "},
        {variant("offset_far.nii", [](std::string& b) { patch<float>(b, 108, 1e30f); }), ": invalid vox_offset 1e+30 "},
        // srow_x[0] (byte 280) of the sform homotex writes.
        {variant("sform_nan.nii", [](std::string& b) { patch<float>(b, 280, std::numeric_limits<float>::quiet_NaN()); }),
         ": the sform orientation has a NaN or Inf entry (row 0, column 0)"},
        {variant("sform_inf.nii", [](std::string& b) { patch<float>(b, 312 + 12, std::numeric_limits<float>::infinity()); }),
         ": the sform orientation has a NaN or Inf entry (row 2, column 3)"},
    };
    for (const Case& c : cases) {
        INFO(c.path);
        try {
            read_volume(c.path);
            FAIL("no error");
        } catch (const InputError& e) {
            const std::string m = e.what();
            CHECK(m.rfind(c.path + c.message, 0) == 0);
            CHECK(m.find('\n') == std::string::npos);
        }
    }
    // Compressed NIfTI: a deflate stream broken mid-file, a wrong CRC, a stream cut short (a
    // volume of noise, 64 KB compressed: the header's read does not reach the damage).
    Volume noise;
    noise.nx = noise.ny = noise.nz = 40;
    noise.data.resize(noise.size());
    std::uint32_t state = 12345;
    for (float& x : noise.data) x = float((state = state * 1664525u + 1013904223u) >> 8);
    write_nifti(dir.file("good.nii.gz"), noise);
    write_nifti(dir.file("good_noise.nii"), noise);
    const std::string gz = test::file_bytes(dir.file("good.nii.gz"));
    REQUIRE(gz.size() > 100);
    std::string broken = gz, crc = gz, cut = gz;
    for (std::size_t i = gz.size() / 2; i < gz.size() / 2 + 8; ++i) broken[i] = char(~broken[i]);
    crc[gz.size() - 8] = char(crc[gz.size() - 8] ^ 0x5a);   // the trailer: CRC-32, then the length
    cut.resize(gz.size() - 20);
    const struct {
        std::string name, data, message;
    } gz_cases[] = {{"broken.nii.gz", broken, ": corrupt compressed data: "},
                    {"crc.nii.gz", crc, ": corrupt compressed data: incorrect data check"},
                    {"cutgz.nii.gz", cut, ": truncated: voxel data has "}};
    for (const auto& c : gz_cases) {
        write_bytes(dir.file(c.name), c.data);
        INFO(c.name);
        CHECK_THROWS_WITH(read_volume(dir.file(c.name)), Catch::StartsWith(dir.file(c.name) + c.message));
    }
    CHECK(read_volume(dir.file("good.nii.gz")).data == read_volume(dir.file("good_noise.nii")).data);
    // NRRD: a spatial axis with no spacing ("nan", which teem would read as 1), a colour axis
    // taken for a spatial one.
    write_bytes(dir.file("long.raw"), std::string(3 * 8 * 8, '\1'));
    write_bytes(dir.file("nan.nhdr"), "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 3 8 8\nspacings: nan 1 1\nencoding: raw\ndata file: long.raw\n\n");
    CHECK_THROWS_WITH(read_volume(dir.file("nan.nhdr")), dir.file("nan.nhdr") + ": spacings: axis 0 has none (nan); give every spatial axis its spacing");
    write_bytes(dir.file("rgb.nhdr"),
                "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 3 8 8\nkinds: RGB-color domain domain\nencoding: raw\ndata file: long.raw\n\n");
    CHECK_THROWS_WITH(read_volume(dir.file("rgb.nhdr")),
                      dir.file("rgb.nhdr") + ": axis 0 is of kind RGB-color, not a spatial axis; homotex reads single 3-D scalar volumes");
    // NRRD: a truncated data file, a zero spacing, an unsupported type, a missing detached file.
    write_bytes(dir.file("cut.raw"), std::string(10, '\0'));
    write_bytes(dir.file("cut.nhdr"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\ndata file: cut.raw\n\n");
    CHECK_THROWS_WITH(read_volume(dir.file("cut.nhdr")), Catch::StartsWith(dir.file("cut.nhdr") + ": truncated: NRRD data: fread got only 2"));
    write_bytes(dir.file("zero.nhdr"),
                "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nspacings: 1 0 1\nendian: little\nencoding: raw\ndata file: cut.raw\n\n");
    // teem refuses a zero spacing itself; a negative one is legal NRRD and refused by homotex.
    CHECK_THROWS_WITH(read_volume(dir.file("zero.nhdr")), dir.file("zero.nhdr") + ": NRRD header: axis 1 spacing (0) invalid");
    write_bytes(dir.file("neg.nhdr"),
                "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nspacings: 1 1 -2\nendian: little\nencoding: raw\ndata file: cut.raw\n\n");
    CHECK_THROWS_WITH(read_volume(dir.file("neg.nhdr")), dir.file("neg.nhdr") + ": negative spacing along z (-2); spacing must be positive");
    write_bytes(dir.file("block.nhdr"),
                "NRRD0004\ntype: block\nblock size: 3\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\ndata file: cut.raw\n\n");
    CHECK_THROWS_WITH(read_volume(dir.file("block.nhdr")), Catch::StartsWith(dir.file("block.nhdr") + ": unsupported NRRD type block"));
    write_bytes(dir.file("nodata.nhdr"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3 2\nendian: little\nencoding: raw\ndata file: absent.raw\n\n");
    CHECK_THROWS_WITH(read_volume(dir.file("nodata.nhdr")), Catch::StartsWith(dir.file("nodata.nhdr") + ": NRRD header: couldn't open"));
    write_bytes(dir.file("twod.nrrd"), "NRRD0004\ntype: float\ndimension: 2\nsizes: 4 3\nendian: little\nencoding: raw\n\n" + std::string(48, '\0'));
    CHECK_THROWS_WITH(read_volume(dir.file("twod.nrrd")), dir.file("twod.nrrd") + ": has 2 axes; homotex reads 3-D scalar volumes and one frame of a 4-D one");
}

TEST_CASE("memory estimates: the available memory, byte counts in words, the refusal's line", "[io]")
{
    const std::uint64_t available = available_memory();
    CHECK(available > (std::uint64_t(16) << 20));   // this process runs: some memory is left
    CHECK(byte_text(12) == "12 bytes");
    CHECK(byte_text(40'000) == "40 kB");
    CHECK(byte_text(512'000'000) == "512 MB");
    CHECK(byte_text(9'649'000'000) == "9.6 GB");
    CHECK(byte_text(std::uint64_t(108) * 1'000'000'000'000) == "108 TB");
    CHECK_NOTHROW(check_memory("a.nii", 100, "the volume", 100));
    CHECK_THROWS_WITH(check_memory("a.nii", 9'649'000'000, "the volume", 7'900'000'000), "a.nii: needs 9.6 GB for the volume, 7.9 GB available");
}

TEST_CASE("a volume that needs more memory than is available is refused before its data is read", "[io]")
{
    test::TempDir dir("vast");
    // 30000^3 voxels: 108 TB as float, whatever --max-voxels allows: in a NIfTI header with no
    // data after it, an NRRD header whose gzip data (where the file's size bounds nothing) is
    // absent, and a raw layout.
    write_nifti(dir.file("good.nii"), small_volume());
    std::string b = test::file_bytes(dir.file("good.nii"));
    for (int a = 0; a < 3; ++a) patch<std::int16_t>(b, 42 + 2 * a, 30000);
    b.resize(352);
    write_bytes(dir.file("vast.nii"), b);
    write_bytes(dir.file("vast.nrrd"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 30000 30000 30000\nendian: little\nencoding: gzip\n\n");
    ReadOptions opt;
    opt.max_voxels = std::uint64_t(1) << 50;
    const std::string says = ": needs 108 TB for the volume (27000000000000 voxels as float), ";
    CHECK_THROWS_WITH(read_volume(dir.file("vast.nii"), opt), Catch::StartsWith(dir.file("vast.nii") + says) && Catch::EndsWith(" available"));
    CHECK_THROWS_WITH(read_volume(dir.file("vast.nrrd"), opt), Catch::StartsWith(dir.file("vast.nrrd") + says) && Catch::EndsWith(" available"));
    RawLayout raw;
    raw.dims[0] = raw.dims[1] = raw.dims[2] = 30000;
    opt.raw = &raw;
    CHECK_THROWS_WITH(read_volume(dir.file("vast.nii"), opt), Catch::StartsWith(dir.file("vast.nii") + says) && Catch::EndsWith(" available"));
}

TEST_CASE("the suggested iso: a scan's outer edge, a smooth field's zero level, else Otsu's threshold", "[io]")
{
    // Signed distances have no edge between background and object: their zero level.
    for (const char* name : {"ball", "torus", "genus2"}) {
        INFO(name);
        models::VolumeModel m;
        REQUIRE(models::make_volume_model(name, 41, 1, m));
        const VolumeStats s = volume_stats(m.volume, {});
        CHECK(s.suggested_by == IsoRule::zero_level);
        CHECK(s.suggested_iso == 0.0f);
    }
    // A scan: air's noise (0..10) around tissue (100..110) with one voxel of partial volume
    // between: the edge's mid value, about 55.
    models::VolumeModel ball = models::ball(41);
    models::SplitMix64 rng(7);
    Volume scan = ball.volume;
    for (float& x : scan.data) x = float(100 * std::clamp(0.5 + double(x), 0.0, 1.0) + 10 * rng.uniform());
    const VolumeStats s = volume_stats(scan, {});
    CHECK(s.suggested_by == IsoRule::outer_edge);
    CHECK(s.suggested_iso > 40.0f);
    CHECK(s.suggested_iso < 70.0f);
    // A smooth field that never crosses zero: Otsu's split.
    Volume shifted = ball.volume;
    for (float& x : shifted.data) x += 100;
    const VolumeStats t = volume_stats(shifted, {});
    CHECK(t.suggested_by == IsoRule::otsu);
    CHECK(t.suggested_iso == t.otsu);
    CHECK(std::string(describe(t.suggested_by)) == "no edge between background and object, no zero crossing: Otsu's threshold");
    // The same figures, to the bit, at 1 and 2 threads (a volume of two chunks of the passes).
    const Volume big = models::ball(101).volume;
    VolumeStats one, two;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = volume_stats(big);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        two = volume_stats(big);
    }
    CHECK(one.min == two.min);
    CHECK(one.max == two.max);
    CHECK(one.mean == two.mean);
    long double sum = 0;
    for (const float x : big.data) sum += x;
    CHECK(one.mean == Approx(double(sum / big.data.size())).epsilon(1e-12));
    CHECK(one.min == *std::min_element(big.data.begin(), big.data.end()));
    CHECK(one.max == *std::max_element(big.data.begin(), big.data.end()));
    CHECK(one.otsu == two.otsu);
    CHECK(one.suggested_iso == two.suggested_iso);
    CHECK(one.percentiles == two.percentiles);
    // The percentiles are the samples of rank round(p / 100 (n - 1)), exactly: against a sorted
    // copy, on the ball and on a volume of ties, a huge range and values packed near one end (many
    // in one bin of the selection's histogram).
    Volume odd = big;
    models::SplitMix64 rng5{5};
    for (float& x : odd.data) {
        const double u = rng5.uniform();
        x = u < 0.3 ? 7.0f : u < 0.31 ? -1e30f : u < 0.32 ? 3e30f : float(7 + 1e-3 * rng5.uniform());
    }
    for (const Volume* vol : {&big, static_cast<const Volume*>(&odd)}) {
        std::vector<float> sorted = vol->data;
        std::sort(sorted.begin(), sorted.end());
        const std::vector<double> ps = {0, 1, 5, 25, 50, 75, 95, 99, 100};
        const VolumeStats st = volume_stats(*vol, ps);
        REQUIRE(st.percentiles.size() == ps.size());
        for (std::size_t i = 0; i < ps.size(); ++i) {
            INFO("p" << ps[i]);
            CHECK(st.percentiles[i].second == sorted[std::size_t(std::llround(ps[i] / 100 * double(sorted.size() - 1)))]);
        }
    }
}

TEST_CASE("the suggested iso of a label map is the boundary between background and all labels, and a crop with no background is cautioned", "[io]")
{
    // Background 0 around three blocks labelled 3, 5 and 9, touching each other: the boundary
    // between background and every label is midway to the smallest label, 1.5, not a step between
    // labels.
    const Volume v = test::cube_volume(40, [](int i, int j, int k) {
        const bool block = i >= 8 && i < 32 && j >= 10 && j < 30 && k >= 10 && k < 30;
        return !block ? 0.0 : i < 16 ? 3.0 : i < 24 ? 5.0 : 9.0;
    });
    const VolumeStats s = volume_stats(v, {});
    CHECK(s.suggested_by == IsoRule::label_boundary);
    CHECK(s.suggested_iso == 1.5f);
    CHECK(s.caution.empty());
    CHECK(std::string(describe(s.suggested_by)) == "a label map: the boundary between the background and all labels");
    // Not a label map: the same with values that vary inside (a scan's tissue), or not whole numbers.
    Volume scan = v;
    models::SplitMix64 rng(3);
    for (float& x : scan.data)
        if (x > 0) x = float(100 + std::floor(20 * rng.uniform()));
    CHECK(volume_stats(scan, {}).suggested_by != IsoRule::label_boundary);
    Volume fractional = v;
    for (float& x : fractional.data)
        if (x > 0) x += 0.5f;
    CHECK(volume_stats(fractional, {}).suggested_by != IsoRule::label_boundary);
    // Only one label: a mask, not a map of labels; its edge rule still finds the boundary.
    Volume mask = v;
    for (float& x : mask.data) x = x > 0 ? 1.0f : 0.0f;
    CHECK(volume_stats(mask, {}).suggested_by != IsoRule::label_boundary);
    // A crop with no background: the inside-out ball (positive outside) crosses zero, but every
    // face sample lies above it, so its zero level runs along the grid's box: cautioned.
    Volume inverted = models::ball(41).volume;
    for (float& x : inverted.data) x = -x;
    const VolumeStats c = volume_stats(inverted, {});
    CHECK(c.suggested_by == IsoRule::zero_level);
    CHECK(c.border_inside == 1.0);
    CHECK(
        c.caution ==
        "no background around the object: 100% of the grid's face samples lie at or above the suggested iso 0, so its surface runs along the grid's box; give --iso");
    // The ball itself: no caution.
    CHECK(volume_stats(models::ball(41).volume, {}).caution.empty());
}
