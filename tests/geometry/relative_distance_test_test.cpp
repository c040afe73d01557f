// Stage 1 of the decision hierarchy, the relative distance test (model.md [1]-[2]):
// the pair may touch only if R.R <= (r_A + r_B)^2 with R = c_A - c_B. Touching counts.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/relative_distance_test.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

// Exactly representable 3-4-5 geometry: |R| = 5 exactly, so "touching" is exact in doubles.
TEST(RelativeDistanceTest, TouchingExactlyPasses) {
  EXPECT_TRUE(relativeDistanceTest(Vec3(3, 4, 0), 2.0, Vec3(0, 0, 0), 3.0));   // [2] with equality
  EXPECT_TRUE(relativeDistanceTest(Vec3(0, 0, 0), 3.0, Vec3(3, 4, 0), 2.0));   // symmetric
  EXPECT_TRUE(relativeDistanceTest(Vec3(0, 0, -5), 4.5, Vec3(0, 0, 0), 0.5));  // along one axis
}

TEST(RelativeDistanceTest, JustApartIsRejected) {
  // One ulp less reach than the exact touching distance 5.
  EXPECT_FALSE(relativeDistanceTest(Vec3(3, 4, 0), 0.0, Vec3(0, 0, 0), std::nextafter(5.0, 0.0)));
  EXPECT_FALSE(relativeDistanceTest(Vec3(3, 4, 0), 2.0, Vec3(0, 0, 0), 3.0 - 1e-15));  // reach 5 - 1 ulp
  // One ulp more separation.
  EXPECT_FALSE(relativeDistanceTest(Vec3(std::nextafter(5.0, 6.0), 0, 0), 2.0, Vec3::Zero(), 3.0));
  // Just closer passes.
  EXPECT_TRUE(relativeDistanceTest(Vec3(std::nextafter(5.0, 0.0), 0, 0), 2.0, Vec3::Zero(), 3.0));
}

TEST(RelativeDistanceTest, ZeroSeparationAlwaysPasses) {
  const Vec3 c(1.25, -7.5, 3.0);
  EXPECT_TRUE(relativeDistanceTest(c, 1e-300, c, 1e-300));
  EXPECT_TRUE(relativeDistanceTest(c, 1.0, c, 0.0));
  EXPECT_TRUE(relativeDistanceTest(Vec3::Zero(), 0.0, Vec3::Zero(), 0.0));  // points coincide
}

TEST(RelativeDistanceTest, FarApartIsRejected) {
  EXPECT_FALSE(relativeDistanceTest(Vec3(10, 0, 0), 1.0, Vec3::Zero(), 1.0));
  EXPECT_FALSE(relativeDistanceTest(Vec3(0, 0, 0), 1.0, Vec3(1.5, 1.5, 1.5), 1.0));  // |R| = 2.598
}

// The test must agree with the exact sphere-sphere predicate |R| <= r_A + r_B away from ties,
// and the batch form must give the scalar answer for every entry.
TEST(RelativeDistanceTest, RandomAgreesWithDistancePredicateAndBatch) {
  testing::Random rng(20240601);
  const int n = 20000;
  std::vector<double> ax(n), ay(n), az(n), ar(n), bx(n), by(n), bz(n), br(n);
  std::vector<unsigned char> pass(n);
  int passes = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 a = rng.inBox(5.0), b = a + rng.inBall(4.0);
    ax[i] = a.x(), ay[i] = a.y(), az[i] = a.z(), bx[i] = b.x(), by[i] = b.y(), bz[i] = b.z();
    ar[i] = rng.uniform(0.01, 2.0);
    br[i] = rng.uniform(0.01, 2.0);
  }
  relativeDistanceTestBatch(n, ax.data(), ay.data(), az.data(), ar.data(), bx.data(), by.data(),
                            bz.data(), br.data(), pass.data());
  for (int i = 0; i < n; ++i) {
    const Vec3 a(ax[i], ay[i], az[i]), b(bx[i], by[i], bz[i]);
    const bool scalar = relativeDistanceTest(a, ar[i], b, br[i]);
    ASSERT_EQ(scalar, pass[i] == 1) << "batch differs from scalar at " << i;
    const double gap = (a - b).norm() - (ar[i] + br[i]);
    if (std::abs(gap) > 1e-12) ASSERT_EQ(scalar, gap < 0.0) << "entry " << i << " gap " << gap;
    passes += scalar;
  }
  // Both outcomes were exercised.
  EXPECT_GT(passes, n / 10);
  EXPECT_LT(passes, n - n / 10);
}

}  // namespace
}  // namespace scatter
