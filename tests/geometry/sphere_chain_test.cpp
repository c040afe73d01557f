// Sphere chains (model.md section 2): construction and validation, the envelope of the union
// of spheres, and the bump depth rho - sqrt(rho^2 - d^2/4) ~ d^2 / (8 rho), the accuracy knob.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/sphere_chain.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

void expectThrowsMentioning(const std::vector<ChainSphere>& spheres, const std::string& needle) {
  try {
    makeSphereChain(spheres);
    ADD_FAILURE() << "no exception, expected one mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(SphereChain, SortsByCentreAndKeepsLargestRadius) {
  const SphereChain c = makeSphereChain({{0.3, 0.1}, {-0.2, 0.25}, {0.1, 0.05}});
  ASSERT_EQ(c.size(), 3);
  EXPECT_EQ(c.x, (std::vector<double>{-0.2, 0.1, 0.3}));
  EXPECT_EQ(c.radius, (std::vector<double>{0.25, 0.05, 0.1}));
  EXPECT_EQ(c.maxRadius, 0.25);
  // Equal centres keep the given order (stable), so the chain is a pure function of input.
  const SphereChain d = makeSphereChain({{0.0, 0.2}, {0.0, 0.1}, {-1.0, 0.3}});
  EXPECT_EQ(d.radius, (std::vector<double>{0.3, 0.2, 0.1}));
  const SphereChain s = makeSingleSphere(0.4);
  EXPECT_EQ(s.size(), 1);
  EXPECT_EQ(s.x[0], 0.0);
  EXPECT_EQ(s.radius[0], 0.4);
  EXPECT_EQ(s.maxRadius, 0.4);
}

TEST(SphereChain, ValidationNamesTheSphere) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(makeSphereChain({}), std::invalid_argument);
  expectThrowsMentioning({{0.0, 0.1}, {nan, 0.1}}, "sphere 1");
  expectThrowsMentioning({{0.0, 0.1}, {inf, 0.1}}, "not finite");
  expectThrowsMentioning({{0.0, 0.0}}, "sphere 0");
  expectThrowsMentioning({{0.0, 0.1}, {0.0, 0.1}, {0.5, -0.1}}, "sphere 2");
  expectThrowsMentioning({{0.0, inf}}, "radius");
  expectThrowsMentioning({{0.0, nan}}, "radius");
  EXPECT_THROW(makeSingleSphere(0.0), std::invalid_argument);
}

TEST(SphereChain, EnvelopeRadiusIsTheUnionOfSpheres) {
  const SphereChain c = makeSphereChain({{0.0, 0.3}, {0.4, 0.2}});
  EXPECT_DOUBLE_EQ(envelopeRadius(c, 0.0), 0.3);
  EXPECT_DOUBLE_EQ(envelopeRadius(c, 0.4), 0.2);
  EXPECT_DOUBLE_EQ(envelopeRadius(c, 0.1), std::sqrt(0.09 - 0.01));     // sphere 0 dominates
  EXPECT_DOUBLE_EQ(envelopeRadius(c, 0.5), std::sqrt(0.04 - 0.01));     // sphere 1 dominates
  EXPECT_EQ(envelopeRadius(c, -0.3), 0.0);                              // the pole
  EXPECT_EQ(envelopeRadius(c, -0.31), 0.0);                             // outside
  EXPECT_EQ(envelopeRadius(c, 0.61), 0.0);
}

// Exact form rho - sqrt(rho^2 - d^2/4), against an extended-precision evaluation.
TEST(BumpDepth, ExactFormAgainstLongDouble) {
  testing::Random rng(5);
  for (int i = 0; i < 10000; ++i) {
    const double rho = std::exp(rng.uniform(-8.0, 4.0));
    const double d = 2.0 * rho * rng.uniform(0.0, 1.0);
    const long double r = rho, h = 0.5L * d;
    const long double exact = h * h / (r + std::sqrt((r - h) * (r + h)));
    ASSERT_NEAR(bumpDepth(rho, d), static_cast<double>(exact), 4e-16 * static_cast<double>(exact) + 1e-300)
        << "rho " << rho << " d " << d;
    // It is at most rho, and the spheres meet at the axis only when d = 2 rho.
    ASSERT_LE(bumpDepth(rho, d), rho);
  }
  EXPECT_EQ(bumpDepth(0.5, 0.0), 0.0);
  EXPECT_EQ(bumpDepth(0.5, 1.0), 0.5);  // d = 2 rho: the spheres touch on the axis
  EXPECT_EQ(bumpDepth(0.5, 3.0), 0.5);  // apart: the envelope reaches the axis
  EXPECT_DOUBLE_EQ(bumpDepth(0.5, 0.6), 0.5 - 0.4);  // 3-4-5: sqrt(0.25 - 0.09) = 0.4
}

// The small-spacing limit d^2 / (8 rho) of model.md section 2, with the next term of the series
// rho - sqrt(rho^2 - e) = e/(2 rho) + e^2/(8 rho^3) + e^3/(16 rho^5) + ..., e = d^2/4:
// relative correction d^2/(16 rho^2), then d^4/(128 rho^4).
TEST(BumpDepth, SmallSpacingLimit) {
  const double rho = 0.07;
  for (double ratio : {1e-6, 1e-4, 1e-3, 1e-2, 0.05, 0.1}) {
    const double d = ratio * rho;
    const double limit = d * d / (8.0 * rho);
    const double relative = bumpDepth(rho, d) / limit - 1.0;
    EXPECT_NEAR(relative, ratio * ratio / 16.0, ratio * ratio * ratio * ratio / 64.0 + 1e-15)
        << "d/rho " << ratio;
  }
}

// The bump is what the envelope of two equal spheres really does midway between them.
TEST(BumpDepth, EqualsTheEnvelopeDipBetweenTwoSpheres) {
  const double rho = 0.125;
  for (double d : {0.0025, 0.01, 0.05, 0.1, 0.2, 0.249}) {
    const SphereChain pair = makeSphereChain({{0.0, rho}, {d, rho}});
    EXPECT_NEAR(rho - envelopeRadius(pair, 0.5 * d), bumpDepth(rho, d), 4e-17) << "d " << d;
    // Midway is the deepest point of the dip.
    for (double f : {0.1, 0.3, 0.45})
      EXPECT_LT(rho - envelopeRadius(pair, f * d), bumpDepth(rho, d));
  }
}

}  // namespace
}  // namespace scatter
