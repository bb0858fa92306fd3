// Helpers shared by the tests: a scratch folder per test case, running the CLI.
#pragma once

#include <filesystem>
#include <string>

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
// Runs the homotex executable with the given arguments (a shell-quoted string) and optional stdin.
RunResult run_homotex(const std::string& args, const std::string& stdin_text = "");

}  // namespace homotex::test
