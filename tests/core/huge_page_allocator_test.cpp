// The allocator for arrays read at random (core/huge_page_allocator.h): small allocations are
// ordinary and keep their type's alignment, large ones are aligned to a huge page and, where
// Linux offers transparent huge pages, advised for them; a vector with it grows across the
// threshold intact.
#include "core/huge_page_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "core/body_state.h"

namespace scatter {
namespace {

struct alignas(64) Line {
  double values[8];
};

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

TEST(HugePageAllocator, SmallAllocationsKeepTheirTypesAlignment) {
  HugePageAllocator<Line> allocator;
  for (std::size_t count : {1u, 3u, 1000u}) {
    Line* lines = allocator.allocate(count);
    EXPECT_EQ(address(lines) % alignof(Line), 0u) << count;
    for (std::size_t i = 0; i < count; ++i) lines[i].values[7] = static_cast<double>(i);
    for (std::size_t i = 0; i < count; ++i) EXPECT_EQ(lines[i].values[7], static_cast<double>(i));
    allocator.deallocate(lines, count);
  }
}

TEST(HugePageAllocator, LargeAllocationsStartOnAHugePage) {
  HugePageAllocator<double> allocator;
  for (std::size_t bytes : {kHugePageBytes, kHugePageBytes + 8, 5 * kHugePageBytes + 4096}) {
    const std::size_t count = bytes / sizeof(double);
    double* values = allocator.allocate(count);
    EXPECT_EQ(address(values) % kHugePageBytes, 0u) << bytes;
    for (std::size_t i = 0; i < count; i += 509) values[i] = 0.5 * static_cast<double>(i);
    values[count - 1] = -1.0;
    for (std::size_t i = 0; i + 1 < count; i += 509) ASSERT_EQ(values[i], 0.5 * static_cast<double>(i));
    EXPECT_EQ(values[count - 1], -1.0);
    allocator.deallocate(values, count);
  }
}

// The kernel's mode for transparent huge pages ("always", "madvise", "never"), or "" where it
// has none.
std::string transparentHugePageMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(in, line)) return "";
  const std::size_t open = line.find('['), close = line.find(']');
  return open == std::string::npos || close == std::string::npos
             ? ""
             : line.substr(open + 1, close - open - 1);
}

// The THPeligible line of /proc/self/smaps for the mapping holding `p`: 1 where the kernel may
// back it with huge pages (in "madvise" mode only if it was advised so), or -1 if not found.
int hugePageEligible(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream range(line);
    if (range >> std::hex >> begin >> dash >> end && dash == '-' &&
        line.find(':') > line.find(' ')) {
      inside = begin <= address(p) && address(p) < end;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return std::stoi(line.substr(12));
  }
  return -1;
}

TEST(HugePageAllocator, LargeAllocationsAreAdvisedForHugePages) {
  const std::string mode = transparentHugePageMode();
  if (mode != "always" && mode != "madvise")
    GTEST_SKIP() << "transparent huge pages are '" << mode << "' here";
  HugePageAllocator<BodyState> allocator;
  const std::size_t count = 4 * kHugePageBytes / sizeof(BodyState);
  BodyState* states = allocator.allocate(count);
  EXPECT_EQ(hugePageEligible(states), 1) << "mode " << mode;
  allocator.deallocate(states, count);
}

TEST(HugePageAllocator, AVectorGrowsAcrossTheThresholdIntact) {
  std::vector<std::uint64_t, HugePageAllocator<std::uint64_t>> values;
  const std::size_t count = 3 * kHugePageBytes / sizeof(std::uint64_t);
  for (std::size_t i = 0; i < count; ++i) values.push_back(i * 2654435761u);
  for (std::size_t i = 0; i < count; i += 97) ASSERT_EQ(values[i], i * 2654435761u);
  EXPECT_EQ(address(values.data()) % kHugePageBytes, 0u);
  values.resize(10);
  values.shrink_to_fit();  // back below the threshold: an ordinary allocation
  EXPECT_EQ(values[9], std::uint64_t{9} * 2654435761u);
}

TEST(HugePageAllocator, ACountPastTheAddressSpaceThrows) {
  HugePageAllocator<BodyState> allocator;
  EXPECT_THROW(allocator.allocate(std::numeric_limits<std::size_t>::max() / sizeof(BodyState) + 1),
               std::bad_array_new_length);
  EXPECT_THROW(allocator.allocate(std::numeric_limits<std::size_t>::max() / sizeof(BodyState)),
               std::bad_alloc);
}

TEST(HugePageAllocator, AnyTwoCompareEqual) {
  EXPECT_TRUE(HugePageAllocator<int>() == HugePageAllocator<double>());
  EXPECT_FALSE(HugePageAllocator<int>() != HugePageAllocator<int>());
}

}  // namespace
}  // namespace scatter
