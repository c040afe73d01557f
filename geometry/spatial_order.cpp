#include "geometry/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace scatter {
namespace {

constexpr int kBitsPerAxis = 21;  // three axes in one 64-bit key
constexpr double kCubesPerAxis = static_cast<double>(std::uint64_t{1} << kBitsPerAxis);

// The 21 low bits of x, two zero bits after each (bit i moves to bit 3 i).
std::uint64_t spreadBits(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

std::vector<int> spaceFillingOrder(std::span<const Vec3> positions, double cellSize) {
  if (!(cellSize > 0.0) || !std::isfinite(cellSize))
    throw std::invalid_argument("spaceFillingOrder: cellSize must be positive and finite, not " +
                                std::to_string(cellSize));
  if (positions.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("spaceFillingOrder: more bodies than an int numbers");
  const int n = static_cast<int>(positions.size());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const Vec3& p : positions)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  // The box's extent over the cube count, rounded up a little, keeps every coordinate below
  // 2^21 (the extent of finite positions is finite, though it may overflow to infinity: then
  // every finite body is in one cube, still a valid order).
  double cube = cellSize;
  if (lo.x() <= hi.x()) {
    const double extent = (hi - lo).maxCoeff();
    cube = std::max(cube, extent / (kCubesPerAxis - 2.0) * (1.0 + 1e-9));
  }
  // (key, id): the non-finite after every finite one, ties in id order.
  constexpr std::uint64_t kNonFinite = std::numeric_limits<std::uint64_t>::max();
  std::vector<std::pair<std::uint64_t, int>> keyed(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Vec3& p = positions[static_cast<std::size_t>(i)];
    std::uint64_t key = p.allFinite() ? 0 : kNonFinite;
    if (p.allFinite() && std::isfinite(cube))
      for (int axis = 0; axis < 3; ++axis) {
        // Below 2^21 - 2 by the choice of `cube`; the clamp only meets the division's rounding.
        const double c = std::floor((p[axis] - lo[axis]) / cube);
        const auto cell = static_cast<std::uint64_t>(std::clamp(c, 0.0, kCubesPerAxis - 1.0));
        key |= spreadBits(cell) << axis;
      }
    keyed[static_cast<std::size_t>(i)] = {key, i};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int> order(static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < keyed.size(); ++k) order[k] = keyed[k].second;
  return order;
}

}  // namespace scatter
