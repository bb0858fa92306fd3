// What the fuzz targets share: the input written to a file of this process's own (the readers take
// paths, as a user gives them), and the one outcome allowed besides success: InputError, the
// readers' one-line error. Anything else (a crash, a sanitizer report, another exception) is a
// finding. Sizes are bounded by ReadOptions so that a header cannot ask for more memory than the
// fuzzer's limit.
#pragma once

#include "core/error.h"
#include "core/volume_io.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace homotex::fuzz {

// A path in a folder of this process's own, with the given name (its extension picks the reader).
inline std::string temp_path(const std::string& name)
{
    static const std::filesystem::path dir = [] {
        std::filesystem::path d = std::filesystem::temp_directory_path() / ("homotex-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return (dir / name).string();
}

// data[0, size) written to temp_path(name); its path.
inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size)
{
    const std::string path = temp_path(name);
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
}

// f() with InputError as an expected outcome.
template <class F>
void expect_input_error_only(const F& f)
{
    try {
        f();
    } catch (const InputError&) {
    }
}

constexpr std::uint64_t max_voxels = std::uint64_t(1) << 22;   // 4 M samples: 16 MB of floats
constexpr std::size_t max_pixels = std::size_t(1) << 22;   // 4 M pixels: 64 MB as float RGBA

// The input written as `name` and read as a volume (its extension picks the reader), with
// max_voxels and, when given, a raw layout.
inline void read_volume_input(const std::string& name, const std::uint8_t* data, std::size_t size, const RawLayout* raw = nullptr)
{
    const std::string path = write_input(name, data, size);
    ReadOptions opt;
    opt.max_voxels = max_voxels;
    opt.raw = raw;
    expect_input_error_only([&] { read_volume(path, opt); });
}

// A format with a text header that names its data file (NRRD, MetaImage): the input read as the
// attached file `attached`, then, after writing the input's last 64 bytes as detached.raw beside
// it, as the header-only file `detached`, so both layouts are reached.
inline void read_attached_and_detached(const std::string& attached, const std::string& detached, const std::uint8_t* data, std::size_t size)
{
    read_volume_input(attached, data, size);
    const std::size_t tail = size < 64 ? size : 64;
    write_input("detached.raw", data + size - tail, tail);
    read_volume_input(detached, data, size);
}

}   // namespace homotex::fuzz
