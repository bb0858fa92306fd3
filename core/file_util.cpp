#include "core/file_util.h"

#include "core/error.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <fcntl.h>
#include <system_error>
#include <unistd.h>

namespace homotex {

bool ends_with_ci(const std::string& s, const std::string& suffix)
{
    if (suffix.size() > s.size()) return false;
    return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                      [](char a, char b) { return std::tolower((unsigned char)a) == std::tolower((unsigned char)b); });
}

std::string name_stem(const std::string& path)
{
    const std::string name = std::filesystem::path(path).filename().string();
    return name.substr(0, name.find('.'));
}

std::string temp_path_for(const std::string& target)
{
    static std::atomic<int> counter{0};
    namespace fs = std::filesystem;
    fs::path p(target);
    const std::string name = p.filename().string(), stem = name_stem(target), ext = name.substr(stem.size());
    std::string tmp = "." + stem + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ext;
    return (p.parent_path() / tmp).string();
}

void check_output_folder(const std::string& target)
{
    std::string t = target;
    while (t.size() > 1 && t.back() == '/') t.pop_back();   // (a folder to write: its parent must exist)
    const std::filesystem::path dir = std::filesystem::path(t).parent_path();
    std::error_code ec;
    if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) throw InputError(target, "cannot write: no folder " + dir.string());
}

void write_atomically(const std::string& target, const std::function<void(const std::string&)>& write)
{
    const std::string tmp = temp_path_for(target);
    try {
        write(tmp);
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove_all(tmp, ec);   // (a folder too: a DICOM series)
        throw;
    }
    std::error_code ec;
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
        std::filesystem::remove_all(tmp, ec);   // (a folder too: a DICOM series)
        throw InputError(target, "cannot write: " + ec.message());
    }
}

QuietStderr::QuietStderr()
{
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, 2);
    if (null >= 0) ::close(null);
}

QuietStderr::~QuietStderr()
{
    std::fflush(stderr);
    if (saved_ >= 0) ::dup2(saved_, 2), ::close(saved_);
}

}   // namespace homotex
