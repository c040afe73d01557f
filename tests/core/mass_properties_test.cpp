// Mass, inertia tensor I and its inverse J [26]: the rules a physical inertia tensor obeys
// (symmetric, positive definite, principal moments within the triangle inequality, a thin disc
// on the bound) and J I = identity.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/mass_properties.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

void expectProblem(const Mat3& inertia, const std::string& needle) {
  const auto problem = inertiaProblem(inertia);
  ASSERT_TRUE(problem.has_value()) << "accepted:\n" << inertia;
  EXPECT_NE(problem->find(needle), std::string::npos) << *problem;
  EXPECT_THROW(makeMassProperties(1.0, inertia), std::invalid_argument);
}

Mat3 turned(const Vec3& moments, const Quat& q) {
  const Mat3 r = q.toRotationMatrix();
  return r * moments.asDiagonal() * r.transpose();
}

TEST(InertiaProblem, PhysicalTensorsPass) {
  EXPECT_FALSE(inertiaProblem(Vec3(1, 2, 2.5).asDiagonal()));
  EXPECT_FALSE(inertiaProblem(Mat3::Identity()));  // sphere
  testing::Random rng(3);
  for (int i = 0; i < 1000; ++i) ASSERT_FALSE(inertiaProblem(testing::randomInertia(rng, 1.0)));
}

TEST(InertiaProblem, NotSymmetric) {
  Mat3 i = Vec3(1, 2, 2.5).asDiagonal();
  i(0, 1) = 1e-6;  // i(1, 0) stays 0
  expectProblem(i, "not symmetric");
  // Within 1e-12 of the largest entry: rounding of a rotated tensor, accepted.
  i(0, 1) = 1e-13;
  EXPECT_FALSE(inertiaProblem(i));
}

TEST(InertiaProblem, NotPositiveDefinite) {
  expectProblem(Vec3(1, 1, -0.1).asDiagonal(), "not positive definite");
  expectProblem(Vec3(0, 1, 1).asDiagonal(), "not positive definite");  // a line: zero moment
  // Symmetric with positive diagonal but an indefinite off-diagonal part.
  Mat3 i = Mat3::Identity();
  i(0, 1) = i(1, 0) = 2.0;
  expectProblem(i, "not positive definite");
}

TEST(InertiaProblem, TriangleInequality) {
  expectProblem(Vec3(1, 1, 2.1).asDiagonal(), "triangle inequality");
  testing::Random rng(4);
  expectProblem(turned(Vec3(0.5, 1.0, 1.6), rng.rotation()), "triangle inequality");
  // A thin disc sits on the bound I1 + I2 = I3 and must pass, turned or not (rounding of the
  // rotation puts it a few ulps either side).
  EXPECT_FALSE(inertiaProblem(Vec3(1, 1, 2).asDiagonal()));
  EXPECT_FALSE(inertiaProblem(Vec3(0.25, 0.75, 1.0).asDiagonal()));  // a thin plate
  for (int i = 0; i < 1000; ++i) ASSERT_FALSE(inertiaProblem(turned(Vec3(1, 1, 2), rng.rotation())));
  // A thin rod (I1 -> 0) is physical.
  EXPECT_FALSE(inertiaProblem(Vec3(1e-8, 1, 1).asDiagonal()));
}

TEST(InertiaProblem, NotFiniteOrZero) {
  Mat3 i = Mat3::Identity();
  i(2, 2) = std::numeric_limits<double>::quiet_NaN();
  expectProblem(i, "not finite");
  i(2, 2) = std::numeric_limits<double>::infinity();
  expectProblem(i, "not finite");
  expectProblem(Mat3::Zero(), "zero");
}

// A subnormal mass or least moment would make 1/m [34] or J [35]-[36] infinite, and the first
// impulse would leave a NaN: refused by name. The smallest normal values still invert to
// finite numbers, and a tiny but normal body (a 1 mm steel ball, 4e-6 kg, 4e-13 kg m^2) passes.
TEST(MakeMassProperties, SubnormalMassOrMomentsAreRefused) {
  const double subnormal = std::numeric_limits<double>::denorm_min() * 1024.0;
  ASSERT_FALSE(std::isnormal(subnormal));
  EXPECT_THROW(makeMassProperties(subnormal, Mat3::Identity()), std::invalid_argument);
  expectProblem(Vec3(subnormal, subnormal, subnormal).asDiagonal(), "subnormal");
  EXPECT_THROW(makeMassProperties(1.0, Vec3(subnormal, subnormal, subnormal).asDiagonal()),
               std::invalid_argument);
  const double smallest = std::numeric_limits<double>::min();
  const MassProperties tiny = makeMassProperties(smallest, Vec3(4, 4, 4).asDiagonal() * smallest);
  EXPECT_TRUE(std::isfinite(tiny.inverseMass));
  EXPECT_TRUE(tiny.inverseInertiaBody.allFinite());
  const MassProperties ball = makeMassProperties(4.1e-6, Mat3::Identity() * 4.1e-13);
  EXPECT_TRUE(ball.inverseInertiaBody.allFinite());
}

TEST(MakeMassProperties, MassValidation) {
  EXPECT_THROW(makeMassProperties(0.0, Mat3::Identity()), std::invalid_argument);
  EXPECT_THROW(makeMassProperties(-1.0, Mat3::Identity()), std::invalid_argument);
  EXPECT_THROW(makeMassProperties(std::numeric_limits<double>::quiet_NaN(), Mat3::Identity()),
               std::invalid_argument);
  EXPECT_THROW(makeMassProperties(std::numeric_limits<double>::infinity(), Mat3::Identity()),
               std::invalid_argument);
  const MassProperties m = makeMassProperties(4.0, Vec3(1, 2, 2.5).asDiagonal());
  EXPECT_EQ(m.mass, 4.0);
  EXPECT_EQ(m.inverseMass, 0.25);
}

// J I = I J = identity, to round-off times the condition number, for full tensors of every
// shape from sphere to thin rod and thin disc; and J is symmetric.
TEST(MakeMassProperties, InverseInertiaIsTheInverse) {
  testing::Random rng(5);
  const Vec3 shapes[] = {{1, 1, 1}, {1, 2, 2.5}, {0.3, 1.5, 1.5}, {1, 1, 2}, {1e-6, 1, 1}, {0.25, 0.75, 1.0}};
  for (const Vec3& moments : shapes) {
    for (int i = 0; i < 200; ++i) {
      const double scale = std::exp(rng.uniform(-10.0, 10.0));
      const Mat3 inertia = turned(scale * moments, rng.rotation());
      const MassProperties m = makeMassProperties(2.0, inertia);
      const double condition = moments.maxCoeff() / moments.minCoeff();
      const double tol = 1e-14 * condition;
      ASSERT_LE((m.inverseInertiaBody * m.inertiaBody - Mat3::Identity()).cwiseAbs().maxCoeff(), tol)
          << moments.transpose();
      ASSERT_LE((m.inertiaBody * m.inverseInertiaBody - Mat3::Identity()).cwiseAbs().maxCoeff(), tol);
      ASSERT_LE((m.inverseInertiaBody - m.inverseInertiaBody.transpose()).cwiseAbs().maxCoeff(),
                1e-15 * m.inverseInertiaBody.cwiseAbs().maxCoeff());
      // The stored tensor is the given one (symmetrised).
      ASSERT_LE((m.inertiaBody - inertia).cwiseAbs().maxCoeff(), 1e-15 * scale * moments.maxCoeff());
    }
  }
}

}  // namespace
}  // namespace scatter
