// Bodies of revolution as sphere chains (model.md section 2): chains from a profile with N
// spheres or to a tolerance, their deviation (the bump depth rho - sqrt(rho^2 - d^2/4) in the
// interior, end effects as they are), inscribed spheres, and the mass properties of the
// profile's solid and of the chain's union against closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "geometry/revolution_profile.h"

namespace scatter {
namespace {

constexpr double kPi = std::numbers::pi;

RevolutionProfile cylinderProfile(double x0, double length, double radius) {
  return {{{x0, radius}, {x0 + length, radius}}};
}

// A capsule: cylinder of radius R with hemispherical caps, each cap a polygon inscribed in its
// circle (vertices on it). Length L overall, from x = 0.
RevolutionProfile capsuleProfile(double length, double radius, int capSegments) {
  RevolutionProfile p;
  for (int i = 0; i <= capSegments; ++i) {
    const double t = kPi - 0.5 * kPi * i / capSegments;
    p.points.push_back({radius + radius * std::cos(t), i == 0 ? 0.0 : radius * std::sin(t)});
  }
  for (int i = 0; i <= capSegments; ++i) {
    const double t = 0.5 * kPi - 0.5 * kPi * i / capSegments;
    p.points.push_back({length - radius + radius * std::cos(t), i == capSegments ? 0.0 : radius * std::sin(t)});
  }
  return p;
}

// Every sphere lies inside the solid: sample its meridian circle.
void expectInscribed(const RevolutionProfile& profile, const SphereChain& chain) {
  const double x0 = profile.points.front().x, x1 = profile.points.back().x;
  const double slack = 1e-12 * (x1 - x0);
  for (int k = 0; k < chain.size(); ++k) {
    for (int i = 0; i <= 180; ++i) {
      const double t = kPi * i / 180.0;
      const double x = chain.x[k] + chain.radius[k] * std::cos(t);
      const double r = chain.radius[k] * std::sin(t);
      ASSERT_GE(x, x0 - slack) << "sphere " << k;
      ASSERT_LE(x, x1 + slack) << "sphere " << k;
      ASSERT_LE(r, profileRadius(profile, std::clamp(x, x0, x1)) + slack)
          << "sphere " << k << " pokes out at x = " << x;
    }
  }
}

TEST(ChainFromProfile, CylinderInteriorIsTheBumpDepthAndEndsAreAsComputed) {
  const double radius = 0.1, length = 1.0;
  const RevolutionProfile profile = cylinderProfile(0.0, length, radius);
  for (int n : {10, 20, 37, 100}) {
    SCOPED_TRACE(n);
    const ChainFit fit = chainFromProfile(profile, n);
    ASSERT_EQ(fit.chain.size(), n);
    const double cell = length / n;
    double cornerDeviation = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      const double x = (k + 0.5) * cell;
      EXPECT_NEAR(fit.chain.x[k], x, 1e-15);
      // The largest sphere about x inside the cylinder: limited by the side or an end.
      EXPECT_NEAR(fit.chain.radius[k], std::min({radius, x, length - x}), 1e-15);
      cornerDeviation = std::min(cornerDeviation, std::hypot(x, radius) - fit.chain.radius[k]);
    }
    // Interior: equal spheres of the body radius at spacing d; the envelope dips by the bump
    // depth midway between neighbours.
    for (int k = 0; k + 1 < n; ++k) {
      if (fit.chain.radius[k] != radius || fit.chain.radius[k + 1] != radius) continue;
      const double mid = 0.5 * (fit.chain.x[k] + fit.chain.x[k + 1]);
      EXPECT_NEAR(radius - envelopeRadius(fit.chain, mid), bumpDepth(radius, cell), 1e-15);
    }
    // The deviation includes the interior bump, and the end effect is the rim corner (0, R):
    // no inscribed sphere reaches it, so it bounds the deviation from below for every N.
    EXPECT_GE(fit.maxDeviation, bumpDepth(radius, cell));
    EXPECT_NEAR(fit.maxDeviation, cornerDeviation, 1e-12);
    EXPECT_GT(fit.maxDeviation, (std::sqrt(2.0) - 1.0) * radius - 1e-12);
    expectInscribed(profile, fit.chain);
  }
}

// With the ends covered (a capsule whose caps are the end spheres), the deviation of a chain of
// equal spheres of the body radius at spacing d is the bump depth of model.md section 2: the
// crease between neighbours lies that far inside the true surface.
TEST(ChainDeviation, CapsuleChainDeviationIsTheBumpDepth) {
  const double radius = 0.1, length = 1.0;
  const RevolutionProfile profile = capsuleProfile(length, radius, 400);
  for (int n : {5, 9, 17, 33}) {
    const double d = (length - 2.0 * radius) / (n - 1);
    std::vector<ChainSphere> spheres;
    for (int j = 0; j < n; ++j) spheres.push_back({radius + j * d, radius});
    const SphereChain chain = makeSphereChain(spheres);
    const double bump = bumpDepth(radius, d);
    // The caps are polygons inscribed in the end spheres: those bulge out by the sagitta
    // R (1 - cos(pi / (4 * 400))), about 2e-7 R, which bounds the agreement.
    EXPECT_NEAR(chainDeviation(profile, chain), bump, 1e-6 * radius) << "n " << n << " d " << d;
  }
}

TEST(ChainFromProfile, ConeSpheresAreTheLargestInscribed) {
  const double height = 0.6, radius = 0.15;
  const RevolutionProfile cone{{{0.0, 0.0}, {height, radius}}};
  const double sinHalfAngle = radius / std::hypot(height, radius);
  const ChainFit fit = chainFromProfile(cone, 24);
  ASSERT_EQ(fit.chain.size(), 24);
  for (int k = 0; k < 24; ++k) {
    const double x = (k + 0.5) * height / 24;
    EXPECT_NEAR(fit.chain.radius[k], std::min(x * sinHalfAngle, height - x), 1e-15) << k;
  }
  expectInscribed(cone, fit.chain);
}

RevolutionProfile ogiveProfile() {
  RevolutionProfile p;
  const double noseLength = 0.3, radius = 0.1;
  const double rho = (radius * radius + noseLength * noseLength) / (2.0 * radius);
  for (int i = 0; i <= 16; ++i) {
    const double x = noseLength * i / 16.0, dx = noseLength - x;
    p.points.push_back({x, std::sqrt(rho * rho - dx * dx) + radius - rho});
  }
  p.points.push_back({0.8, radius});
  p.points.push_back({1.0, 0.075});
  return p;
}

TEST(ChainFromProfile, OgiveChainIsInscribed) {
  for (int n : {1, 2, 12, 50}) {
    const ChainFit fit = chainFromProfile(ogiveProfile(), n);
    EXPECT_EQ(fit.chain.size(), n);
    EXPECT_GT(fit.maxDeviation, 0.0);
    expectInscribed(ogiveProfile(), fit.chain);
  }
}

// Tolerance mode: the chain meets the tolerance, and one sphere fewer does not (the bisection
// stops on a pass/fail boundary). The capsule has no rim that inscribed spheres cannot reach,
// so every tolerance is reachable. The interior alone needs the bump depth within tolerance,
// N >= L / sqrt(8 R tol); the caps need more (equal cells put no sphere exactly at a cap
// centre, and the gap at the tip shrinks only linearly with the cell), which is as built.
TEST(ChainFromProfileTolerance, MeetsToleranceAndOneFewerFails) {
  const double radius = 0.1, length = 1.0;
  const RevolutionProfile profile = capsuleProfile(length, radius, 200);
  for (double tolerance : {1e-2, 3e-3, 1e-3}) {
    SCOPED_TRACE(tolerance);
    const ChainFit fit = chainFromProfileTolerance(profile, tolerance);
    const int n = fit.chain.size();
    // Rounded ends: the side deviation (what a tolerance is held to) is the whole deviation.
    EXPECT_LE(fit.sideDeviation, tolerance);
    EXPECT_LE(fit.maxDeviation, tolerance);
    EXPECT_EQ(fit.maxDeviation, chainDeviation(profile, fit.chain));
    ASSERT_GT(n, 1);
    EXPECT_GT(chainFromProfile(profile, n - 1).sideDeviation, tolerance);
    const double estimate = length / std::sqrt(8.0 * radius * tolerance);
    EXPECT_GE(n, 0.9 * estimate);
    expectInscribed(profile, fit.chain);
  }
  // A loose tolerance is met by one sphere.
  EXPECT_EQ(chainFromProfileTolerance(profile, 1.0).chain.size(), 1);
}

// A tolerance that cannot be met says so with the tolerance as given, to the last digit, not
// as "%f" would write it (1e-300 was "0.000000").
TEST(ChainFromProfileTolerance, UnreachableToleranceIsQuotedAsGiven) {
  // A double cone: its deviation stalls at the off-axis corner (0.0054 m from 16 spheres on).
  const RevolutionProfile flatEnded{{{-0.1, 0.0}, {0.0, 0.05}, {0.1, 0.0}}};
  for (double tolerance : {1e-300, 1.2345678901234567e-9}) {
    try {
      chainFromProfileTolerance(flatEnded, tolerance);
      ADD_FAILURE() << "met " << tolerance;
    } catch (const std::invalid_argument& e) {
      char given[32];
      const auto end = std::to_chars(given, given + sizeof given, tolerance).ptr;
      const std::string expected = "tolerance " + std::string(given, end) + " m cannot be met";
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

void expectInvalid(const RevolutionProfile& p, const std::string& needle) {
  try {
    validateProfile(p);
    ADD_FAILURE() << "accepted, expected '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_THROW(chainFromProfile(p, 4), std::invalid_argument);
  EXPECT_THROW(revolutionMassProperties(p), std::invalid_argument);
}

TEST(RevolutionProfile, ValidationErrors) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectInvalid({{{0.0, 1.0}}}, "at least two points");
  expectInvalid({{{0.0, 1.0}, {1.0, nan}}}, "profile point 1: not finite");
  expectInvalid({{{0.0, 1.0}, {1.0, 1.0}, {2.0, -0.1}}}, "profile point 2: negative radius");
  expectInvalid({{{0.0, 1.0}, {1.0, 1.0}, {0.5, 1.0}}}, "profile point 2: x decreases");
  expectInvalid({{{1.0, 1.0}, {1.0, 2.0}}}, "zero length");
  expectInvalid({{{0.0, 0.0}, {1.0, 0.0}}}, "no positive radius");
  // A step (equal x) is allowed.
  EXPECT_NO_THROW(validateProfile({{{0.0, 1.0}, {1.0, 1.0}, {1.0, 0.5}, {2.0, 0.5}}}));
  const RevolutionProfile ok = cylinderProfile(0.0, 1.0, 0.1);
  EXPECT_THROW(chainFromProfile(ok, 0), std::invalid_argument);
  EXPECT_THROW(chainFromProfile(ok, kMaxChainSpheres + 1), std::invalid_argument);
  EXPECT_THROW(chainFromProfileTolerance(ok, 0.0), std::invalid_argument);
  EXPECT_THROW(chainFromProfileTolerance(ok, -1e-3), std::invalid_argument);
  EXPECT_THROW(chainFromProfileTolerance(ok, std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
  EXPECT_THROW(chainFromProfileTolerance(ok, std::numeric_limits<double>::infinity()),
               std::invalid_argument);
}

TEST(RevolutionProfile, ProfileRadius) {
  const RevolutionProfile p{{{0.0, 0.0}, {1.0, 0.5}, {1.0, 0.25}, {2.0, 0.25}}};
  EXPECT_DOUBLE_EQ(profileRadius(p, 0.5), 0.25);
  EXPECT_DOUBLE_EQ(profileRadius(p, 1.0), 0.5);  // at a step: the larger radius
  EXPECT_DOUBLE_EQ(profileRadius(p, 1.5), 0.25);
  EXPECT_EQ(profileRadius(p, -0.1), 0.0);
  EXPECT_EQ(profileRadius(p, 2.1), 0.0);
}

void expectMass(const RevolutionMassProperties& m, double volume, double centroid, double axial,
                double transverse, double relative) {
  EXPECT_NEAR(m.volume, volume, relative * volume);
  EXPECT_NEAR(m.centroidX, centroid, relative * (std::abs(centroid) + std::cbrt(volume)));
  EXPECT_NEAR(m.axialInertia, axial, relative * axial);
  EXPECT_NEAR(m.transverseInertia, transverse, relative * transverse);
}

TEST(RevolutionMassProperties, CylinderClosedForm) {
  const double r = 0.1, l = 1.0, x0 = 0.2;
  const double v = kPi * r * r * l;
  expectMass(revolutionMassProperties(cylinderProfile(x0, l, r)), v, x0 + 0.5 * l, 0.5 * v * r * r,
             v * (3.0 * r * r + l * l) / 12.0, 1e-14);
  // Split in pieces and with a step of zero height: the same solid.
  const RevolutionProfile pieces{{{x0, r}, {x0 + 0.3, r}, {x0 + 0.3, r}, {x0 + l, r}}};
  expectMass(revolutionMassProperties(pieces), v, x0 + 0.5 * l, 0.5 * v * r * r,
             v * (3.0 * r * r + l * l) / 12.0, 1e-14);
}

TEST(RevolutionMassProperties, ConeClosedForm) {
  const double r = 0.15, h = 0.6;
  const double v = kPi * r * r * h / 3.0;
  // Tip at x = 0: centroid 3h/4; I_axial = 3/10 m R^2; I_transverse(c.g.) = 3/20 m R^2 + 3/80 m h^2.
  expectMass(revolutionMassProperties({{{0.0, 0.0}, {h, r}}}), v, 0.75 * h, 0.3 * v * r * r,
             v * (0.15 * r * r + 0.0375 * h * h), 1e-14);
  // Reversed (base first).
  expectMass(revolutionMassProperties({{{0.0, r}, {h, 0.0}}}), v, 0.25 * h, 0.3 * v * r * r,
             v * (0.15 * r * r + 0.0375 * h * h), 1e-14);
}

// A sphere-like profile (polygon inscribed in a circle of radius a): the solid is exact for the
// polygon (frustum volumes), and tends to the sphere's closed form as the polygon refines.
TEST(RevolutionMassProperties, SphereLikeProfile) {
  const double a = 0.3, xc = 0.5;
  for (int m : {64, 1024}) {
    RevolutionProfile p;
    double frustumVolume = 0.0;
    for (int i = 0; i <= m; ++i) {
      const double t = kPi - kPi * i / m;
      p.points.push_back({xc + a * std::cos(t), (i == 0 || i == m) ? 0.0 : a * std::sin(t)});
    }
    for (int i = 0; i + 1 <= m; ++i) {
      const auto& p0 = p.points[i];
      const auto& p1 = p.points[i + 1];
      frustumVolume += kPi * (p1.x - p0.x) * (p0.r * p0.r + p0.r * p1.r + p1.r * p1.r) / 3.0;
    }
    const RevolutionMassProperties mp = revolutionMassProperties(p);
    EXPECT_NEAR(mp.volume, frustumVolume, 1e-14 * frustumVolume);
    const double v = 4.0 / 3.0 * kPi * a * a * a;
    // Inscribed polygon: relative error about (pi / m)^2 / 2 at most.
    const double rel = kPi * kPi / (m * m);
    expectMass(mp, v, xc, 0.4 * v * a * a, 0.4 * v * a * a, rel);
    EXPECT_LT(mp.volume, v);
  }
}

// Closed-form moments of the slab [a, b] of the sphere of radius r centred at c (unit density),
// from the antiderivatives of pi (r^2 - u^2) times 1, x, and of r^4, r^2 x^2 (u = x - c).
struct Moments {
  double volume = 0, first = 0, r4 = 0, x2 = 0;
};
Moments sphereSlab(double c, double r, double a, double b) {
  auto f = [&](double x) {
    const double u = x - c, r2 = r * r;
    Moments m;
    m.volume = kPi * (r2 * u - u * u * u / 3.0);
    m.first = kPi * (r2 * u * u / 2.0 - u * u * u * u / 4.0 + c * (r2 * u - u * u * u / 3.0));
    m.r4 = r2 * r2 * u - 2.0 * r2 * u * u * u / 3.0 + std::pow(u, 5) / 5.0;
    m.x2 = r2 * u * u * u / 3.0 - std::pow(u, 5) / 5.0 + 2.0 * c * (r2 * u * u / 2.0 - std::pow(u, 4) / 4.0) +
           c * c * (r2 * u - u * u * u / 3.0);
    return m;
  };
  const Moments fb = f(b), fa = f(a);
  return {fb.volume - fa.volume, fb.first - fa.first, fb.r4 - fa.r4, fb.x2 - fa.x2};
}

TEST(ChainMassProperties, SingleSphereClosedForm) {
  for (double r : {1e-3, 0.3, 7.0}) {  // 1e-3 at x = 0.4: far from the origin for its size
    const SphereChain c = makeSphereChain({{0.4, r}});
    const double v = 4.0 / 3.0 * kPi * r * r * r;
    expectMass(chainMassProperties(c), v, 0.4, 0.4 * v * r * r, 0.4 * v * r * r, 1e-12);
  }
}

// Two overlapping spheres: the union is each sphere less the cap beyond the plane where their
// surfaces cross; its volume is V1 + V2 minus the lens.
TEST(ChainMassProperties, TwoOverlappingSpheresLensUnion) {
  const double r1 = 0.3, r2 = 0.2, x1 = -0.1, d = 0.35, x2 = x1 + d;
  const double plane = x1 + (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
  const Moments m1 = sphereSlab(x1, r1, x1 - r1, plane), m2 = sphereSlab(x2, r2, plane, x2 + r2);
  const double volume = m1.volume + m2.volume;
  const double lens = kPi * std::pow(r1 + r2 - d, 2) *
                      (d * d + 2 * d * r2 - 3 * r2 * r2 + 2 * d * r1 + 6 * r1 * r2 - 3 * r1 * r1) /
                      (12.0 * d);
  ASSERT_NEAR(volume, 4.0 / 3.0 * kPi * (r1 * r1 * r1 + r2 * r2 * r2) - lens, 1e-15);
  const double centroid = (m1.first + m2.first) / volume;
  const double axial = 0.5 * kPi * (m1.r4 + m2.r4);
  const double transverse = 0.25 * kPi * (m1.r4 + m2.r4) + kPi * (m1.x2 + m2.x2) - volume * centroid * centroid;
  const SphereChain chain = makeSphereChain({{x2, r2}, {x1, r1}});
  expectMass(chainMassProperties(chain), volume, centroid, axial, transverse, 1e-12);

  // Equal spheres: symmetric, centroid midway.
  const SphereChain twins = makeSphereChain({{0.0, 0.2}, {0.3, 0.2}});
  const Moments t1 = sphereSlab(0.0, 0.2, -0.2, 0.15), t2 = sphereSlab(0.3, 0.2, 0.15, 0.5);
  const double tv = t1.volume + t2.volume;
  const double ta = 0.5 * kPi * (t1.r4 + t2.r4);
  const double tt = 0.25 * kPi * (t1.r4 + t2.r4) + kPi * (t1.x2 + t2.x2) - tv * 0.15 * 0.15;
  expectMass(chainMassProperties(twins), tv, 0.15, ta, tt, 1e-12);
}

// A sphere inside another adds nothing; spheres apart add up (parallel axis theorem).
TEST(ChainMassProperties, ContainedAndSeparateSpheres) {
  const double v = 4.0 / 3.0 * kPi * 0.027;  // r = 0.3
  expectMass(chainMassProperties(makeSphereChain({{0.0, 0.3}, {0.05, 0.1}})), v, 0.0, 0.4 * v * 0.09,
             0.4 * v * 0.09, 1e-12);
  const double vs = 4.0 / 3.0 * kPi * 0.001;  // r = 0.1, at x = -0.5 and 0.5
  expectMass(chainMassProperties(makeSphereChain({{-0.5, 0.1}, {0.5, 0.1}})), 2 * vs, 0.0,
             2 * 0.4 * vs * 0.01, 2 * (0.4 * vs * 0.01 + vs * 0.25), 1e-12);
}

}  // namespace
}  // namespace scatter
