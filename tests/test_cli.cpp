// The homotex program end to end: the probe against the analytic ball, info on the MRI head, and
// bad input (one line, non-zero exit, no output file).
#include "bake/bake.h"
#include "consistency.h"
#include "core/box.h"
#include "core/fill.h"
#include "core/homotopy.h"
#include "core/image.h"
#include "core/mapping_analysis.h"
#include "core/smooth.h"
#include "core/volume_io.h"
#include "test_util.h"

#include <nifti2_io.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

using namespace homotex;
using homotex::test::BadInput;
using homotex::test::check_bad_input;
using homotex::test::count_lines;
using homotex::test::run_homotex;
using homotex::test::TempDir;

namespace {
std::vector<nlohmann::ordered_json> json_lines(const std::string& out)
{
    std::vector<nlohmann::ordered_json> v;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) v.push_back(nlohmann::ordered_json::parse(line));
    return v;
}

// The analytic mapping of a ball centred at c: N radial, W = (I - NN^T)/r at the point P.
Vec2 analytic_uv(const Vec3& P, const Vec3& c, const Box& box, double density, WallHit& hit, Vec2& S)
{
    const SurfaceFrame fr = test::ball_frame(c, (P - c).norm(), P - c);
    hit = wall_hit(box, P, fr.N);
    S = wall_ratios(box, hit, fr, density).S;
    return Vec2(homotopy(hit.w[0], S[0]), homotopy(hit.w[1], S[1]));
}

// Distance (in w) from w to the nearest turning point of h(., S), where h is not differentiable.
double distance_to_turn(double w, double S)
{
    double K = 1;
    if (homotopy_level(S, &K) == 0) return std::abs(w - 0.5);
    const double Su = S / K, t = (Su - 1) / 2, a = 1 / Su, b = a * (1 + t);
    const double x = w * K, k = std::floor(x);
    double u = x - k;
    if (std::fmod(k, 2.0) == 1.0) u = 1 - u;
    return std::min({u, 1 - u, std::abs(u - a), std::abs(u - b)}) / K;
}
}   // namespace

TEST_CASE("probe on a written ball agrees with the analytic ball mapping to 2e-3 in uv", "[cli]")
{
    TempDir dir("probe");
    const std::string ball = dir.file("ball.nii.gz");
    REQUIRE(run_homotex("models ball -o '" + ball + "'").exit_code == 0);
    std::string points;
    const std::vector<Vec3> dirs = fibonacci_sphere(400);
    for (const Vec3& d : dirs) {
        const Vec3 X = Vec3(50, 50, 50) + 33.0 * d;   // 3 mm outside: probe projects them
        points += std::to_string(X.x()) + " " + std::to_string(X.y()) + " " + std::to_string(X.z()) + "\n";
    }
    for (const double size : {5.0, 2.0}) {
        for (const bool given_box : {true, false}) {
            const std::string args = "probe '" + ball + "' --iso 0 --pattern-size " + std::to_string(size) + (given_box ? " --box 0,0,0,100,100,100" : "");
            const auto r = run_homotex(args, points);
            REQUIRE(r.exit_code == 0);
            Box box{Vec3(0, 0, 0), Vec3(100, 100, 100)};
            if (!given_box) {
                // stderr: "box x0,y0,z0,x1,y1,z1 (level-set bounds grown by one voxel)"
                REQUIRE(r.err.rfind("box ", 0) == 0);
                std::string nums = r.err.substr(4, r.err.find(' ', 4) - 4);
                for (char& ch : nums) ch = ch == ',' ? ' ' : ch;
                std::istringstream in(nums);
                in >> box.lo.x() >> box.lo.y() >> box.lo.z() >> box.hi.x() >> box.hi.y() >> box.hi.z();
                CHECK(box.lo.x() == Approx(50 - 29.989 - 1).margin(2e-3));
                CHECK(box.hi.z() == Approx(50 + 29.989 + 1).margin(2e-3));
            }
            const auto rows = json_lines(r.out);
            REQUIRE(rows.size() == dirs.size());
            int compared = 0;
            double worst = 0;
            for (const auto& j : rows) {
                REQUIRE(j.contains("uv"));
                const Vec3 P(j["p"][0], j["p"][1], j["p"][2]);
                WallHit hit;
                Vec2 S;
                const Vec2 uv = analytic_uv(P, Vec3(50, 50, 50), box, 1 / size, hit, S);
                CHECK(j["wall"].get<std::string>().size() == 2);
                if (j["wall"] != wall_name(hit)) continue;   // on a box edge the walls may differ
                // Away from turning points, where a tiny shift of w flips the direction of h.
                if (distance_to_turn(hit.w[0], S[0]) < 1e-3 || distance_to_turn(hit.w[1], S[1]) < 1e-3) continue;
                const Vec2 got(j["uv"][0], j["uv"][1]);
                worst = std::max(worst, (got - uv).cwiseAbs().maxCoeff());
                ++compared;
            }
            INFO("size " << size << (given_box ? " --box" : " default box") << ": worst " << worst << " over " << compared);
            CHECK(compared > 320);
            CHECK(worst < 2e-3);
        }
    }
}

TEST_CASE("probe prints the documented keys and reports points it cannot map", "[cli]")
{
    TempDir dir("keys");
    const std::string ball = dir.file("ball.nii");
    REQUIRE(run_homotex("models ball --size 41 -o '" + ball + "'").exit_code == 0);
    const auto r = run_homotex("probe '" + ball + "' --iso 0 --pattern-size 4 --box 5,5,5,35,35,35", "32 20 20\n# a comment\n\n20 20 20\n");
    REQUIRE(r.exit_code == 0);
    const auto rows = json_lines(r.out);
    REQUIRE(rows.size() == 2);
    std::vector<std::string> keys;
    for (auto it = rows[0].begin(); it != rows[0].end(); ++it) keys.push_back(it.key());
    CHECK(keys == std::vector<std::string>{"p", "n", "wall", "w", "S", "uv"});
    CHECK(rows[0]["wall"] == "+x");
    CHECK(rows[1].contains("error"));   // the centre of the ball: the gradient vanishes
    for (const char* mapping : {"envmap", "triplanar"}) {
        const auto m = run_homotex("probe '" + ball + "' --iso 0 --pattern-size 4 --mapping " + mapping, "32 20 20\n");
        CHECK(m.exit_code == 0);
        CHECK(json_lines(m.out).size() == 1);
    }
}

TEST_CASE("info on the MRI head", "[cli][mri]")
{
    const std::string head = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    if (!std::filesystem::exists(head)) FAIL("mricron-data is not installed (scripts/setup installs it)");
    const auto r = run_homotex("info '" + head + "'");
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("dims         181 x 217 x 181 (7109137 voxels)") != std::string::npos);
    CHECK(r.out.find("spacing      1 x 1 x 1") != std::string::npos);
    CHECK(r.out.find("range        0 .. 254") != std::string::npos);
    CHECK(r.out.find("suggested iso 35 (the sharpest edge between background and object: the outer surface)\n") !=
          std::string::npos);   // the skin (models/README.md)
}

