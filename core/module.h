// Loading homotex's own plug-in modules (libhomotex_*.so): the libraries with a large start-up
// cost (OpenImageIO's 260 shared libraries, GDCM's DICOM dictionary) are linked into a module that
// is loaded with dlopen the first time a command needs it, so that every other command starts in
// milliseconds (docs/measurements.md, start-up).
#pragma once

#include "core/error.h"

#include <cstddef>
#include <mutex>
#include <string>

namespace homotex {

// The module `name` (e.g. "libhomotex_oiio.so"), from beside the executable's tree
// (<bin>/../lib/homotex/, where the build and the install put it), else wherever the dynamic loader
// finds it, and its C symbol `symbol`: a function returning the module's table of functions.
// Returns that table, or nullptr with *why set (the loader's first line, or "is not this homotex's"
// when the symbol is missing or the table's first member, its ABI stamp, differs from `abi`).
const void* load_module(const char* name, const char* symbol, std::size_t abi, std::string* why);

// The table of Module's module, loaded the first time it is asked for (load_module); throws
// InputError naming `path` ("<needs>, whose module did not load: <why>") when it cannot be.
template <class Module>
const Module& module_table(const std::string& path, const char* name, const char* symbol, std::size_t abi, const char* needs)
{
    static std::once_flag once;
    static const Module* module = nullptr;
    static std::string why;
    std::call_once(once, [&] { module = static_cast<const Module*>(load_module(name, symbol, abi, &why)); });
    if (!module) throw InputError(path, std::string(needs) + ", whose module did not load: " + why);
    return *module;
}

}   // namespace homotex
