#include "core/huge_page_allocator.h"

#include <cstdlib>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace scatter {

void* allocateHugePageBacked(std::size_t bytes, std::size_t alignment) {
  if (bytes < kHugePageBytes) return ::operator new(bytes, std::align_val_t(alignment));
  void* memory = nullptr;
  const std::size_t aligned = alignment > kHugePageBytes ? alignment : kHugePageBytes;
  if (posix_memalign(&memory, aligned, bytes) != 0) throw std::bad_alloc();
#if defined(MADV_HUGEPAGE)
  // Advice: where it is refused (transparent huge pages off) the memory is still good. It
  // applies to pages faulted in after it: memory this large is mostly a fresh mmap (always
  // above glibc's largest mmap threshold, 32 MiB); heap memory malloc reuses keeps the small
  // pages it has until the kernel's khugepaged collapses them.
  (void)madvise(memory, bytes, MADV_HUGEPAGE);
#endif
  return memory;
}

void releaseHugePageBacked(void* memory, std::size_t bytes, std::size_t alignment) noexcept {
  if (bytes < kHugePageBytes)
    ::operator delete(memory, std::align_val_t(alignment));
  else
    std::free(memory);
}

}  // namespace scatter