TEST_CASE("the MRI head as NIfTI, as a DICOM series, as NRRD in RAS and in LPS, and as MetaImage bakes to the same asset", "[cli][mri][slow]")
{
    const std::string head = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    if (!std::filesystem::exists(head)) FAIL("mricron-data is not installed (scripts/setup installs it)");
    TempDir dir("formats");
    const Volume v = read_volume(head);
    write_nifti(dir.file("head.nii.gz"), v);
    write_nrrd(dir.file("head_ras.nrrd"), v, true);
    write_metaimage(dir.file("head.mha"), v, true);
    DicomWriteOptions dicom;
    dicom.modality = "MR";
    dicom.transfer_syntax = "jpeg-ls";
    write_dicom(dir.file("head_dicom"), v, dicom);
    // LPS, as 3D Slicer writes it: the directions and the origin with x and y negated.
    {
        std::ofstream raw(dir.file("head_lps.raw"), std::ios::binary);
        raw.write(reinterpret_cast<const char*>(v.data.data()), std::streamsize(v.data.size() * sizeof(float)));
        std::ostringstream h;
        h.precision(17);
        const Vec3 to_lps(-1, -1, 1);
        h << "NRRD0004\ntype: float\ndimension: 3\nspace: left-posterior-superior\nsizes: " << v.nx << " " << v.ny << " " << v.nz << "\nspace directions:";
        for (int a = 0; a < 3; ++a) {
            const Vec3 d = to_lps.cwiseProduct(v.axes.col(a) * v.spacing[a]);
            h << " (" << d.x() << "," << d.y() << "," << d.z() << ")";
        }
        const Vec3 o = to_lps.cwiseProduct(v.axes * v.origin);
        h << "\nspace origin: (" << o.x() << "," << o.y() << "," << o.z()
          << ")\nspace units: \"mm\" \"mm\" \"mm\"\nendian: little\nencoding: raw\ndata file: head_lps.raw\n\n";
        std::ofstream(dir.file("head_lps.nhdr")) << h.str();
    }
    REQUIRE(run_homotex("models skin --size 256 -o '" + dir.file("skin.png") + "'").exit_code == 0);
    std::vector<GltfScene> assets;
    for (const char* name : {"head.nii.gz", "head_dicom", "head_ras.nrrd", "head_lps.nhdr", "head.mha"}) {
        INFO(name);
        const std::string out = dir.file(std::string(name) + ".glb");
        const auto r = run_homotex("bake '" + dir.file(name) + "' --pattern '" + dir.file("skin.png") +
                                   "' --pattern-size 12 --max-triangles 30000 --max-texture 1024 -o '" + out + "'");
        REQUIRE(r.exit_code == 0);
        assets.push_back(read_gltf(out));
    }
    const GltfScene& ref = assets[0];
    for (std::size_t k = 1; k < assets.size(); ++k) {
        const GltfScene& a = assets[k];
        INFO(k);
        CHECK((a.world_to_gltf - ref.world_to_gltf).norm() < 1e-12);   // the same way up in a viewer
        CHECK((a.origin - ref.origin).norm() < 1e-9);
        REQUIRE(a.asset.parts.size() == ref.asset.parts.size());
        const Mesh &m = a.asset.parts[0], &n = ref.asset.parts[0];
        REQUIRE(m.positions.size() == n.positions.size());
        double far = 0;   // world units (mm)
        for (std::size_t i = 0; i < m.positions.size(); ++i) far = std::max(far, double(std::abs(m.positions[i] - n.positions[i])));
        CHECK(far * ref.metres_per_unit < 1e-6);
        CHECK(m.indices == n.indices);
        CHECK(m.uvs == n.uvs);
        REQUIRE(a.asset.textures.size() == ref.asset.textures.size());
        for (std::size_t t = 0; t < ref.asset.textures.size(); ++t) CHECK(a.asset.textures[t].pixels == ref.asset.textures[t].pixels);
    }
}

TEST_CASE("cmake --install puts homotex, its modules and its pages in a prefix, and the installed homotex loads its modules from there", "[cli]")
{
    TempDir dir("install");
    const std::string prefix = dir.file("prefix");
    REQUIRE(std::system(("'" HOMOTEX_CMAKE "' --install '" HOMOTEX_BINARY_DIR "' --prefix '" + prefix + "' > /dev/null").c_str()) == 0);
    for (const char* f : {"bin/homotex", "lib/homotex/libhomotex_oiio.so", "lib/homotex/libhomotex_dicom.so", "lib/homotex/libhomotex_vdb.so",
                          "share/doc/homotex/README.md", "share/doc/homotex/docs/cli.md"})
        CHECK(std::filesystem::exists(prefix + "/" + f));
    // The installed executable, away from the build tree: a DICOM series and a TIFF go through its
    // modules (a module that did not load is an error naming it).
    const std::string exe = "'" + prefix + "/bin/homotex' ";
    const std::string series = dir.file("ball") + "/", tiff = dir.file("checker.tif");
    CHECK(std::system((exe + "models ball --size 16 -o '" + series + "' > /dev/null").c_str()) == 0);
    CHECK(std::system((exe + "info '" + series + "' > '" + dir.file("info.txt") + "'").c_str()) == 0);
    CHECK(test::file_bytes(dir.file("info.txt")).find("format       DICOM series ") != std::string::npos);
    CHECK(std::system((exe + "models checker --size 32 -o '" + tiff + "' > /dev/null").c_str()) == 0);
    CHECK(std::system((exe + "pattern check '" + tiff + "' > /dev/null").c_str()) == 0);
}

