#include "core/module.h"

#include "core/error.h"

#include <dlfcn.h>

#include <filesystem>

namespace homotex {

const void* load_module(const char* name, const char* symbol, std::size_t abi, std::string* why)
{
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    void* h = nullptr;
    if (!ec) h = ::dlopen((exe.parent_path() / ".." / "lib" / "homotex" / name).c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) h = ::dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char* e = ::dlerror();
        *why = e ? one_line(e) : std::string("not found");
        return nullptr;
    }
    // Every module's table starts with its ABI stamp (a std::size_t).
    auto api = reinterpret_cast<const std::size_t* (*)()>(::dlsym(h, symbol));
    if (!api || *api() != abi) {
        *why = std::string(name) + " is not this homotex's";
        return nullptr;
    }
    return api();
}

}   // namespace homotex
