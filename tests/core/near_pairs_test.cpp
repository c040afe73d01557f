// Pass 1 of the collision service (core/near_pairs.h): keepNearPairs keeps exactly the pairs
// that boxesOverlap and relativeDistanceTest [1]-[2] pass, in order, and counts the box's, on
// every instruction path, for random pairs, pairs at the last bit of each test, NaN and
// infinity, and every count from 0 to 9 (the lanes' tail).
#include "core/near_pairs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "geometry/relative_distance_test.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

using testing::Random;

struct Case {
  std::vector<InertialSphere> spheres;
  std::vector<BodyPair> pairs;
  // Adds two spheres and lists them as a pair.
  void add(const Vec3& ca, double ra, const Vec3& cb, double rb) {
    const int i = static_cast<int>(spheres.size());
    spheres.push_back({ca, ra});
    spheres.push_back({cb, rb});
    pairs.emplace_back(i, i + 1);
  }
};

// The scalar tests, pair by pair: what keepNearPairs must give.
std::vector<BodyPair> expectedNear(const Case& c, std::size_t count, bool boxTest,
                                   bool distanceTest, std::uint64_t& pastBox) {
  std::vector<BodyPair> out;
  pastBox = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const InertialSphere &a = c.spheres[c.pairs[k].first], &b = c.spheres[c.pairs[k].second];
    const bool box = !boxTest || boxesOverlap(a.center, a.radius, b.center, b.radius);
    const bool close =
        !distanceTest || relativeDistanceTest(a.center, a.radius, b.center, b.radius);
    pastBox += box;
    if (box && close) out.push_back(c.pairs[k]);
  }
  return out;
}

// Every path and switch setting on pairs [0, count); the kept pairs are appended after what
// `near` held. Returns how many the scalar tests keep with both tests on.
std::size_t expectSameAsScalar(const Case& c, std::size_t count) {
  std::size_t keptBoth = 0;
  for (BatchInstructions use : kEveryBatchPath)
    for (int mask = 0; mask < 4; ++mask) {
      const bool boxTest = (mask & 1) != 0, distanceTest = (mask & 2) != 0;
      std::uint64_t pastBox = 0;
      const std::vector<BodyPair> expected = expectedNear(c, count, boxTest, distanceTest, pastBox);
      if (mask == 3) keptBoth = expected.size();
      std::vector<BodyPair> near = {{-1, -2}};
      const std::span<const BodyPair> pairs(c.pairs.data(), count);
      const std::uint64_t got =
          keepNearPairs(pairs, c.spheres.data(), boxTest, distanceTest, near, use);
      SCOPED_TRACE(::testing::Message() << batchInstructionsName(use) << ", box " << boxTest
                                        << ", distance " << distanceTest << ", count " << count);
      EXPECT_EQ(got, pastBox);
      EXPECT_EQ(near.size(), expected.size() + 1);
      if (near.size() != expected.size() + 1) continue;
      EXPECT_EQ(near[0], BodyPair(-1, -2)) << "what `near` held is kept";
      for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(near[k + 1], expected[k]) << k;
    }
  return keptBoth;
}

TEST(NearPairs, RandomPairsAsTheScalarTests) {
  Random rng(8101);
  Case c;
  for (int k = 0; k < 3000; ++k) {
    const double ra = rng.uniform(0.01, 0.2), rb = rng.uniform(0.01, 0.2);
    const Vec3 ca = rng.inBox(50.0);
    // Separations about the reach: all four outcomes of (box, sphere) occur.
    c.add(ca, ra, ca + rng.inBall(1.8 * (ra + rb)), rb);
  }
  const std::size_t kept = expectSameAsScalar(c, c.pairs.size());
  EXPECT_GT(kept, 500u);
  EXPECT_LT(kept, 2500u);
  std::uint64_t pastBox = 0;
  const std::size_t boxOnly = expectedNear(c, c.pairs.size(), true, false, pastBox).size();
  EXPECT_GT(boxOnly, kept + 200) << "boxes that pass where the spheres do not";
}

// Separations at the last bit of each test: |R| at the rounded reach and the doubles beside
// it (where the order of R.R's sum decides), one axis at the box's reach (1 + 2^-40) times
// the reach and beside it, far from the origin as well.
TEST(NearPairs, EdgesOfBothTestsAsTheScalarTests) {
  Random rng(8102);
  Case c;
  for (int k = 0; k < 2000; ++k) {
    const double ra = rng.uniform(0.01, 0.2), rb = rng.uniform(0.01, 0.2);
    const double reach = ra + rb;
    const Vec3 ca = rng.inBox(k % 2 == 0 ? 1.0 : 1e5);
    const Vec3 direction = rng.unitVector();
    for (double t : {std::nextafter(reach, 0.0), reach, std::nextafter(reach, 1.0)})
      c.add(ca, ra, ca + t * direction, rb);
    const double boxReach = reach * (1.0 + kBoxSlack);
    for (double t : {std::nextafter(boxReach, 0.0), boxReach, std::nextafter(boxReach, 1.0)}) {
      Vec3 offset = Vec3::Zero();
      offset[k % 3] = (k % 4 < 2 ? t : -t);
      c.add(ca, ra, ca + offset, rb);
    }
  }
  expectSameAsScalar(c, c.pairs.size());
}

TEST(NearPairs, NonFiniteSpheresAsTheScalarTests) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Case c;
  for (double bad : {nan, inf, -inf})
    for (int field = 0; field < 4; ++field)
      for (int side = 0; side < 2; ++side) {
        Vec3 ca(0.0, 0.0, 0.0), cb(0.05, 0.0, 0.0);
        double ra = 0.1, rb = 0.1;
        Vec3& center = side == 0 ? ca : cb;
        double& radius = side == 0 ? ra : rb;
        if (field < 3)
          center[field] = bad;
        else
          radius = bad;
        c.add(ca, ra, cb, rb);
      }
  expectSameAsScalar(c, c.pairs.size());
}

// Counts 0 to 9 over alternating near and far pairs: every tail length of the four-pair steps.
TEST(NearPairs, EveryTailLength) {
  Case c;
  for (int k = 0; k < 9; ++k)
    c.add(Vec3(10.0 * k, 0.0, 0.0), 0.1, Vec3(10.0 * k + (k % 2 == 0 ? 0.15 : 0.25), 0.0, 0.0), 0.1);
  for (std::size_t count = 0; count <= 9; ++count)
    EXPECT_EQ(expectSameAsScalar(c, count), (count + 1) / 2) << count;
}

}  // namespace
}  // namespace scatter