TEST_CASE("bad input: one line naming the file, a non-zero exit, no output file", "[cli]")
{
    TempDir dir("badcli");
    const std::string ball = dir.file("ball.nii"), junk = dir.file("junk.png");
    REQUIRE(run_homotex("models ball --size 21 -o '" + ball + "'").exit_code == 0);
    {
        std::ofstream(junk) << "not an image";
        std::ofstream(dir.file("junk.nii")) << "not a volume";
        std::ofstream(dir.file("junk.vdb")) << "not a grid";
        std::filesystem::create_directories(dir.file("no_dicom"));
        std::ofstream(dir.file("no_dicom/readme.txt")) << "not DICOM";
    }
    {
        // dim[0] = 9 (byte 40): nifticlib prints "** ERROR: ... bad dim[0]" itself; the user sees one line.
        std::ifstream in(ball, std::ios::binary);
        std::string b((std::istreambuf_iterator<char>(in)), {});
        b[40] = 9, b[41] = 0;
        std::ofstream(dir.file("dim9.nii"), std::ios::binary) << b;
    }
    const std::string out = dir.file("out.png");
    const std::vector<BadInput> cases = {
        {"info '" + dir.file("nope.nii") + "'", "", dir.file("nope.nii") + ": no such file"},
        {"info '" + dir.file("dim9.nii") + "'", "", dir.file("dim9.nii") + ": not a readable NIfTI file (bad or truncated header)"},
        {"info '" + dir.file("junk.nii") + "'", "", dir.file("junk.nii") + ": truncated: 12 bytes"},
        {"info '" + dir.file("no_dicom") + "'", "", dir.file("no_dicom") + ": no DICOM image files in this folder or below it (1 file looked at)"},
        {"info '" + ball + "' --series 1.2.3", "", ball + ": --series 1.2.3: not DICOM"},
        {"info '" + dir.file("junk.vdb") + "'", "", dir.file("junk.vdb") + ": cannot read as OpenVDB: not a VDB file"},
        {"info '" + ball + "' --grid density", "", ball + ": --grid density: not an OpenVDB file"},
        {"info '" + ball + "' --raw-dims 2,2", "", "--raw-dims: expected 3 numbers"},
        {"info '" + ball + "' --raw-dims 40,40,40", "", ball + ": truncated: "},
        {"info '" + ball + "' --raw-dims 30,30,30", "", ball + ": size mismatch: "},
        {"info '" + ball + "' --max-voxels 1000", "", ball + ": dims 21x21x21 (9261 voxels) exceed the limit of 1000 voxels"},
        {"pattern fix '" + junk + "' -o '" + out + "'", "", junk + ": cannot read image"},
        {"pattern check '" + dir.file("none.png") + "'", "", dir.file("none.png") + ": no such file"},
        {"models ball --size 3 -o '" + dir.file("small.nii") + "'", "", "--size: volumes take 8 to 1024 samples per axis"},
        {"models ball -o '" + dir.file("ball.txt") + "'", "", dir.file("ball.txt") + ": volume models are written as .nii"},
        {"models teapot -o '" + out + "'", "", "teapot: unknown model"},
        {"models skin -o '" + dir.file("sub/dir/skin.png") + "'", "", dir.file("sub/dir/skin.png") + ": cannot write"},
        {"probe '" + ball + "' --iso 99 --pattern-size 5", "", ball + ": iso 99 is outside the data range"},
        {"probe '" + ball + "' --iso 0 --pattern-size 0", "", "--pattern-size: must be positive"},
        {"probe '" + ball + "' --iso 0 --pattern-size 5 --mapping uv", "", "--mapping: unknown mapping 'uv'"},
        {"probe '" + ball + "' --iso 0 --pattern-size 5 --box 1,2,3", "", "--box: expected 6 numbers"},
        {"probe '" + ball + "' --iso 0 --pattern-size 5 --box 0,0,0,-1,5,5", "", "--box: needs x1 > x0"},
        {"probe '" + ball + "' --iso 0 --pattern-size 5 --box 0,0,0,20,20,20", "1 2\n", "stdin line 1: expected three numbers"},
    };
    check_bad_input(cases, dir);
    // A good NRRD whose raw data file runs on past its samples: read without teem's warning.
    {
        std::ofstream(dir.file("long.raw"), std::ios::binary) << std::string(8 * 8 * 8 + 100, '\1');
        std::ofstream(dir.file("long.nhdr")) << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\ndata file: long.raw\n\n";
        const auto r = run_homotex("info '" + dir.file("long.nhdr") + "'");
        CHECK(r.exit_code == 0);
        CHECK(r.err.find("WARNING") == std::string::npos);   // teem's ("finished reading raw data, but file not at EOF")
        CHECK(r.err.find("homotex: warning: ") == 0);   // (homotex's own: a constant volume has no background)
    }
    // The edge-condition check fails (exit 3) on the ramp, which is not edge-compatible.
    REQUIRE(run_homotex("models ramp --size 64 -o '" + dir.file("ramp.png") + "'").exit_code == 0);
    const auto chk = run_homotex("pattern check '" + dir.file("ramp.png") + "'");
    CHECK(chk.exit_code == 3);
    CHECK(chk.out.find("max 1.0000 (255.0/255)") != std::string::npos);
    REQUIRE(run_homotex("pattern fix '" + dir.file("ramp.png") + "' -o '" + dir.file("fixed.png") + "'").exit_code == 0);
    CHECK(run_homotex("pattern check '" + dir.file("fixed.png") + "'").exit_code == 0);
}

