#pragma once
//! \file huge_pages.hpp
//! \brief Buffers of several MiB in transparent huge pages: first writing them takes one page fault
//! per 2 MiB instead of one per 4 KiB (on a virtual machine whose faults cost about 8 us each, a
//! 2.2 MB arm trace zeroed in 0.3 ms instead of 4.4 ms).

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>

namespace grindforce::sim {

//! The size of a transparent huge page on x86-64 and arm64 with 4 KiB base pages [bytes].
inline constexpr std::size_t kHugePageBytes = std::size_t{1} << 21;

//! Asks the kernel to back the whole 2 MiB pages inside [data, data + bytes) with huge pages
//! (Linux's transparent huge pages in `madvise` mode), so that first writing a buffer of several MiB
//! takes one page fault per 2 MiB instead of one per 4 KiB; a hint only, nothing changes elsewhere.
void advise_huge_pages(const void* data, std::size_t bytes) noexcept;

//! A standard allocator whose blocks of at least kHugePageBytes are whole huge pages: aligned to
//! 2 MiB, rounded up to a multiple of it and advised (advise_huge_pages), so that every page of the
//! block can be a huge one. Smaller blocks come from operator new. Stateless: all instances are equal.
template <class T>
struct HugePageAllocator {
  //! The element type.
  using value_type = T;
  static_assert(alignof(T) <= alignof(std::max_align_t), "over-aligned types are not supported");

  //! A default allocator.
  HugePageAllocator() noexcept = default;
  //! The allocator of another element type (stateless, so nothing to copy).
  template <class U>
  explicit HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  //! Room for n elements; throws std::bad_array_new_length or std::bad_alloc.
  T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T) - kHugePageBytes) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePageBytes) return static_cast<T*>(::operator new(bytes));
    const std::size_t whole = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
    void* p = std::aligned_alloc(kHugePageBytes, whole);
    if (p == nullptr) throw std::bad_alloc();
    advise_huge_pages(p, whole);
    return static_cast<T*>(p);
  }
  //! Returns a block allocate(n) gave.
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePageBytes) {
      ::operator delete(p);
    } else {
      std::free(p);
    }
  }
  //! Always equal: any instance frees what another allocated.
  template <class U>
  friend bool operator==(const HugePageAllocator&, const HugePageAllocator<U>&) noexcept {
    return true;
  }
};

}  // namespace grindforce::sim
