// An allocator for the arrays a step reads at random, body by body (issue 5): at 10^6 bodies
// the host's states (112 MB) and the service's per-body scratch span some 40,000 pages of
// 4 KiB, far more than the TLB holds (Zen 5: 4,096 entries, 16 MB), so nearly every read of
// another body's state also walks the page table. Linux's transparent huge pages (2 MiB)
// cover them with a few hundred entries, but in its common `madvise` mode only memory advised
// so gets them. Measured on the 2-vCPU VM, 10^6 spheres on one thread: 53 -> 47.6 ms a step
// with the host's states here, 46 with the service's scratch too (docs/performance.md).
//
// An allocation of at least kHugePageBytes is aligned to it and advised MADV_HUGEPAGE (advice
// only: where transparent huge pages are off, or outside Linux, it is ordinary memory); a
// smaller one is an ordinary operator new. The memory comes from malloc (posix_memalign), so
// a heap statistic such as mallinfo2 counts it. Stateless: any two compare equal.
//
// A host embedding the service keeps its states in one:
//   std::vector<scatter::BodyState, scatter::HugePageAllocator<scatter::BodyState>> states;
//   service.collide(states, report);  // a span of them
#pragma once

#include <cstddef>
#include <limits>
#include <new>

namespace scatter {

inline constexpr std::size_t kHugePageBytes = std::size_t{1} << 21;

// `bytes` (> 0) aligned to max(alignment, kHugePageBytes if bytes >= kHugePageBytes); throws
// std::bad_alloc. Release with releaseHugePageBacked and the same arguments.
void* allocateHugePageBacked(std::size_t bytes, std::size_t alignment);
void releaseHugePageBacked(void* memory, std::size_t bytes, std::size_t alignment) noexcept;

template <class T>
class HugePageAllocator {
 public:
  using value_type = T;

  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  T* allocate(std::size_t count) {
    if (count > std::numeric_limits<std::size_t>::max() / sizeof(T))
      throw std::bad_array_new_length();
    return static_cast<T*>(allocateHugePageBacked(count * sizeof(T), alignof(T)));
  }
  void deallocate(T* memory, std::size_t count) noexcept {
    releaseHugePageBacked(memory, count * sizeof(T), alignof(T));
  }

  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace scatter