TEST_CASE("extract --outer gives the head's skin as bake sees it: genus 0, the same triangles", "[cli][extract][mri]")
{
    TempDir dir("extract-outer");
    const std::string head = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz";
    const auto r = run_homotex("extract '" + head + "' --iso 35 --outer --keep largest -o '" + dir.file("skin.ply") + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    // bake --outer's extraction of the same volume (the demo's report): 370,928 triangles in the
    // largest of 2 components, genus 0; without --outer the largest has genus 332.
    CHECK(r.out.find("2 components, kept 1") != std::string::npos);
    CHECK(r.out.find("triangles 370928, components 1") != std::string::npos);
    CHECK(r.out.find("Euler characteristic 2, genus 0") != std::string::npos);
}

TEST_CASE("extract writes a closed mesh and reports it, bad input gets one line", "[cli][extract]")
{
    TempDir dir("extract");
    const std::string torus = dir.file("torus.nii.gz"), out = dir.file("torus.ply");
    REQUIRE(run_homotex("models torus --size 48 -o '" + torus + "'").exit_code == 0);
    const auto r = run_homotex("extract '" + torus + "' --iso 0 -o '" + out + "' --decimate 0.5 --check-self-intersections --threads 1");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(std::filesystem::exists(out));
    CHECK(r.out.find("boundary edges 0, non-manifold edges 0, non-manifold vertices 0, misoriented edges 0") != std::string::npos);
    CHECK(r.out.find("Euler characteristic 0, genus 1, self-intersections 0") != std::string::npos);
    CHECK(r.out.find("distance to the level set: max ") != std::string::npos);
    // The same bytes at 1 and 2 threads, and with the iso left to the suggestion (a signed
    // distance: its zero level).
    const std::string out2 = dir.file("torus2.ply");
    const auto r2 = run_homotex("extract '" + torus + "' -o '" + out2 + "' --decimate 0.5 --threads 2");
    REQUIRE(r2.exit_code == 0);
    CHECK(r2.out.find(": iso 0 (suggested: no edge between background and object: a smooth field's zero level), ") != std::string::npos);
    std::ifstream a(out, std::ios::binary), b(out2, std::ios::binary);
    const std::string ba((std::istreambuf_iterator<char>(a)), {}), bb((std::istreambuf_iterator<char>(b)), {});
    CHECK(ba == bb);
    // .glb: binary glTF (validated in test_export.cpp).
    REQUIRE(run_homotex("extract '" + torus + "' --iso 0 -o '" + dir.file("torus.glb") + "'").exit_code == 0);
    CHECK(!test::all_double_sided(dir.file("torus.glb")));   // closed
    std::ifstream g(dir.file("torus.glb"), std::ios::binary);
    char magic[4] = {};
    g.read(magic, 4);
    CHECK(std::string(magic, 4) == "glTF");

    const std::vector<BadInput> cases = {
        {"extract '" + torus + "' --iso 0 -o '" + dir.file("t.stl") + "'", dir.file("t.stl") + ": extract writes .ply, .obj or .glb"},
        {"extract '" + torus + "' --iso 99 -o '" + dir.file("t.ply") + "'", torus + ": iso 99 is outside the data range"},
        {"extract '" + torus + "' --iso 0 --keep some -o '" + dir.file("t.ply") + "'", "--keep: use all, largest or a triangle count"},
        {"extract '" + torus + "' --iso 0 --decimate 2 -o '" + dir.file("t.ply") + "'", "--decimate: must be in (0, 1]"},
        {"extract '" + dir.file("none.nii") + "' -o '" + dir.file("t.ply") + "'", dir.file("none.nii") + ": no such file"},
    };
    check_bad_input(cases, dir);
}

TEST_CASE("bake writes a validated glTF and its report, and the ramp's edges get a warning", "[cli][bake][slow]")
{
    TempDir dir("bake");
    const std::string ball = dir.file("ball.nii.gz"), ramp = dir.file("ramp.png"), out = dir.file("ball.glb"), report = dir.file("ball.json");
    REQUIRE(run_homotex("models ball --size 41 -o '" + ball + "'").exit_code == 0);
    REQUIRE(run_homotex("models ramp --size 128 -o '" + ramp + "'").exit_code == 0);
    // (Pattern size 2 on the ball of radius 16: the ratio of docs/mapping.md §7's ball, where the size holds.)
    const auto r = run_homotex("bake '" + ball + "' --iso 0 --pattern '" + ramp + "' --pattern-size 2 -o '" + out + "' --report '" + report +
                               "' --unlit --camera eye=20,-40,20:target=20,20,20:fov=35 --threads 1");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    // The ramp does not meet itself along the box edges: one warning line, and the bake goes on.
    CHECK(r.err.rfind("homotex: warning: " + ramp + ": bottom row and left column differ by up to 1 ", 0) == 0);
    CHECK(count_lines(r.err) == 1);
    CHECK(r.out.find("wrote " + out) != std::string::npos);
    test::check_validator_clean(out);
    std::ifstream in(report);
    const nlohmann::json j = nlohmann::json::parse(in);
    CHECK(j["parameters"]["pattern_size"] == 2.0);
    // The automatic texel: the page-filling size, within 64 texels per instance and the pattern's
    // own 128 pixels.
    CHECK(j["parameters"]["texel_size"].get<double>() >= 2.0 / 128 * (1 - 1e-9));
    CHECK(j["parameters"]["texel_size"].get<double>() <= 2.0 / 64 * (1 + 1e-9));
    CHECK(j["parameters"]["mapping"] == "homotopy");
    CHECK(j["mesh"]["closed_manifold"] == true);
    CHECK(j["atlas"]["pages"].size() == 1);
    CHECK(j["atlas"]["utilization"].get<double>() > 0.3);
    CHECK(j["texel_density"]["min"].get<double>() > 0.98);
    CHECK(j["texel_density"]["max"].get<double>() < 1.02);
    CHECK(j["seam_error_8bit"]["edges"].get<long>() > 100);
    CHECK(j["scale"]["area_median"].get<double>() == Approx(1).margin(0.05));
    for (const char* stage : {"read", "extract", "decimate", "atlas", "bake", "write", "total"}) CHECK(j["seconds"].contains(stage));
    // --fix-edges reconciles instead, and says so on stdout.
    const auto f = run_homotex("bake '" + ball + "' --iso 0 --pattern '" + ramp + "' --pattern-size 2 --fix-edges -o '" + dir.file("fixed.gltf") + "'");
    CHECK(f.exit_code == 0);
    CHECK(f.err.empty());
    CHECK(f.out.find("reconciled (--fix-edges)") != std::string::npos);
    CHECK(dir.count() == 7);   // ball, ramp, .glb, report, .gltf, .bin, one page
    // An atlas that would need more than 4 small pages at 64 texels per instance: the texel size
    // is raised, with a warning, until it fits.
    REQUIRE(run_homotex("models skin --size 64 -o '" + dir.file("skin.png") + "'").exit_code == 0);
    const auto w = run_homotex("bake '" + ball + "' --iso 0 --pattern '" + dir.file("skin.png") + "' --pattern-size 2 --max-texture 256 -o '" +
                               dir.file("small.glb") + "' --report '" + dir.file("small.json") + "'");
    INFO(w.err);
    REQUIRE(w.exit_code == 0);
    CHECK(w.err.rfind("homotex: warning: texel size raised to ", 0) == 0);
    CHECK(count_lines(w.err) == 1);
    std::ifstream sin(dir.file("small.json"));
    const nlohmann::json sj = nlohmann::json::parse(sin);
    CHECK(sj["atlas"]["pages"].size() <= 4);
    CHECK(sj["parameters"]["texel_size"].get<double>() > 2.0 / 64);
    // The same as .gltf: one image file per page (encoded side by side), each of its page's size,
    // and the same pixels as the .glb's.
    REQUIRE(sj["atlas"]["pages"].size() > 1);
    const auto wg = run_homotex("bake '" + ball + "' --iso 0 --pattern '" + dir.file("skin.png") + "' --pattern-size 2 --max-texture 256 -o '" +
                                dir.file("small.gltf") + "'");
    REQUIRE(wg.exit_code == 0);
    tinygltf::TinyGLTF loader;
    tinygltf::Model glb;
    std::string err, warn;
    REQUIRE(loader.LoadBinaryFromFile(&glb, &err, &warn, dir.file("small.glb")));
    REQUIRE(glb.images.size() == sj["atlas"]["pages"].size());
    for (std::size_t i = 0; i < glb.images.size(); ++i) {
        INFO("page " << i);
        const Image page = read_image(dir.file("small_" + std::to_string(i) + ".png"));
        CHECK(page.width == sj["atlas"]["pages"][i][0].get<int>());
        CHECK(page.height == sj["atlas"]["pages"][i][1].get<int>());
        CHECK(glb.images[i].width == page.width);
        CHECK(glb.images[i].height == page.height);
        // (tinygltf decodes to its own channel count: compare the page's channels.)
        const tinygltf::Image& gi = glb.images[i];
        REQUIRE(gi.component >= page.channels);
        REQUIRE(gi.image.size() == std::size_t(gi.component) * std::size_t(page.width) * std::size_t(page.height));
        std::size_t differ = 0;
        for (std::size_t px = 0; px < std::size_t(page.width) * std::size_t(page.height); ++px)
            for (int c = 0; c < page.channels; ++c)
                differ += int(gi.image[px * std::size_t(gi.component) + std::size_t(c)]) !=
                    int(std::lround(page.pixels[px * std::size_t(page.channels) + std::size_t(c)] * 255));
        CHECK(differ == 0);
    }
    // A .gltf whose name holds characters a URI reserves ("%", "#", "+", a space): its .bin and
    // pages are written under the plain name, referred to percent-encoded, and read back.
    const std::string odd = dir.file("odd %41#+ name.gltf");
    REQUIRE(run_homotex("bake '" + ball + "' --iso 0 --pattern '" + dir.file("skin.png") + "' --pattern-size 2 --max-texture 256 -o '" + odd + "'").exit_code ==
            0);
    CHECK(std::filesystem::exists(dir.file("odd %41#+ name.bin")));
    CHECK(std::filesystem::exists(dir.file("odd %41#+ name_0.png")));
    const GltfScene back = read_gltf(odd);
    CHECK(back.asset.parts.size() == sj["atlas"]["pages"].size());
    CHECK(back.asset.textures.size() == sj["atlas"]["pages"].size());
    // --center: the surface's centre at glTF's origin, the offset recorded; read back, the same
    // world positions.
    {
        const std::string centred = dir.file("centred.gltf");
        REQUIRE(run_homotex("bake '" + ball + "' --iso 0 --pattern '" + dir.file("skin.png") +
                            "' --pattern-size 2 --max-texture 256 --center --copyright 'CC BY 4.0 Someone' -o '" + centred + "'")
                    .exit_code == 0);
        const nlohmann::json cj = test::gltf_json(centred);
        // Named from the input, the provenance on the node too (Blender's custom properties).
        CHECK(cj["asset"]["copyright"] == "CC BY 4.0 Someone");
        CHECK(cj["scenes"][0]["name"] == "ball iso 0");
        CHECK(cj["nodes"][0]["name"] == "ball iso 0");
        CHECK(cj["meshes"][0]["name"] == "ball iso 0");
        CHECK(cj["materials"][0]["name"] == "ball iso 0 atlas 0");
        CHECK(cj["nodes"][0]["extras"]["homotex"]["source"] == ball);
        CHECK(cj["nodes"][0]["extras"]["homotex"]["version"] == cj["asset"]["generator"].get<std::string>().substr(8));   // "homotex X.Y.Z"
        CHECK(cj["nodes"][0]["extras"]["homotex"]["pattern_size"] == 2);
        CHECK(cj["nodes"][0]["extras"]["homotex"] == cj["asset"]["extras"]["homotex"]);
        const auto& origin = cj["asset"]["extras"]["world_to_gltf"]["origin"];
        REQUIRE(origin.size() == 3);
        Vec3 lo = Vec3::Constant(1e30), hi = -lo;
        for (const auto& prim : cj["meshes"][0]["primitives"]) {
            const auto& acc = cj["accessors"][prim["attributes"]["POSITION"].get<int>()];
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], acc["min"][k].get<double>()), hi[k] = std::max(hi[k], acc["max"][k].get<double>());
        }
        for (int k = 0; k < 3; ++k) CHECK(std::abs(lo[k] + hi[k]) < 1e-6);   // metres: centred to float precision
        const nlohmann::json pj = test::gltf_json(odd);
        for (int k = 0; k < 3; ++k) CHECK(pj["asset"]["extras"]["world_to_gltf"]["origin"][k].get<double>() == 0);
        const GltfScene c = read_gltf(centred), plain = read_gltf(odd);
        REQUIRE(c.asset.parts.size() == plain.asset.parts.size());
        double worst = 0;
        for (std::size_t i = 0; i < c.asset.parts.size(); ++i) {
            REQUIRE(c.asset.parts[i].positions.size() == plain.asset.parts[i].positions.size());
            for (std::size_t j = 0; j < c.asset.parts[i].positions.size(); ++j)
                worst = std::max(worst, double(std::abs(c.asset.parts[i].positions[j] - plain.asset.parts[i].positions[j])));
        }
        CHECK(worst < 1e-4);   // world units (mm): float32 metres, rounded around another origin
        CHECK(c.asset.textures.size() == plain.asset.textures.size());
    }
    // A closed surface: single-sided materials (viewers cull its inside).
    CHECK(!test::gltf_json(odd)["materials"].empty());
    CHECK(!test::all_double_sided(odd));
    const nlohmann::json oj = test::gltf_json(odd);   // (held: a loop over a temporary's member would read freed memory)
    for (const auto& m : oj["materials"]) CHECK(!m.value("doubleSided", false));
}

