// Stage 1 of the decision hierarchy, the relative distance test (model.md [1]-[2]):
// the pair may touch only if R.R <= (r_A + r_B)^2 with R = c_A - c_B. Touching counts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "geometry/prefilter_batch.h"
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
  for (BatchInstructions use : kEveryBatchPath) {
    relativeDistanceTestBatch(n, ax.data(), ay.data(), az.data(), ar.data(), bx.data(),
                              by.data(), bz.data(), br.data(), pass.data(), use);
    passes = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3 a(ax[i], ay[i], az[i]), b(bx[i], by[i], bz[i]);
      const bool scalar = relativeDistanceTest(a, ar[i], b, br[i]);
      ASSERT_EQ(scalar, pass[i] == 1) << "batch differs from scalar at " << i;
      const double gap = (a - b).norm() - (ar[i] + br[i]);
      if (std::abs(gap) > 1e-12) ASSERT_EQ(scalar, gap < 0.0) << "entry " << i << " gap " << gap;
      passes += scalar;
    }
  }
  // Both outcomes were exercised.
  EXPECT_GT(passes, n / 10);
  EXPECT_LT(passes, n - n / 10);
}

// The batch at the edge of [2], where one rounding differently would flip the verdict
// (touching exactly and one ulp either side, along each axis and turned), with NaN and
// infinity in each field, and every count from 0 to 9 (four lanes and the one-at-a-time tail):
// the one-pair verdict for every entry, on both instruction paths, nothing written past the
// count.
TEST(RelativeDistanceTest, BatchAtTheEdgeNonFiniteAndEveryCount) {
  testing::Random rng(20261218);
  std::vector<double> ax, ay, az, ar, bx, by, bz, br;
  const auto add = [&](const Vec3& a, double ra, const Vec3& b, double rb) {
    ax.push_back(a.x()), ay.push_back(a.y()), az.push_back(a.z()), ar.push_back(ra);
    bx.push_back(b.x()), by.push_back(b.y()), bz.push_back(b.z()), br.push_back(rb);
  };
  for (int k = 0; k < 300; ++k) {
    const Vec3 dir = k < 3 ? Vec3(Vec3::Unit(k)) : rng.unitVector();
    const double ra = rng.uniform(0.01, 1.0), rb = rng.uniform(0.01, 1.0);
    const double touch = ra + rb;
    const Vec3 a = rng.inBox(100.0);
    for (double d : {std::nextafter(touch, 0.0), touch, std::nextafter(touch, 1e300)})
      add(a, ra, a + d * dir, rb);
  }
  // Reach set to the rounded |R| and the doubles beside it, at random separations: R.R and
  // reach^2 within an ulp or two of each other, where the order of R.R's sum decides.
  for (int k = 0; k < 3000; ++k) {
    const Vec3 a = rng.inBox(10.0), b = a + rng.inBall(3.0);
    const double distance = std::sqrt((a - b).squaredNorm());
    for (double reach : {std::nextafter(distance, 0.0), distance, std::nextafter(distance, 1e300)})
      add(a, 0.5 * reach, b, 0.5 * reach);  // the halves add back to reach exactly
  }
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (int field = 0; field < 8; ++field)
    for (double x : bad) {
      add(Vec3(0.1, 0.2, 0.3), 0.5, Vec3(0.4, 0.1, 0.2), 0.5);
      std::vector<double>* fields[8] = {&ax, &ay, &az, &ar, &bx, &by, &bz, &br};
      fields[field]->back() = x;
    }
  const int total = static_cast<int>(ax.size());
  int passedAll = 0;
  for (int count : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, total}) {
    for (BatchInstructions use : kEveryBatchPath) {
      std::vector<unsigned char> pass(static_cast<std::size_t>(count) + 8, 7);
      relativeDistanceTestBatch(count, ax.data(), ay.data(), az.data(), ar.data(), bx.data(),
                                by.data(), bz.data(), br.data(), pass.data(), use);
      int passed = 0;
      for (int i = 0; i < count; ++i) {
        const bool expected = relativeDistanceTest(Vec3(ax[i], ay[i], az[i]), ar[i],
                                                   Vec3(bx[i], by[i], bz[i]), br[i]);
        ASSERT_EQ(pass[i], expected ? 1 : 0) << "entry " << i << " of " << count;
        passed += expected;
      }
      for (std::size_t i = count; i < pass.size(); ++i) ASSERT_EQ(pass[i], 7) << "past the end";
      if (count == total) passedAll = passed;
    }
  }
  // Both verdicts at the edge: most touching and nearer pass, most farther fail.
  EXPECT_GT(passedAll, 3000);
  EXPECT_LT(passedAll, 9900);
}

}  // namespace
}  // namespace scatter
