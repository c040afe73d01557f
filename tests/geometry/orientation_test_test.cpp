// Stage 2 of the decision hierarchy, the body orientation test (model.md [3]-[7]): a
// conservative cylinder-cylinder filter. The degenerate orientations the paper's form makes
// singular (parallel, antiparallel axes) and the exact cases (coaxial, side by side,
// crossing, T) are tested on purpose, with exactly representable sizes so "touching" is exact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "geometry/orientation_test.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

constexpr double kHalfA = 1.0, kRadiusA = 0.25;
constexpr double kHalfB = 2.0, kRadiusB = 0.5;

CylinderInertial cylinder(const Vec3& center, const Vec3& axis, double half, double radius) {
  return {center, axis.normalized(), half, radius};
}
CylinderInertial cylA(const Vec3& center, const Vec3& axis = Vec3::UnitX()) {
  return cylinder(center, axis, kHalfA, kRadiusA);
}
CylinderInertial cylB(const Vec3& center, const Vec3& axis = Vec3::UnitX()) {
  return cylinder(center, axis, kHalfB, kRadiusB);
}

// Both orders must agree: the two-view test [7] is symmetric in A and B.
bool passes(const CylinderInertial& a, const CylinderInertial& b) {
  const bool ab = orientationTest(a, b), ba = orientationTest(b, a);
  EXPECT_EQ(ab, ba);
  return ab;
}

double after(double x) { return std::nextafter(x, 1e300); }

// Coaxial, end to end: the separation is along both axes; (6a) is exact here.
TEST(OrientationTest, CoaxialEndToEndTouchingPassesApartRejected) {
  const double touch = kHalfA + kHalfB;  // 3, exact
  for (const Vec3& axisB : {Vec3(Vec3::UnitX()), Vec3(-Vec3::UnitX())}) {  // parallel, antiparallel
    EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(touch, 0, 0), axisB)));
    EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(-touch, 0, 0), axisB)));
    EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(Vec3(after(touch), 0, 0), axisB)));
    EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(Vec3(touch + 1e-9, 0, 0), axisB)));
    EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(0.5 * touch, 0, 0), axisB)));
  }
}

// Parallel and antiparallel side by side: the case where L(n') = 0 [5]; (6b) is |p| alone.
TEST(OrientationTest, ParallelSideBySideTouchingPassesApartRejected) {
  const double touch = kRadiusA + kRadiusB;  // 0.75, exact
  for (const Vec3& axisB : {Vec3(Vec3::UnitX()), Vec3(-Vec3::UnitX())}) {
    for (const Vec3& side : {Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ()), Vec3(-Vec3::UnitY())}) {
      EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(touch * side, axisB)));
      EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(after(touch) * side, axisB)));
      // Offset along the axis as well, still overlapping axially.
      EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(touch * side + Vec3(2.5, 0, 0), axisB)));
      EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(touch * side + Vec3(3.5, 0, 0), axisB)));
    }
  }
}

// Perpendicular, skew axes crossing at a distance: the closest points are on both axes, and
// the radial condition (6b) is exact.
TEST(OrientationTest, PerpendicularCrossingTouchingPassesApartRejected) {
  const double touch = kRadiusA + kRadiusB;
  EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, touch, 0), Vec3::UnitZ())));
  EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, after(touch), 0), Vec3::UnitZ())));
  EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, 0, -touch), Vec3::UnitY())));
  EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, 0, -after(touch)), Vec3::UnitY())));
}

// T configuration: B's axis lies along the separation vector and B's end cap meets A's side.
// A's view alone is loose here (end effects); B's view (6a) makes the pair exact.
TEST(OrientationTest, AxisAlongSeparationTouchingPassesApartRejected) {
  const double touch = kHalfB + kRadiusA;  // 2.25
  for (const Vec3& axisB : {Vec3(Vec3::UnitY()), Vec3(-Vec3::UnitY())}) {
    EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, touch, 0), axisB)));
    EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, after(touch), 0), axisB)));
    // The single view along A cannot see it: a documented false positive of one view.
    EXPECT_TRUE(orientationTestView(cylA(Vec3::Zero()), cylB(Vec3(0, touch + 0.1, 0), axisB)));
    EXPECT_FALSE(orientationTestView(cylB(Vec3(0, touch + 0.1, 0), axisB), cylA(Vec3::Zero())));
  }
  // A's axis along the separation, B's side against A's end cap.
  const double touchEnd = kHalfA + kRadiusB;  // 1.5
  EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(touchEnd, 0, 0), Vec3::UnitY())));
  EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(Vec3(after(touchEnd), 0, 0), Vec3::UnitY())));
}

TEST(OrientationTest, ZeroSeparationPassesForAnyOrientation) {
  testing::Random rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 c = rng.inBox(100.0);
    const CylinderInertial a = cylinder(c, rng.unitVector(), rng.uniform(1e-6, 3), rng.uniform(1e-6, 1));
    const CylinderInertial b = cylinder(c, rng.unitVector(), rng.uniform(1e-6, 3), rng.uniform(1e-6, 1));
    ASSERT_TRUE(passes(a, b));
  }
  EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3::Zero())));                  // parallel
  EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3::Zero(), -Vec3::UnitX())));  // antiparallel
}