TEST_CASE("bake: bad input gets one line naming the problem, a non-zero exit and no output", "[cli][bake]")
{
    TempDir dir("badbake");
    const std::string ball = dir.file("ball.nii"), skin = dir.file("skin.png"), junk = dir.file("junk.png"), flat = dir.file("flat.raw");
    REQUIRE(run_homotex("models ball --size 21 -o '" + ball + "'").exit_code == 0);
    REQUIRE(run_homotex("models skin --size 64 -o '" + skin + "'").exit_code == 0);
    {
        std::ofstream(junk) << "not an image";
        std::ofstream f(flat, std::ios::binary);
        for (int i = 0; i < 8 * 8 * 8; ++i) f.put(char(7));
    }
    const std::string out = dir.file("out.glb");
    const std::string base = " --pattern '" + skin + "' --pattern-size 4 -o '" + out + "'";
    const std::vector<BadInput> cases = {
        {"bake '" + ball + "' --iso 0 --pattern '" + junk + "' --pattern-size 4 -o '" + out + "'", junk + ": cannot read image"},
        {"bake '" + ball + "' --iso 0 --pattern '" + dir.file("none.png") + "' --pattern-size 4 -o '" + out + "'", dir.file("none.png") + ": no such file"},
        {"bake '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 0 -o '" + out + "'", "--pattern-size: must be positive"},
        {"bake '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size -2 -o '" + out + "'", "--pattern-size: must be positive"},
        {"bake '" + ball + "' --iso 99" + base, ball + ": iso 99 is outside the data range"},
        {"bake '" + flat + "' --raw-dims 8,8,8 --iso 7 --inside less" + base, flat + ": no surface at iso 7"},
        {"bake '" + ball + "' --iso 0 --texel-size 0.0005 --max-texture 64" + base, ball + ": triangle "},
        {"bake '" + ball + "' --iso 0 --texel-size 0.05 --max-texture 64" + base, ball + ": the atlas needs more than 16 pages of 64 texels"},
        {"bake '" + ball + "' --iso 0 -o '" + dir.file("out.obj") + "' --pattern '" + skin + "' --pattern-size 4",
         dir.file("out.obj") + ": bake writes .glb or .gltf"},
        {"bake '" + ball + "' --iso 0 --camera eye=1,2,3" + base, "--camera: needs eye=x,y,z and target=x,y,z"},
        {"bake '" + ball + "' --iso 0 --camera eye=1,2:target=0,0,0" + base, "--camera eye: expected 3 numbers"},
        {"bake '" + ball + "' --iso 0 --up north" + base, "--up: 'north' is not an axis"},
        {"bake '" + ball + "' --iso 0 --units inch" + base, "--units: unknown unit 'inch'"},
        {"bake '" + ball + "' --iso 0 --mapping uv" + base, "--mapping: unknown mapping 'uv'"},
        {"bake '" + ball + "' --iso 0 --pattern-smooth -1" + base, "--pattern-smooth: must be auto or a width >= 0, got '-1'"},
        {"bake '" + ball + "' --iso 0 --pattern-smooth wide" + base, "--pattern-smooth: must be auto or a width >= 0, got 'wide'"},
        {"bake '" + ball + "' --iso 0 --surfaces inner" + base, "--surfaces: must be outer or all, got 'inner'"},
        {"bake '" + ball + "' --iso 0 --extract-supersample 9" + base, "--extract-supersample: must be auto or 1 .. 8, got '9'"},
        {"bake '" + ball + "' --iso 0 --max-texture 32" + base, "--max-texture: must be in 64 .. 16384"},
        {"bake '" + ball + "' --iso 0 -o '" + dir.file("sub/out.glb") + "' --pattern '" + skin + "' --pattern-size 4",
         dir.file("sub/out.glb") + ": cannot write: no folder " + dir.file("sub")},
    };
    check_bad_input(cases, dir);
}

