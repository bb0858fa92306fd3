#include "core/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace homotex {

void advise_huge_pages(const void* p, std::size_t bytes)
{
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t lo = (a + kHugePage - 1) / kHugePage * kHugePage, hi = (a + bytes) / kHugePage * kHugePage;
    if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);   // advice only: failure changes nothing
}

}   // namespace homotex
