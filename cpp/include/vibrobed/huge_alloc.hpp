#pragma once
// Allocator for the engine's big per-disk arrays: large blocks are 2 MiB aligned and advised as
// transparent huge pages, which removes most TLB misses of the random accesses of an event loop
// over millions of disks. Small blocks are 64-byte (cache line) aligned.
#include <cstddef>
#include <cstdlib>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace vibrobed {

template <class T>
struct HugeAlloc {
  using value_type = T;
  HugeAlloc() noexcept = default;
  template <class U>
  HugeAlloc(const HugeAlloc<U>&) noexcept {}
  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    constexpr std::size_t kHuge = std::size_t{2} << 20;
    void* p = nullptr;
    if (bytes >= 2 * kHuge) {
      const std::size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
      if (posix_memalign(&p, kHuge, rounded) != 0) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
      madvise(p, rounded, MADV_HUGEPAGE);
#endif
    } else {
      // Cache-line aligned, so a 64-byte disk record never straddles two lines.
      if (posix_memalign(&p, 64, bytes ? bytes : 64) != 0) throw std::bad_alloc();
    }
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) noexcept { std::free(p); }
  template <class U>
  bool operator==(const HugeAlloc<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const HugeAlloc<U>&) const noexcept { return false; }
};

}  // namespace vibrobed