TEST_CASE("bake on the MRI head, as the demo runs it (defaults only): valid, upright, life-sized, seamless, size kept", "[cli][bake][mri][slow]")
{
    TempDir dir("bakehead");
    const std::string head = std::string(HOMOTEX_MRI_DIR) + "/ch2.nii.gz", skin = dir.file("skin.png"), out = dir.file("head.glb"), rep = dir.file("head.json");
    REQUIRE(run_homotex("models skin -o '" + skin + "'").exit_code == 0);
    const auto r = run_homotex("bake '" + head + "' --pattern '" + skin + "' --pattern-size 12 -o '" + out + "' --report '" + rep + "'");
    INFO(r.out << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.empty());
    test::check_validator_clean(out);
    std::ifstream in(rep);
    const nlohmann::json j = nlohmann::json::parse(in);
    INFO(j.dump(1));
    // The outer skin only (the raw iso-surface has 1,125,646 triangles in 305 components, genus >
    // 300): closed, 370,960 triangles before the default decimation to 200,000.
    CHECK(j["parameters"]["surfaces"] == "outer");
    CHECK(j["mesh"]["closed_manifold"] == true);
    CHECK(j["mesh"]["extracted_triangles"] == 370960);
    CHECK(j["mesh"]["components"] == 2);
    CHECK(j["mesh"]["triangles"] == 200000);
    // The texel size fills the one page: more than 64 texels per instance, fewer than the
    // pattern's 512 pixels.
    CHECK(j["atlas"]["pages"].size() == 1);
    CHECK(j["atlas"]["pages"][0][1].get<int>() > 3000);
    CHECK(12 / j["parameters"]["texel_size"].get<double>() > 90);
    // --pattern-smooth auto: 24 mm, the smallest width that holds the bounds (README's table).
    CHECK(j["parameters"]["pattern_smooth"].get<double>() == 24);
    CHECK(j["size"]["preserved"] == true);
    CHECK(j["texel_density"]["min"].get<double>() > 0.98);
    CHECK(j["texel_density"]["max"].get<double>() < 1.02);
    // The acceptance on seams: median <= 1, p99 <= 8 (8-bit levels).
    CHECK(j["seam_error_8bit"]["median"].get<double>() <= 1);
    CHECK(j["seam_error_8bit"]["p99"].get<double>() <= 8);
    CHECK(j["scale"]["area_median"].get<double>() == Approx(1).margin(0.02));
    CHECK(j["scale"]["area_p5"].get<double>() > 0.65);
    CHECK(j["scale"]["area_p95"].get<double>() < 1.25);
    // Utilization: measured 0.632 (the acceptance asks for 0.6).
    CHECK(j["atlas"]["utilization"].get<double>() >= 0.6);
    // Upright and life-sized: the POSITION bounds in metres, +Y up (the crown), about 0.16 x 0.18 x 0.21 m.
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, warn;
    REQUIRE(loader.LoadBinaryFromFile(&model, &err, &warn, out));
    // Read back as written: one primitive per page, its vertices, triangles and texture as the report has them.
    REQUIRE(model.meshes.at(0).primitives.size() == 1);
    const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
    const tinygltf::Accessor& pos = model.accessors.at(std::size_t(prim.attributes.at("POSITION")));
    CHECK(pos.count == j["mesh"]["exported_vertices"].get<std::size_t>());
    CHECK(model.accessors.at(std::size_t(prim.indices)).count == 3 * j["mesh"]["triangles"].get<std::size_t>());
    CHECK(model.accessors.at(std::size_t(prim.attributes.at("TEXCOORD_0"))).count == pos.count);
    REQUIRE(model.images.size() == 1);
    CHECK(model.images[0].width == j["atlas"]["pages"][0][0].get<int>());
    CHECK(model.images[0].height == j["atlas"]["pages"][0][1].get<int>());
    CHECK(model.asset.extras.Get("homotex").Get("pattern_smooth").GetNumberAsDouble() == 24);
    CHECK(pos.maxValues[0] - pos.minValues[0] == Approx(0.16).margin(0.03));
    CHECK(pos.maxValues[1] - pos.minValues[1] == Approx(0.18).margin(0.03));
    CHECK(pos.maxValues[2] - pos.minValues[2] == Approx(0.21).margin(0.03));
    CHECK(pos.maxValues[1] > 0.05);   // the crown is up: superior z of the scanner is glTF +Y
    // Shading: no exported vertex normal more than 60 degrees from a face it belongs to (the caps
    // where the head meets the grid's border are split from the level set at the crease; before,
    // 11.6% of the decimated head's area, on the caps, had vertex normals against its faces).
    {
        const GltfScene back = read_gltf(out);
        std::size_t against = 0, corners = 0;
        for (const Mesh& part : back.asset.parts) {
            REQUIRE(part.normals.size() == part.positions.size());
            for (std::size_t t = 0; t < part.triangle_count(); ++t) {
                const std::uint32_t* c = &part.indices[3 * t];
                auto P = [&](std::uint32_t i) { return Vec3(part.positions[3 * i], part.positions[3 * i + 1], part.positions[3 * i + 2]); };
                const Vec3 fn = (P(c[1]) - P(c[0])).cross(P(c[2]) - P(c[0]));
                if (!(fn.squaredNorm() > 0)) continue;
                for (int k = 0; k < 3; ++k, ++corners) {
                    const Vec3 n(part.normals[3 * c[k]], part.normals[3 * c[k] + 1], part.normals[3 * c[k] + 2]);
                    against += n.dot(fn.normalized()) < 0.5 - 1e-4;
                }
            }
        }
        INFO(against << " of " << corners << " corners");
        CHECK(corners == 3 * j["mesh"]["triangles"].get<std::size_t>());
        CHECK(against == 0);
    }

    // The ray-cast reference against the asset as the rasterizer draws it, from the same camera
    // (the default view: the face). Acceptance: median <= 2, p95 <= 16 (8-bit), silhouettes out.
    // Measured: median 1, p95 4.
    const std::string rc = dir.file("rc.png"), rr = dir.file("rr.png");
    const auto rcr = run_homotex("raycast '" + head + "' --pattern '" + skin + "' --pattern-size 12 -o '" + rc + "'");
    INFO(rcr.out << rcr.err);
    REQUIRE(rcr.exit_code == 0);
    const auto rrr = run_homotex("render '" + out + "' -o '" + rr + "'");
    INFO(rrr.out << rrr.err);
    REQUIRE(rrr.exit_code == 0);
    auto camera_of = [](const std::string& text) { return text.substr(text.rfind("camera ")); };
    CHECK(camera_of(rcr.out) == camera_of(rrr.out));
    const auto cmp = run_homotex("compare '" + rc + "' '" + rr + "'");
    INFO(cmp.out << cmp.err);
    REQUIRE(cmp.exit_code == 0);
    std::smatch mm;
    REQUIRE(std::regex_search(cmp.out, mm, std::regex("compared ([0-9]+) pixels[\\s\\S]*median ([0-9.]+), p95 ([0-9.]+)")));
    CHECK(std::stol(mm[1]) > 40000);
    CHECK(std::stod(mm[2]) <= 2);
    CHECK(std::stod(mm[3]) <= 16);

    // Texel level: texels against the ray-caster at their surface points, and rays against the
    // texture at the mesh's nearest point (as on the models, test_render).
    const double iso = j["parameters"]["iso"].get<double>();
    const Volume filled = fill_cavities(read_volume(head), iso, Inside::greater);
    const Field f(filled);
    const LevelSet ls{f, iso, Inside::greater};
    const Volume smoothed = gaussian_smooth(filled, 24);
    const Field sf(smoothed);
    const GltfScene scene = read_gltf(out);
    REQUIRE(scene.world_frame);
    REQUIRE(scene.surface_box);
    MappingParams map;
    const auto& jb = j["parameters"]["box"];
    map.box = Box{Vec3(jb["lo"][0], jb["lo"][1], jb["lo"][2]), Vec3(jb["hi"][0], jb["hi"][1], jb["hi"][2])};
    map.density = 1.0 / 12;
    const Image pattern = bake_pattern(read_image(skin), j["parameters"]["texel_size"].get<double>(), 12);
    const Mat3 Ri = scene.world_to_gltf.inverse();
    const Camera cam = orbit_camera(*scene.surface_box, 0, 0, Ri * Vec3::UnitY(), Ri * Vec3::UnitZ());
    const test::Consistency k = test::check_consistency(scene, ls, &sf, map, pattern, cam, 3000);
    // The texel side on the texels as evaluated (--no-seam-solve: the solve moves those along the
    // seams by design; the same atlas and camera).
    {
        const std::string ev = dir.file("evaluated.glb");
        const auto re = run_homotex("bake '" + head + "' --pattern '" + skin + "' --pattern-size 12 --no-seam-solve -o '" + ev + "'");
        INFO(re.out << re.err);
        REQUIRE(re.exit_code == 0);
        const test::Consistency ke = test::check_consistency(read_gltf(ev), ls, &sf, map, pattern, cam, 3000);
        REQUIRE(ke.texel_vs_ray.size() > 1000);
        CHECK(test::percentile_of(ke.texel_vs_ray, 99) <= 0.51);
        // Measured 0.50 (8-bit rounding): the caps' texels, mapped with the face's plane as the
        // ray-caster maps the rays entering through the grid's border, agree too. (When cap texels
        // near the rim were projected onto the clamped field's extruded rim it was 19.6, at x = 90.5.)
        CHECK(test::percentile_of(ke.texel_vs_ray, 100) <= 1);
    }
    REQUIRE(k.ray_vs_texture.size() > 300);
    CHECK(test::percentile_of(k.ray_vs_texture, 50) <= 1.5);
    CHECK(test::percentile_of(k.ray_vs_texture, 90) <= 4.0);
}

