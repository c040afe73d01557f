// The element test for one sphere pair, model.md [8]-[11]: touching when |R| <= rho_A + rho_B
// [9]; the point is the middle of the overlap on the line of centres [10]; the normal is B's
// outward normal R/|R|, from B towards A [11]; coincident centres take the fallback, never NaN.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/sphere_pair_contact.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

const Vec3 kFallback = Vec3(0.0, 0.6, 0.8);  // unit, and distinguishable from any real normal

TEST(SpherePairContact, HeadOnClosedForm) {
  // A (rho 0.5) at x = 1.2, B (rho 1) at the origin: delta = 0.3, n = +x (B towards A), point
  // at rho_B - delta/2 = 0.85 from B, which is rho_A - delta/2 = 0.35 from A.
  const SpherePairContact c = spherePairContact(Vec3(1.2, 0, 0), 0.5, Vec3::Zero(), 1.0, kFallback);
  ASSERT_TRUE(c.touching);
  EXPECT_NEAR(c.depth, 0.3, 1e-15);
  EXPECT_EQ(c.normal, Vec3(1, 0, 0));
  EXPECT_NEAR(c.point.x(), 0.85, 1e-15);
  EXPECT_EQ(c.point.y(), 0.0);
  EXPECT_EQ(c.point.z(), 0.0);
}

TEST(SpherePairContact, TouchingExactlyCountsWithZeroDepth) {
  // 3-4-5: |R| = 5 = 2 + 3 exactly.
  const SpherePairContact c = spherePairContact(Vec3(3, 4, 0), 2.0, Vec3::Zero(), 3.0, kFallback);
  ASSERT_TRUE(c.touching);
  EXPECT_EQ(c.depth, 0.0);
  EXPECT_NEAR((c.normal - Vec3(0.6, 0.8, 0)).norm(), 0.0, 1e-16);
  EXPECT_NEAR((c.point - Vec3(1.8, 2.4, 0)).norm(), 0.0, 1e-15);  // on both surfaces
  // One ulp farther: apart.
  EXPECT_FALSE(spherePairContact(Vec3(3, std::nextafter(4.0, 5.0), 0), 2.0, Vec3::Zero(), 3.0, kFallback).touching);
  const SpherePairContact apart = spherePairContact(Vec3(10, 0, 0), 1.0, Vec3::Zero(), 1.0, kFallback);
  EXPECT_FALSE(apart.touching);
}

// Random pairs: the normal is R/|R|, the point is on the line of centres at rho_B - delta/2
// from B and rho_A - delta/2 from A, and swapping A and B flips the normal, keeps the point.
TEST(SpherePairContact, RandomPairsObeyTheClosedForm) {
  testing::Random rng(2718);
  int touching = 0;
  for (int i = 0; i < 50000; ++i) {
    const double ra = rng.uniform(0.01, 1.0), rb = rng.uniform(0.01, 1.0);
    const Vec3 cb = rng.inBox(10.0);
    const Vec3 ca = cb + rng.unitVector() * rng.uniform(0.0, 1.2 * (ra + rb));
    const SpherePairContact c = spherePairContact(ca, ra, cb, rb, kFallback);
    const Vec3 r = ca - cb;
    const double dist = r.norm();
    ASSERT_EQ(c.touching, dist <= ra + rb) << i;
    if (!c.touching) continue;
    ++touching;
    const double scale = ra + rb;
    ASSERT_TRUE(c.point.allFinite() && c.normal.allFinite());
    ASSERT_NEAR(c.depth, ra + rb - dist, 1e-15 * scale);
    ASSERT_NEAR(c.normal.norm(), 1.0, 1e-15);
    ASSERT_LE((c.normal - r / dist).norm(), 1e-15);
    // Signed along n: a small sphere deep inside a big one puts the point beyond its centre.
    ASSERT_NEAR((c.point - cb).dot(c.normal), rb - 0.5 * c.depth, 1e-14 * (scale + 10));
    ASSERT_NEAR((c.point - ca).dot(-c.normal), ra - 0.5 * c.depth, 1e-14 * (scale + 10));
    ASSERT_LE((c.point - cb).cross(c.normal).norm(), 1e-14 * (scale + 10));  // on the line of centres
    const SpherePairContact s = spherePairContact(cb, rb, ca, ra, kFallback);
    ASSERT_TRUE(s.touching);
    ASSERT_LE((s.normal + c.normal).norm(), 1e-15);
    ASSERT_LE((s.point - c.point).norm(), 1e-14 * (scale + 10));
    ASSERT_NEAR(s.depth, c.depth, 1e-15 * scale);
  }
  EXPECT_GT(touching, 20000);
}

// Coincident centres: R/|R| has no digits; the documented fallback is used and nothing is NaN.
TEST(SpherePairContact, CoincidentCentresUseTheFallback) {
  const Vec3 c(1.0, -2.0, 3.0);
  const SpherePairContact same = spherePairContact(c, 0.2, c, 0.3, kFallback);
  ASSERT_TRUE(same.touching);
  EXPECT_EQ(same.normal, kFallback);
  EXPECT_DOUBLE_EQ(same.depth, 0.5);
  EXPECT_TRUE(same.point.allFinite());
  // Point: rho_B - delta/2 along the fallback from B.
  EXPECT_LE((same.point - (c + (0.3 - 0.25) * kFallback)).norm(), 1e-15);
  // Below kCoincidentCenters of the summed radii: still the fallback.
  const SpherePairContact tiny = spherePairContact(c + Vec3(1e-14, 0, 0), 0.2, c, 0.3, kFallback);
  EXPECT_EQ(tiny.normal, kFallback);
  // Above it: the real direction, however short.
  const SpherePairContact shortR = spherePairContact(c + Vec3(0, 0, -1e-10), 0.2, c, 0.3, kFallback);
  EXPECT_LE((shortR.normal - Vec3(0, 0, -1)).norm(), 1e-6);
  // Zero-radius points at one place.
  const SpherePairContact points = spherePairContact(c, 0.0, c, 0.0, kFallback);
  EXPECT_TRUE(points.touching);
  EXPECT_TRUE(points.point.allFinite() && points.normal.allFinite());
}

}  // namespace
}  // namespace scatter
