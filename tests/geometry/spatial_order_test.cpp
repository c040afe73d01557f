// spaceFillingOrder (geometry/spatial_order.h): a permutation; the bodies of a cube together
// in id order and the cubes in Morton order (checked against an oracle that compares Morton
// keys without forming them); bodies near in space near in the new numbering; non-finite
// positions last; bad cube sizes refused.
#include "geometry/spatial_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

bool isPermutation(const std::vector<int>& order, std::size_t n) {
  if (order.size() != n) return false;
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < n; ++k)
    if (sorted[k] != static_cast<int>(k)) return false;
  return true;
}

// Morton order of two cells without interleaving bits: the axis whose coordinates differ in
// the highest bit decides; between axes that differ in the same highest bit, the higher axis
// (z over y over x), whose bit sits higher in an interleaved key.
bool mortonLess(const std::array<std::uint64_t, 3>& a, const std::array<std::uint64_t, 3>& b) {
  int decisive = 0;
  int highestBit = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const int bit = std::bit_width(a[axis] ^ b[axis]);
    if (bit > 0 && bit >= highestBit) {
      highestBit = bit;
      decisive = axis;
    }
  }
  return a[decisive] < b[decisive];
}

std::array<std::uint64_t, 3> cellOf(const Vec3& p, const Vec3& lo, double cube) {
  std::array<std::uint64_t, 3> c{};
  for (int axis = 0; axis < 3; ++axis)
    c[axis] = static_cast<std::uint64_t>(std::floor((p[axis] - lo[axis]) / cube));
  return c;
}

TEST(SpaceFillingOrder, CubesComeTogetherInMortonOrderAndIdsInOrderWithinACube) {
  testing::Random random(41);
  std::vector<Vec3> positions(4000);
  for (Vec3& p : positions)
    p = Vec3(random.uniform(-3.0, 5.0), random.uniform(10.0, 12.0), random.uniform(-1.0, 0.0));
  const double cube = 0.25;
  const std::vector<int> order = spaceFillingOrder(positions, cube);
  ASSERT_TRUE(isPermutation(order, positions.size()));
  Vec3 lo = positions[0];
  for (const Vec3& p : positions) lo = lo.cwiseMin(p);
  for (std::size_t k = 1; k < order.size(); ++k) {
    const auto a = cellOf(positions[order[k - 1]], lo, cube);
    const auto b = cellOf(positions[order[k]], lo, cube);
    if (a == b)
      EXPECT_LT(order[k - 1], order[k]) << "position " << k;
    else
      EXPECT_TRUE(mortonLess(a, b)) << "position " << k;
  }
}

// What the order is for: the two bodies of a near pair get numbers close together, where a
// random numbering puts them a third of the cloud apart on average.
TEST(SpaceFillingOrder, NearBodiesGetNearNumbers) {
  testing::Random random(7);
  const int n = 20000;
  std::vector<Vec3> positions(n);
  for (Vec3& p : positions) p = Vec3(random.uniform(0, 1), random.uniform(0, 1), random.uniform(0, 1));
  const double reach = 0.02;
  const std::vector<int> order = spaceFillingOrder(positions, reach);
  std::vector<int> rank(n);
  for (int k = 0; k < n; ++k) rank[order[k]] = k;
  // The pairs within `reach`, by a sweep along x.
  std::vector<int> byX(n);
  std::iota(byX.begin(), byX.end(), 0);
  std::sort(byX.begin(), byX.end(), [&](int a, int b) { return positions[a].x() < positions[b].x(); });
  double gapBefore = 0.0, gapAfter = 0.0;
  long pairs = 0;
  std::vector<long> gaps;
  for (int u = 0; u < n; ++u)
    for (int v = u + 1; v < n && positions[byX[v]].x() - positions[byX[u]].x() < reach; ++v) {
      const int a = byX[u], b = byX[v];
      if ((positions[a] - positions[b]).norm() >= reach) continue;
      ++pairs;
      gapBefore += std::abs(a - b);
      gapAfter += std::abs(rank[a] - rank[b]);
      gaps.push_back(std::abs(rank[a] - rank[b]));
    }
  ASSERT_GT(pairs, 1000);
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  EXPECT_GT(gapBefore / pairs, 0.25 * n);  // the generator's numbering: random
  EXPECT_LT(gaps[gaps.size() / 2], 0.01 * n) << "median gap";
  EXPECT_LT(gapAfter / pairs, 0.1 * n) << "mean gap";
}

TEST(SpaceFillingOrder, NonFinitePositionsComeLastInIdOrder) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec3> positions = {Vec3(1, 1, 1), Vec3(nan, 0, 0), Vec3(0, 0, 0),
                                       Vec3(0, inf, 0), Vec3(0.5, 0.5, 0.5), Vec3(0, 0, -inf)};
  const std::vector<int> order = spaceFillingOrder(positions, 0.1);
  ASSERT_TRUE(isPermutation(order, positions.size()));
  EXPECT_EQ(order[3], 1);
  EXPECT_EQ(order[4], 3);
  EXPECT_EQ(order[5], 5);
  EXPECT_EQ(order[0], 2);  // the lowest corner's cube first
}

TEST(SpaceFillingOrder, DegenerateCloudsKeepIdOrder) {
  EXPECT_TRUE(spaceFillingOrder({}, 1.0).empty());
  const std::vector<Vec3> same(5, Vec3(3, -2, 1e6));
  EXPECT_EQ(spaceFillingOrder(same, 1e-3), (std::vector<int>{0, 1, 2, 3, 4}));
  const std::vector<Vec3> allNan(3, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(spaceFillingOrder(allNan, 1.0), (std::vector<int>{0, 1, 2}));
}

// A box far wider than 2^21 cubes: the cube grows, and the order is still a permutation in
// which the two far ends stay apart; an extent that overflows puts every body in one cube.
TEST(SpaceFillingOrder, WideBoxesStillGiveAnOrder) {
  std::vector<Vec3> positions = {Vec3(1e9, 0, 0), Vec3(0, 0, 0), Vec3(1e9 - 1, 0, 0),
                                 Vec3(1, 0, 0)};
  const std::vector<int> order = spaceFillingOrder(positions, 1e-3);
  ASSERT_TRUE(isPermutation(order, positions.size()));
  EXPECT_EQ(order, (std::vector<int>{1, 3, 0, 2}));  // the cube grew to ~477 m
  const std::vector<Vec3> huge = {Vec3(1e308, 0, 0), Vec3(-1e308, 0, 0), Vec3(0, 0, 0)};
  EXPECT_EQ(spaceFillingOrder(huge, 1.0), (std::vector<int>{0, 1, 2}));
}

TEST(SpaceFillingOrder, RefusesACubeThatIsNotAPositiveLength) {
  const std::vector<Vec3> positions(2, Vec3::Zero());
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()})
    EXPECT_THROW(spaceFillingOrder(positions, bad), std::invalid_argument) << bad;
}

}  // namespace
}  // namespace scatter