// Nearly parallel axes, from 1e-15 rad (below any threshold a division-based form would need)
// to 1e-3: no singular case, and a tilt that brings one end of B into A is seen.
TEST(OrientationTest, NearlyParallelAxesAreRegular) {
  const double touch = kRadiusA + kRadiusB;
  for (double angle : {1e-15, 1e-13, 1e-12, 1e-11, 1e-9, 1e-6, 1e-3}) {
    const Vec3 tilted(std::cos(angle), std::sin(angle), 0.0);  // B's far end leans towards A
    SCOPED_TRACE(angle);
    // Side by side at exactly touching distance: passes whichever branch is taken.
    EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, touch, 0), tilted)));
    EXPECT_TRUE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, touch, 0), -tilted)));
    // Clearly apart (gap far above the tilt times the half length): rejected.
    EXPECT_FALSE(passes(cylA(Vec3::Zero()), cylB(Vec3(0, touch + 1e-2, 0), tilted)));
  }
  // A tilt of 1e-3 over B's half length 2 brings its end 2e-3 closer: a gap of 1e-3 still touches.
  const Vec3 lean(std::cos(1e-3), std::sin(1e-3), 0.0);  // B's end at x = -0.5 is 0.749 off A's axis
  EXPECT_TRUE(passes(cylA(Vec3(-kHalfA, 0, 0)), cylB(Vec3(kHalfB - 0.5, touch + 1e-3, 0), lean)));
}

// The view of model.md [4]-[6] written the direct way, with the division and square roots the
// squared form avoids: the signed margins of (6a) and (6b), positive inside. Used as an oracle.
struct ViewMargins {
  double axial, radial;
};
ViewMargins directView(const CylinderInertial& a, const CylinderInertial& b) {
  const Vec3 R = a.center - b.center;
  const double s = R.dot(a.axis);
  const Vec3 p = s * a.axis - R;
  const double cosAB = a.axis.dot(b.axis);
  const Vec3 nPrime = b.axis - cosAB * a.axis;
  const double n2 = nPrime.squaredNorm();
  const double axial = a.halfLength + b.halfLength * std::abs(cosAB) + b.radius * std::sqrt(n2) -
                       std::abs(s);
  double t = 0.0;
  if (n2 > 0.0) t = std::clamp(-p.dot(nPrime) / n2, -b.halfLength, b.halfLength);
  const double radial = a.radius + b.radius - (p + t * nPrime).norm();
  return {axial, radial};
}

// The squared, branch-free form agrees with the direct form on every random pair whose margins
// are not within 1e-9 of zero, with axes at any angle, parallel and nearly parallel included;
// both verdicts occur often, so a test that always passed or always failed would be caught.
TEST(OrientationTest, AgreesWithTheDirectFormOverRandomPairs) {
  testing::Random rng(20261217);
  int passed = 0, rejected = 0, compared = 0;
  for (int i = 0; i < 200000; ++i) {
    const Vec3 axisA = rng.unitVector();
    Vec3 axisB = rng.unitVector();
    const int kind = rng.integer(0, 3);
    if (kind == 1) axisB = rng.integer(0, 1) ? axisA : Vec3(-axisA);  // parallel, antiparallel
    if (kind == 2) {  // within 1e-14 to 1e-4 rad of A's axis
      Vec3 u = axisA.cross(rng.unitVector());
      u.normalize();
      const double angle = std::pow(10.0, rng.uniform(-14.0, -4.0));
      axisB = (std::cos(angle) * axisA + std::sin(angle) * u).normalized();
    }
    const CylinderInertial a{rng.inBox(2.0), axisA, rng.uniform(0.01, 2.0), rng.uniform(0.01, 1.0)};
    const CylinderInertial b{rng.inBox(2.0), axisB, rng.uniform(0.01, 2.0), rng.uniform(0.01, 1.0)};
    const ViewMargins ab = directView(a, b), ba = directView(b, a);
    const double closest = std::min({std::abs(ab.axial), std::abs(ab.radial), std::abs(ba.axial),
                                     std::abs(ba.radial)});
    if (closest < 1e-9) continue;
    ++compared;
    const bool expected = ab.axial >= 0 && ab.radial >= 0 && ba.axial >= 0 && ba.radial >= 0;
    ASSERT_EQ(orientationTest(a, b), expected) << "case " << i;
    ASSERT_EQ(orientationTestView(a, b), ab.axial >= 0 && ab.radial >= 0) << "case " << i;
    (expected ? passed : rejected) += 1;
  }
  EXPECT_GT(compared, 199000);
  EXPECT_GT(passed, 20000);
  EXPECT_GT(rejected, 20000);
}

// Conservative by construction over random cylinders that share a known point X, many of them
// with X within 1e-9 of both surfaces (near-touching): the test must never reject.
TEST(OrientationTest, NeverRejectsCylindersSharingAPoint) {
  testing::Random rng(424242);
  auto around = [&](const Vec3& x) {
    const Vec3 axis = rng.integer(0, 9) == 0 ? Vec3(Vec3::UnitX()) : rng.unitVector();
    const double half = rng.uniform(0.01, 3.0), radius = rng.uniform(0.01, 1.0);
    Vec3 u = axis.cross(rng.unitVector());
    u.normalize();
    double s = rng.uniform(-half, half), rho = rng.uniform(0.0, radius);
    const int where = rng.integer(0, 3);
    if (where == 0 || where == 2) s = (rng.integer(0, 1) ? 1 : -1) * half * (1 - 1e-9);  // on an end
    if (where == 1 || where == 2) rho = radius * (1 - 1e-9);                             // on the side
    return cylinder(x - s * axis - rho * u, axis, half, radius);
  };
  for (int i = 0; i < 200000; ++i) {
    const Vec3 x = rng.inBox(10.0);
    const CylinderInertial a = around(x), b = around(x);
    ASSERT_TRUE(orientationTest(a, b)) << "case " << i;
    ASSERT_TRUE(orientationTest(b, a)) << "case " << i;
  }
}

}  // namespace
}  // namespace scatter
