// Atomic output files: write to a temporary name beside the target, rename when complete, so a
// failed run never leaves a half-written output behind.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace homotex {

// A path's file name up to its first dot: "ch2" for "data/ch2.nii.gz".
std::string name_stem(const std::string& path);

// A temporary path in the same folder as `target`, keeping its extension(s) (".nii.gz" stays
// ".nii.gz", because some writers choose the format by the name).
std::string temp_path_for(const std::string& target);

// Calls write(tmp) and renames tmp to target if it returns normally; removes tmp and rethrows if
// it throws. Throws InputError naming target when the rename fails.
void write_atomically(const std::string& target, const std::function<void(const std::string& tmp)>& write);

// Throws InputError(target, "cannot write: no folder DIR") when target's folder does not exist, so a
// command can refuse before it starts work.
void check_output_folder(const std::string& target);

bool ends_with_ci(const std::string& s, const std::string& suffix);

// While alive, the process's stderr (fd 2) goes to /dev/null: for the calls into libraries that
// print their own lines (nifticlib's "** ERROR", teem's warnings, libtiff's) before they return
// the error homotex reports in one line. Not for threads that print meanwhile.
class QuietStderr {
public:
    QuietStderr();
    ~QuietStderr();
    QuietStderr(const QuietStderr&) = delete;
    QuietStderr& operator=(const QuietStderr&) = delete;

private:
    int saved_ = -1;
};

}   // namespace homotex
