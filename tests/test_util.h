// Helpers shared by the tests: a scratch folder per test case, running the CLI.
#pragma once

#include "core/frame.h"
#include "core/volume_io.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace homotex::test {

// A fresh empty folder under the system temp dir, removed when the object dies.
struct TempDir {
    std::filesystem::path path;
    explicit TempDir(const std::string& tag);
    ~TempDir();
    std::string file(const std::string& name) const { return (path / name).string(); }
    // Names of the files in the folder (to assert nothing was left behind).
    std::size_t count() const;
};

struct RunResult {
    int exit_code = 0;
    std::string out, err;
};
// The analytic frame of a ball of radius r centred at c, at the surface point in direction n:
// N = n / |n|, W = (I - N N^T) / r.
inline SurfaceFrame ball_frame(const Vec3& c, double r, const Vec3& n)
{
    const Vec3 N = n.normalized();
    SurfaceFrame fr;
    fr.P = c + r * N;
    fr.N = N;
    fr.W = (Mat3::Identity() - N * N.transpose()) / r;
    tangent_basis(N, fr.T1, fr.T2);
    fr.dN1 = fr.W * fr.T1;
    fr.dN2 = fr.W * fr.T2;
    return fr;
}

// An n x n x n volume at unit spacing from the origin, sample (i, j, k) = f(i, j, k).
template <class F>
Volume cube_volume(int n, F&& f)
{
    Volume v;
    v.nx = v.ny = v.nz = n;
    v.data.resize(v.size());
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) v.data[v.index(i, j, k)] = float(f(i, j, k));
    return v;
}

// Runs the homotex executable with the given arguments (a shell-quoted string) and optional stdin.
RunResult run_homotex(const std::string& args, const std::string& stdin_text = "");

// A file's bytes (empty when it cannot be read).
std::string file_bytes(const std::string& path);
// read_volume's InputError line for `path`, or "no error" when it reads.
std::string read_error(const std::string& path, const ReadOptions& opt = {});

// Whether a shared library whose file name contains `name` is loaded in this process.
bool library_loaded(const std::string& name);
// What `ldd` lists for the homotex executable (the libraries its start-up loads).
std::string homotex_libraries();

// Lines in a text (its newlines).
int count_lines(const std::string& s);

// A command that must fail: its arguments, optional stdin, and the start of stderr after "homotex: ".
struct BadInput {
    std::string args, stdin_text, expect;
    BadInput(std::string a, std::string e) : args(std::move(a)), expect(std::move(e)) {}
    BadInput(std::string a, std::string in, std::string e) : args(std::move(a)), stdin_text(std::move(in)), expect(std::move(e)) {}
};

// Each case fails with one line starting "homotex: " + expect, a non-zero exit, and leaves the
// folder as it was (no output, no temporary).
void check_bad_input(const std::vector<BadInput>& cases, const TempDir& dir);

// A .gltf file's JSON, or a .glb's JSON chunk.
nlohmann::json gltf_json(const std::string& file);

// Whether every material of the asset is double-sided (false when it has none).
bool all_double_sided(const std::string& file);

// The Khronos glTF validator's report for a file: {"errors":..,"warnings":..,"messages":[..]}.
nlohmann::json validate_gltf(const std::string& file);

// The validator finds no errors and no warnings in the file (its report shown when it does).
// Without Node.js at configure time: skipped with a warning, or a failure where the environment
// has HOMOTEX_REQUIRE_VALIDATOR (.ci/run).
void check_validator_clean(const std::string& file);

}   // namespace homotex::test
