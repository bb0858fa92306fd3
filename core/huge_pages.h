// Transparent huge pages for large, freshly written buffers. On this project's VM a page fault
// (first touch of a fresh 4 KiB page) costs about 3 us, so writing 100 MB of new output costs
// 0.3 s in the kernel alone; in 2 MiB pages it is 512 times fewer faults. Both helpers only
// advise the kernel (madvise MADV_HUGEPAGE): where transparent huge pages are off, nothing changes.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>

namespace homotex {

inline constexpr std::size_t kHugePage = std::size_t(2) << 20;

// Advises the 2 MiB-aligned part of [p, p + bytes).
void advise_huge_pages(const void* p, std::size_t bytes);

// reserve(n), then advise the reserved storage: for a vector about to be filled once.
template <class Vector>
void reserve_huge(Vector& v, std::size_t n)
{
    v.reserve(n);
    advise_huge_pages(v.data(), v.capacity() * sizeof(typename Vector::value_type));
}

// An allocator whose blocks of 1 MiB or more are 2 MiB-aligned and advised, for buffers that grow
// block by block (each block is then huge pages from its first byte).
template <class T>
struct HugePageAllocator {
    using value_type = T;
    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) noexcept
    {
    }
    T* allocate(std::size_t n)
    {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < (std::size_t(1) << 20)) return static_cast<T*>(::operator new(bytes));
        const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        void* p = std::aligned_alloc(kHugePage, rounded);
        if (!p) throw std::bad_alloc();
        advise_huge_pages(p, rounded);
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) noexcept
    {
        if (n * sizeof(T) < (std::size_t(1) << 20))
            ::operator delete(p);
        else
            std::free(p);
    }
    template <class U>
    bool operator==(const HugePageAllocator<U>&) const noexcept
    {
        return true;
    }
};

}   // namespace homotex