TEST_CASE("raycast, render and compare: one view three ways, bad input gets one line", "[cli][render]")
{
    TempDir dir("render_cli");
    const std::string ball = dir.file("ball.nii.gz"), skin = dir.file("skin.png"), glb = dir.file("ball.glb"), rc = dir.file("rc.png"), rr = dir.file("rr.png");
    REQUIRE(run_homotex("models ball --size 41 -o '" + ball + "'").exit_code == 0);
    REQUIRE(run_homotex("models skin --size 128 -o '" + skin + "'").exit_code == 0);
    const std::string cam = "--camera eye=20,-60,30:target=20,20,20:up=0,0,1:fov=30";
    const auto b = run_homotex("bake '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 4 -o '" + glb + "' " + cam);
    INFO(b.out << b.err);
    REQUIRE(b.exit_code == 0);
    const auto r1 = run_homotex("raycast '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 4 -o '" + rc + "' --size 120x100 " + cam);
    INFO(r1.out << r1.err);
    REQUIRE(r1.exit_code == 0);
    // Without a view the renderer takes the asset's own camera: the one bake stored.
    const auto r2 = run_homotex("render '" + glb + "' -o '" + rr + "' --size 120x100");
    INFO(r2.out << r2.err);
    REQUIRE(r2.exit_code == 0);
    CHECK(r2.out.find("camera eye=20,-60,30:target=") != std::string::npos);
    const Image a = read_image(rc), c = read_image(rr);
    CHECK(a.width == 120);
    CHECK(a.height == 100);
    CHECK(a.channels == 4);
    const auto cmp = run_homotex("compare '" + rc + "' '" + rr + "' -o '" + dir.file("diff.png") + "'");
    INFO(cmp.out << cmp.err);
    REQUIRE(cmp.exit_code == 0);
    std::smatch mm;
    REQUIRE(std::regex_search(cmp.out, mm, std::regex("compared ([0-9]+) pixels[\\s\\S]*median ([0-9.]+), p95 ([0-9.]+)")));
    CHECK(std::stol(mm[1]) > 1500);
    CHECK(std::stod(mm[2]) <= 3);
    CHECK(std::filesystem::exists(dir.file("diff.png")));

    const std::string pat = " --pattern '" + skin + "' --pattern-size 4 -o '" + dir.file("x.png") + "'";
    const std::vector<BadInput> cases = {
        {"raycast '" + dir.file("none.nii") + "' --iso 0" + pat, dir.file("none.nii") + ": no such file"},
        {"raycast '" + ball + "' --iso 0" + pat + " --camera eye=0,0,0:target=0,0,0", "--camera: eye and target coincide"},
        {"raycast '" + ball + "' --iso 0" + pat + " --camera eye=0,0,1:target=0,0,0:up=0,0,1", "--camera: up must not be parallel to the view direction"},
        {"raycast '" + ball + "' --iso 0" + pat + " --camera eye=1,2:target=0,0,0", "--camera eye: expected 3 numbers separated by commas, got '1,2'"},
        {"raycast '" + ball + "' --iso 0" + pat + " --view 0,95", "--view: elevation must be in -90 .. 90 degrees"},
        {"raycast '" + ball + "' --iso 0" + pat + " --size 0x10", "--size: width and height must be whole numbers in 1 .. 16384, got '0x10'"},
        {"raycast '" + ball + "' --iso 0" + pat + " --mode splat", "--mode: use surface or paint, got 'splat'"},
        {"raycast '" + ball + "' --iso 0" + pat + " --shading phong", "--shading: use unlit or lambert, got 'phong'"},
        {"raycast '" + ball + "' --iso 99" + pat, ball + ": iso 99 is outside the data range"},
        {"render '" + dir.file("none.glb") + "' -o '" + dir.file("x.png") + "'", dir.file("none.glb") + ": no such file"},
        {"render '" + skin + "' -o '" + dir.file("x.png") + "'", skin + ": expected a .glb or .gltf file"},
        {"compare '" + rc + "' '" + dir.file("none.png") + "'", dir.file("none.png") + ": no such file"},
    };
    check_bad_input(cases, dir);
    // Images of different sizes.
    REQUIRE(run_homotex("models skin --size 64 -o '" + dir.file("small.png") + "'").exit_code == 0);
    const auto bad = run_homotex("compare '" + rc + "' '" + dir.file("small.png") + "'");
    CHECK(bad.exit_code != 0);
    CHECK(bad.err.find("the images differ in size (120x100 and 64x64)") != std::string::npos);
}

