// Bounding volumes of sphere chains (model.md section 1, stages 1 and 2): the bounding sphere
// is the smallest enclosing sphere (checked against a brute-force search over centres), both
// volumes enclose every sphere, and placeCylinder carries the cylinder to the inertial frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "geometry/bounding_volumes.h"
#include "geometry/tolerances.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

SphereChain randomChain(testing::Random& rng) {
  const int n = rng.integer(1, 12);
  std::vector<ChainSphere> spheres;
  const double spread = rng.uniform(0.0, 2.0);
  for (int k = 0; k < n; ++k)
    spheres.push_back({rng.uniform(-spread, spread) + rng.uniform(-0.5, 0.5), rng.uniform(0.01, 0.6)});
  return makeSphereChain(spheres);
}

// f(c) = max_k |c - x_k e_x| + rho_k: the radius of the smallest sphere about c holding the chain.
double enclosingRadiusAbout(const SphereChain& chain, const Vec3& c) {
  double f = 0.0;
  for (int k = 0; k < chain.size(); ++k)
    f = std::max(f, (c - Vec3(chain.x[k], 0, 0)).norm() + chain.radius[k]);
  return f;
}

TEST(BoundingSphere, EnclosesEverySphereAndIsMinimal) {
  testing::Random rng(31337);
  for (int trial = 0; trial < 300; ++trial) {
    const SphereChain chain = randomChain(rng);
    const BoundingSphere bs = boundingSphere(chain);
    ASSERT_EQ(bs.centerBody.y(), 0.0);
    ASSERT_EQ(bs.centerBody.z(), 0.0);
    // Encloses: every sphere lies inside (to the inflation, which only adds room).
    for (int k = 0; k < chain.size(); ++k)
      ASSERT_LE(std::abs(chain.x[k] - bs.centerBody.x()) + chain.radius[k], bs.radius);
    EXPECT_NEAR(enclosingRadiusAbout(chain, bs.centerBody), bs.radius, 2e-12 * bs.radius);
    // Minimal: no centre on a grid around the chain (on and off the axis) does better. f is
    // 1-Lipschitz, so the grid minimum is also within the grid's half diagonal of the optimum.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int k = 0; k < chain.size(); ++k) {
      lo = std::min(lo, chain.x[k] - chain.radius[k]);
      hi = std::max(hi, chain.x[k] + chain.radius[k]);
    }
    const int nx = 400;
    const double h = (hi - lo) / nx;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= nx; ++i)
      for (int j = -2; j <= 2; ++j)
        for (int m = -2; m <= 2; ++m)
          best = std::min(best, enclosingRadiusAbout(chain, Vec3(lo + i * h, j * h, m * h)));
    ASSERT_LE(bs.radius, best * (1 + 2 * tolerance::kBoundingInflation)) << "trial " << trial;
    ASSERT_GE(bs.radius, best - 0.5 * h) << "trial " << trial;
    // And random centres never beat it.
    for (int i = 0; i < 200; ++i) {
      const Vec3 c = bs.centerBody + rng.inBall(0.5 * (hi - lo));
      ASSERT_GE(enclosingRadiusAbout(chain, c) * (1 + 2 * tolerance::kBoundingInflation), bs.radius);
    }
  }
}

TEST(BoundingSphere, OfASingleSphereIsTheSphere) {
  const BoundingSphere bs = boundingSphere(makeSphereChain({{0.3, 0.2}}));
  EXPECT_DOUBLE_EQ(bs.centerBody.x(), 0.3);
  EXPECT_NEAR(bs.radius, 0.2, 2e-12 * 0.2);
  EXPECT_GE(bs.radius, 0.2);  // inflated, never shrunk
  // A small sphere inside a big one does not change it.
  const BoundingSphere nested = boundingSphere(makeSphereChain({{0.0, 1.0}, {0.5, 0.25}}));
  EXPECT_DOUBLE_EQ(nested.centerBody.x(), 0.0);
  EXPECT_NEAR(nested.radius, 1.0, 2e-12);
}

TEST(BoundingCylinder, EnclosesEverySphereAndIsTight) {
  testing::Random rng(4711);
  for (int trial = 0; trial < 1000; ++trial) {
    const SphereChain chain = randomChain(rng);
    const BoundingCylinder bc = boundingCylinder(chain);
    ASSERT_EQ(bc.axisBody, Vec3::UnitX());
    const double c = bc.centerBody.x(), half = 0.5 * bc.length;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int k = 0; k < chain.size(); ++k) {
      ASSERT_GE(chain.x[k] - chain.radius[k], c - half);
      ASSERT_LE(chain.x[k] + chain.radius[k], c + half);
      ASSERT_LE(chain.radius[k], bc.radius);
      lo = std::min(lo, chain.x[k] - chain.radius[k]);
      hi = std::max(hi, chain.x[k] + chain.radius[k]);
    }
    // Tight: the end spheres touch the end caps and the largest sphere the side.
    EXPECT_NEAR(c - half, lo, 1e-12 * (hi - lo));
    EXPECT_NEAR(c + half, hi, 1e-12 * (hi - lo));
    EXPECT_NEAR(bc.radius, chain.maxRadius, 2e-12 * chain.maxRadius);
  }
}

// Points of every sphere surface, at a random pose, lie in the placed cylinder and the placed
// bounding sphere.
TEST(PlaceCylinder, PlacedVolumesEncloseThePlacedChain) {
  testing::Random rng(99);
  for (int trial = 0; trial < 500; ++trial) {
    const SphereChain chain = randomChain(rng);
    const BoundingCylinder bc = boundingCylinder(chain);
    const BoundingSphere bs = boundingSphere(chain);
    const Vec3 position = rng.inBox(3.0);
    const Mat3 rotation = rng.rotation().toRotationMatrix();
    const CylinderInertial cyl = placeCylinder(bc, position, rotation);
    ASSERT_NEAR(cyl.axis.norm(), 1.0, 1e-15);
    ASSERT_LE(testing::maxAbsDiff(cyl.axis, rotation.col(0)), 1e-15);
    ASSERT_LE(testing::maxAbsDiff(cyl.center, position + rotation * bc.centerBody), 1e-15);
    ASSERT_EQ(cyl.halfLength, 0.5 * bc.length);
    ASSERT_EQ(cyl.radius, bc.radius);
    const Vec3 sphereCenter = position + rotation * bs.centerBody;
    for (int k = 0; k < chain.size(); ++k) {
      const Vec3 centre = position + chain.x[k] * rotation.col(0);
      for (int i = 0; i < 50; ++i) {
        const Vec3 p = centre + chain.radius[k] * rng.unitVector();
        const Vec3 d = p - cyl.center;
        const double axial = d.dot(cyl.axis);
        const double radial = (d - axial * cyl.axis).norm();
        ASSERT_LE(std::abs(axial), cyl.halfLength + 1e-14);
        ASSERT_LE(radial, cyl.radius + 1e-14);
        ASSERT_LE((p - sphereCenter).norm(), bs.radius + 1e-14);
      }
    }
  }
}

}  // namespace
}  // namespace scatter
