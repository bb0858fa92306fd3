// Errors in two tiers (see docs/architecture in README):
//  - InputError: bad input or I/O. Its message is one line, "FILE: what is wrong", for the user.
//  - HOMOTEX_CHECK: a programmer bug. Prints the condition and values, then aborts.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace homotex {

// Thrown for bad input files, bad parameters and failed I/O. what() is the whole line shown to the
// user; it names the file (or the parameter) first.
class InputError : public std::runtime_error {
public:
    explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
    InputError(const std::string& file, const std::string& problem) : std::runtime_error(file + ": " + problem) {}
};

// The first line of a library's error message (OpenImageIO and tinygltf stack one line per layer;
// the first says what), trailing spaces cut: what an InputError quotes.
inline std::string one_line(const std::string& s)
{
    std::string t = s.substr(0, s.find_first_of("\r\n"));
    while (!t.empty() && t.back() == ' ') t.pop_back();
    return t.empty() ? "unknown error" : t;
}

namespace detail {
[[noreturn]] inline void check_failed(const char* cond, const char* file, int line, const std::string& msg)
{
    std::fprintf(stderr, "homotex: internal error: %s:%d: check failed: %s %s\n", file, line, cond, msg.c_str());
    std::abort();
}
}   // namespace detail

}   // namespace homotex

#define HOMOTEX_CHECK(cond, msg)                                                                                                                               \
    do {                                                                                                                                                       \
        if (!(cond)) ::homotex::detail::check_failed(#cond, __FILE__, __LINE__, (msg));                                                                        \
    } while (0)
