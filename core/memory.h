// Memory estimates before the large allocations (the volume, its padded and smoothed copies, the
// mesh, the pages, a pattern's pixels): a need past what the machine can give is refused with one
// line naming it, instead of dying of bad_alloc or of the kernel's out-of-memory killer midway.
#pragma once

#include <cstdint>
#include <string>

namespace homotex {

// Bytes this process can still allocate without swapping: the kernel's MemAvailable
// (/proc/meminfo), lowered to what the process's memory cgroup (v2 or v1; its inactive page
// cache counted as room) still allows and to its address-space limit (RLIMIT_AS less the address
// space in use). Read afresh at every call; where none of these can be read, the largest uint64.
std::uint64_t available_memory();

// "9.6 GB", "512 MB", "40 kB", "12 bytes" (decimal units, 2 significant digits past 10).
std::string byte_text(std::uint64_t bytes);

// Throws InputError(source, "needs 9.6 GB for WHAT, 7.9 GB available") when `bytes` exceed
// `available` (by default available_memory()).
void check_memory(const std::string& source, std::uint64_t bytes, const std::string& what, std::uint64_t available = available_memory());

}   // namespace homotex