TEST_CASE("usage errors: one line naming what was wrong with the nearest valid word, exit 2, no output", "[cli]")
{
    TempDir dir("usage");
    const std::string ball = dir.file("ball.nii"), out = " -o '" + dir.file("x.glb") + "'";
    REQUIRE(run_homotex("models ball --size 21 -o '" + ball + "'").exit_code == 0);
    REQUIRE(run_homotex("models skin --size 32 -o '" + dir.file("skin.png") + "'").exit_code == 0);
    const std::string pat = " --pattern '" + dir.file("skin.png") + "'";
    const std::vector<BadInput> cases{
        // A typo in an option: named, with the option meant (not "--pattern-size is required").
        {"bake '" + ball + "'" + pat + " --patern-size 5" + out,
         "bake: unknown option --patern-size (did you mean --pattern-size?); see 'homotex bake --help'"},
        {"bake '" + ball + "'" + pat + " --pattern-size=5 --iso=0 --gutterr=2" + out, "bake: unknown option --gutterr (did you mean --gutter?)"},
        {"pattern check '" + dir.file("skin.png") + "' --tol 3", "pattern check: unknown option --tol (did you mean --tolerance?)"},
        {"render '" + ball + "' --verbose", "render: unknown option --verbose; see 'homotex render --help'"},
        // Commands: unknown ones named with the nearest, a missing one listed.
        {"bak '" + ball + "'", "unknown command 'bak' (did you mean 'bake'?); see 'homotex --help'"},
        {"xyzzy", "unknown command 'xyzzy'; see 'homotex --help'"},
        {"pattern chek x", "pattern: unknown command 'chek' (did you mean 'check'?)"},
        {"pattern", "pattern: a command is required (check, fix)"},
        {"", "a command is required (info, models, pattern, probe, extract, bake, raycast, render, compare)"},
        // Missing or malformed values: CLI11's words, on one line, with where the help is.
        {"bake '" + ball + "'" + pat + out, "bake: --pattern-size is required; see 'homotex bake --help'"},
        {"bake '" + ball + "'" + pat + " --pattern-size abc" + out, "bake: Could not convert: --pattern-size = abc"},
    };
    check_bad_input(cases, dir);
    for (const BadInput& c : cases) CHECK(run_homotex(c.args).exit_code == 2);
    // Help and version still print and succeed.
    const auto help = run_homotex("bake --help");
    CHECK(help.exit_code == 0);
    CHECK(help.out.find("--pattern-size") != std::string::npos);
    CHECK(run_homotex("--version").exit_code == 0);
}

TEST_CASE("out of memory: one line naming the input, exit 1, no output", "[cli][ulimit]")
{
    TempDir dir("oom");
    const std::string ball = dir.file("ball.nii"), skin = dir.file("skin.png"), out = dir.file("out.glb"), err = dir.file("err.txt");
    REQUIRE(run_homotex("models ball --size 41 -o '" + ball + "'").exit_code == 0);
    REQUIRE(run_homotex("models skin -o '" + skin + "'").exit_code == 0);
    // 300 MB of address space, where the bake needs 600 MB resident: its pages are refused by the
    // memory estimate before they are allocated.
    const std::string cmd = "ulimit -v 300000; '" + std::string(HOMOTEX_EXE) + "' bake '" + ball + "' --iso 0 --pattern '" + skin + "' --pattern-size 2 -o '" +
        out + "' 2>'" + err + "' >/dev/null";
    const int status = std::system(("/bin/sh -c \"" + cmd + "\"").c_str());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
    std::ifstream in(err);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    CHECK_THAT(text,
               Catch::StartsWith("homotex: " + ball + ": needs ") && Catch::Contains(" MB for the atlas's owner maps (") && Catch::EndsWith(" available\n"));
    CHECK(homotex::test::count_lines(text) == 1);
    CHECK(!std::filesystem::exists(out));
}

TEST_CASE("a surface too large for the memory: refused as Marching Cubes grows it and before decimation, one line, no output", "[cli][ulimit]")
{
    TempDir dir("oom_mesh");
    const std::string noise = dir.file("noise.nii"), out = dir.file("out.ply"), err = dir.file("err.txt");
    REQUIRE(run_homotex("models noise --size 100 -o '" + noise + "'").exit_code == 0);
    // White noise cut at its median: about 2.4 million triangles at the voxels, 9.1 million on
    // the grid of 2 samples a voxel that the automatic choice takes. Below, about 230 MB of the
    // address space is the process's own before the mesh (libraries, two threads' stacks).
    struct Case {
        const char* limit_kb;
        const char* args;
        const char* what;
    };
    const Case cases[] = {
        {"400000", "", " for the surface's mesh ("},
        {"450000", " --extract-supersample 1 --decimate 0.5", " for the decimation of 2401728 triangles, "},
    };
    for (const Case& c : cases) {
        const std::string cmd = "ulimit -v " + std::string(c.limit_kb) + "; '" + std::string(HOMOTEX_EXE) + "' extract '" + noise + "' --iso 127 --threads 2" +
            c.args + " -o '" + out + "' 2>'" + err + "' >/dev/null";
        const int status = std::system(("/bin/sh -c \"" + cmd + "\"").c_str());
        REQUIRE(WIFEXITED(status));
        CHECK(WEXITSTATUS(status) == 1);
        std::ifstream in(err);
        const std::string text((std::istreambuf_iterator<char>(in)), {});
        CHECK_THAT(text, Catch::StartsWith("homotex: " + noise + ": needs ") && Catch::Contains(c.what) && Catch::EndsWith(" available\n"));
        CHECK(homotex::test::count_lines(text) == 1);
        CHECK(!std::filesystem::exists(out));
    }
}

TEST_CASE("a 4-D NIfTI from the CLI: info --frame reads one frame, and without it the error counts the frames", "[cli]")
{
    TempDir dir("frame_cli");
    const std::int64_t dims[8] = {4, 5, 4, 3, 2, 1, 1, 1};
    nifti_image* nim = nifti_make_new_nim(dims, DT_UINT8, 1);
    REQUIRE(nim);
    for (std::int64_t i = 0; i < 120; ++i) static_cast<std::uint8_t*>(nim->data)[i] = std::uint8_t(i < 60 ? 7 : 200);   // frame 0: 7, frame 1: 200
    const std::string path = dir.file("series.nii");
    REQUIRE(nifti_set_filenames(nim, path.c_str(), 0, 1) == 0);
    nifti_image_write(nim);
    nifti_image_free(nim);
    const auto none = run_homotex("info '" + path + "'");
    CHECK(none.exit_code == 1);
    CHECK(none.err == "homotex: " + path + ": a 4-D volume of 2 frames: choose one with --frame 0 .. 1\n");
    const auto second = run_homotex("info '" + path + "' --frame 1");
    CHECK(second.exit_code == 0);
    CHECK(second.out.find("range        200 .. 200, mean 200\n") != std::string::npos);
    CHECK(second.out.find("\nformat       NIfTI-1, frame 1 of 2\n") != std::string::npos);
    CHECK(second.out.find("\norientation  ") != std::string::npos);
    const auto past = run_homotex("info '" + path + "' --frame 2");
    CHECK(past.exit_code == 1);
    CHECK(past.err == "homotex: " + path + ": --frame 2: the file has 2 frames (--frame 0 .. 1)\n");
}
