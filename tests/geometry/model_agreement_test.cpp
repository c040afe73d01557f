// The assertions behind docs/accuracy.md (issue 4): the reference of the geometry-comparison
// suite is right (closed forms, and the penetration depth as the least projection overlap),
// the fine mesh agrees with it, and the sphere chain converges to it at the order the
// bump-depth formula of model.md section 2 predicts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "bench/accuracy_cases.h"
#include "bench/accuracy_errors.h"
#include "bench/accuracy_mesh.h"
#include "bench/accuracy_reference.h"
#include "bench/accuracy_stats.h"
#include "geometry/canal_surface.h"
#include "geometry/chain_contact.h"
#include "geometry/fcl_geometry.h"
#include "geometry/revolution_profile.h"
#include "geometry/sphere_chain.h"

namespace scatter::accuracy {
namespace {

constexpr double kDeg = meshgen::kPi / 180.0;

std::vector<ContactCase> allFamilies(const RevolutionBody& body, int perFamily, double depth) {
  const double centroidX = bodyMass(body).centroidX;
  std::vector<ContactCase> cases;
  for (Family f : kFamilies) {
    auto some = familyCases(body, centroidX, f, perFamily, depth);
    cases.insert(cases.end(), some.begin(), some.end());
  }
  return cases;
}

Vec3 tilted(const Vec3& n, double angle, double azimuth) {
  const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  return std::cos(angle) * n + std::sin(angle) * (std::cos(azimuth) * e1 + std::sin(azimuth) * e2);
}

// The construction's claim: the least overlap of the two bodies' projections over all
// directions (the penetration depth, by the separating-axis theorem) is the depth the case
// was built with, at the case's normal. Checked directly on f: 2000 random directions, and
// rings of 64 directions about n from 0.1 rad down to 1e-8 rad (local minimality, ridges of f
// included: the cylinder's generators and the base's flat make f kink there).
TEST(ModelAgreement, ReferenceDepthIsTheLeastProjectionOverlap) {
  const RevolutionBody body = submunitionBody();
  for (const ContactCase& c : allFamilies(body, 6, kDepth)) {
    SCOPED_TRACE(c.family);
    EXPECT_NEAR(projectionOverlap(body, c.a, body, c.b, c.normal), kDepth, 1e-15);
    detail::Draw draw(7);
    for (int i = 0; i < 2000; ++i) {
      const Vec3 u = draw.inBall(1.0).normalized();
      ASSERT_GE(projectionOverlap(body, c.a, body, c.b, u), kDepth - 1e-14);
    }
    for (double angle = 0.1; angle > 1e-8; angle /= 3.0)
      for (int k = 0; k < 64; ++k)
        ASSERT_GE(projectionOverlap(body, c.a, body, c.b, tilted(c.normal, angle, 0.0982 * k)),
                  kDepth - 1e-14)
            << angle;
  }
  // The check has teeth: a case pushed deeper than the body's curvature allows (the tip
  // of the ogive, radius of curvature 0 there, into a flat base) separates along another
  // direction for less than the depth it was built with.
  const SurfaceSpec tip{3, 0.999, 0.0}, base{0, 0.1, 0.0};
  const ContactCase deep = touchingCase(body, tip, body, base, Mat3::Identity(), 0.3, false, 0.05);
  double least = INFINITY;
  detail::Draw draw(9);
  for (int i = 0; i < 20000; ++i)
    least = std::min(least, projectionOverlap(body, deep.a, body, deep.b, draw.inBall(1.0).normalized()));
  EXPECT_LT(least, 0.05 - 1e-4);
}

// Sphere on sphere: the centres are 2r - depth apart along the normal, and a one-sphere chain
// on each (the exact model of a sphere) reproduces the reference contact. Positions up to 1 m
// from the origin: 1e-14 m is a few ulps of them.
TEST(ModelAgreement, ReferenceMatchesSphereSphereClosedForm) {
  const double r = 0.05, depth = 1e-3;
  const RevolutionBody sphere = sphereBody(r);
  detail::Draw draw(11);
  const SphereChain one = makeSingleSphere(r);
  for (int i = 0; i < 50; ++i) {
    const SurfaceSpec sa{0, draw.uniform(0.01, 0.99), draw.uniform(0, 6.28)};
    const SurfaceSpec sb{0, draw.uniform(0.01, 0.99), draw.uniform(0, 6.28)};
    const ContactCase c = touchingCase(sphere, sa, sphere, sb, draw.rotation(),
                                       draw.uniform(-3, 3), false, depth, draw.inBall(1.0));
    const Vec3 centreA = c.a.origin + r * c.a.axis(), centreB = c.b.origin + r * c.b.axis();
    EXPECT_NEAR((centreA - centreB).norm(), 2 * r - depth, 1e-14);
    EXPECT_LT(angleDeg(centreA - centreB, c.normal), 1e-12);
    const auto chain = chainContact({&one, centreA, c.a.axis()}, {&one, centreB, c.b.axis()});
    ASSERT_TRUE(chain.has_value());
    EXPECT_LT((chain->point - c.point).norm(), 1e-14);
    EXPECT_LT(angleDeg(chain->normal, c.normal), 1e-12);
    EXPECT_NEAR(chain->depth, depth, 1e-14);
  }
}

// Parallel cylinders side by side: the axes are parallel, 2r - depth apart, the normal joins
// them; chains with aligned spheres touch pair by pair at exactly that depth, and their
// averaged point and normal are the reference's by symmetry.
TEST(ModelAgreement, ReferenceMatchesParallelCylindersClosedForm) {
  const double length = 0.3, r = 0.03, depth = 0.5e-3;
  const RevolutionBody cylinder = cylinderBody(length, r);
  const ChainFit fit = chainFromProfile(profileOf(cylinder), 24);
  detail::Draw draw(13);
  for (int i = 0; i < 20; ++i) {
    const SurfaceSpec sa{1, 0.5, draw.uniform(0, 6.28)}, sb{1, 0.5, draw.uniform(0, 6.28)};
    const ContactCase c = touchingCase(cylinder, sa, cylinder, sb, draw.rotation(), 0.0, true,
                                       depth, draw.inBall(1.0));
    EXPECT_LT(c.a.axis().cross(c.b.axis()).norm(), 1e-15);
    EXPECT_GT(c.a.axis().dot(c.b.axis()), 0.0);
    const Vec3 between = c.a.origin - c.b.origin;
    const Vec3 offset = between - between.dot(c.b.axis()) * c.b.axis();
    EXPECT_NEAR(offset.norm(), 2 * r - depth, 1e-15);
    EXPECT_LT(angleDeg(offset, c.normal), 1e-12);
    const auto chain = chainContact({&fit.chain, c.a.origin, c.a.axis()}, {&fit.chain, c.b.origin, c.b.axis()});
    ASSERT_TRUE(chain.has_value());
    const int full = static_cast<int>(std::count_if(fit.chain.radius.begin(), fit.chain.radius.end(),
                                                    [&](double rho) { return rho > r - depth / 2; }));
    EXPECT_EQ(full, 20);  // the two spheres at each flat end are smaller and do not reach
    EXPECT_EQ(chain->touchingPairs, full);
    EXPECT_NEAR(chain->depth, depth, 1e-14);
    EXPECT_LT(angleDeg(chain->normal, c.normal), 1e-9);
    EXPECT_LT((chain->point - c.point).norm(), 1e-12);
  }
}

// Separated by a gap g along the common normal, the true distance is g exactly; an inscribed
// mesh is farther, by at most both meshes' deviation. The fine mesh (the bundled 96 x 128)
// agrees with the reference within that bound, and the error falls with the tessellation at
// about the chord sagitta's order 2.
TEST(ModelAgreement, FineMeshDistanceAgreesWithReference) {
  const RevolutionBody body = submunitionBody();
  const double gap = 1e-3;
  std::vector<ContactCase> cases = allFamilies(body, 4, -gap);
  struct Tessellation {
    int along, around;
  };
  std::vector<double> ns, medians;
  for (const Tessellation t : {Tessellation{16, 16}, Tessellation{32, 32}, Tessellation{64, 64},
                               Tessellation{96, 128}}) {
    const FclGeometry mesh = FclGeometry::fromMesh(submunitionMesh(t.along, t.around));
    const double bound = 2.0 * submunitionMeshDeviation(t.along, t.around);
    std::vector<double> errors;
    for (const ContactCase& c : cases) {
      const FclSeparation s = fclDistance(mesh, {c.a.origin, c.a.rotation}, mesh, {c.b.origin, c.b.rotation});
      EXPECT_GE(s.distance, gap - 1e-9) << c.family;  // inscribed, and lofted in double (no float STL): never nearer
      EXPECT_LE(s.distance, gap + bound) << c.family << " " << t.around;
      errors.push_back(s.distance - gap);
    }
    if (t.along == t.around) ns.push_back(t.around), medians.push_back(quantile(errors, 0.5));
    // The fine mesh: within both rings' chord sagitta (0.018 mm) and 10 um of meridian chords.
    if (t.around == 128) EXPECT_LT(quantile(errors, 1.0), 2.0 * 0.03 * (1 - std::cos(meshgen::kPi / 128)) + 1e-5);
  }
  const double order = convergenceOrder(ns, medians);
  EXPECT_GT(order, 1.5);
  EXPECT_LT(order, 2.5);
}

// The chain converges to the reference: at a depth every chain from 32 spheres on reaches
// (1 mm, against twice the bump of 0.37 mm at N = 32), the median depth error falls as N^-2
// like the bump depth d^2/(8 rho) and stays within twice it; the normal error falls as N^-1,
// the order of the bump's slope d/(2 rho); the impulse error falls.
TEST(ModelAgreement, ChainErrorFallsWithSphereCountAtTheBumpOrder) {
  const RevolutionBody body = submunitionBody();
  const double depth = 1e-3;
  const BodyMass mass = bodyMass(body);
  std::vector<ContactCase> cases;
  for (Family f : {Family::kSideGlancing, Family::kNearParallel}) {
    auto some = familyCases(body, mass.centroidX, f, 16, depth);
    cases.insert(cases.end(), some.begin(), some.end());
  }
  const RevolutionProfile profile = profileOf(body);
  std::vector<double> ns, depthErrors, normalErrors, impulseErrors;
  for (int n : {32, 64, 128, 256}) {
    const ChainFit fit = chainFromProfile(profile, n);
    std::vector<CaseErrors> errors;
    for (const ContactCase& c : cases) {
      const auto contact = chainContact({&fit.chain, c.a.origin, c.a.axis()}, {&fit.chain, c.b.origin, c.b.axis()});
      ASSERT_TRUE(contact.has_value()) << n << " " << c.family;
      errors.push_back(caseErrors(c, mass, referenceCollision(c, mass), contact));
    }
    const ErrorSummary s = summarise(errors);
    const double bump = bumpDepth(meshgen::kRadius, meshgen::kLength / n);
    EXPECT_LT(s.depthMedian, 2.0 * bump) << n;
    ns.push_back(n), depthErrors.push_back(s.depthMedian), normalErrors.push_back(s.normalMedian);
    impulseErrors.push_back(s.impulseMedian);
  }
  const double depthOrder = convergenceOrder(ns, depthErrors);
  EXPECT_GT(depthOrder, 1.6);
  EXPECT_LT(depthOrder, 2.4);
  const double normalOrder = convergenceOrder(ns, normalErrors);  // the bump's slope: 1
  EXPECT_GT(normalOrder, 0.7);
  EXPECT_LT(normalOrder, 1.6);
  EXPECT_GT(convergenceOrder(ns, impulseErrors), 0.5);
}

// The canal surface is exact on the cylinder and on the ogive (rho(s) exact piece by piece, the
// ogive's arc detected from its chords), so where both contact points lie there it reproduces
// the reference contact and collision to round-off; its fixed limits (the boattail shoulder
// rounded, the flat base's rim out of reach) are outside these families.
TEST(ModelAgreement, CanalMatchesReferenceOnCylinderAndOgive) {
  const RevolutionBody body = submunitionBody();
  const BodyMass mass = bodyMass(body);
  const CanalSurface canal = canalFromProfile(profileOf(body, 1e-5), 1e-3);
  EXPECT_LE(canal.pieceCount(), 8);  // the ogive is one arc piece, not 27 chords
  for (Family f : {Family::kSideGlancing, Family::kNoseIntoSide, Family::kNearParallel}) {
    for (const ContactCase& c : familyCases(body, mass.centroidX, f, 16)) {
      SCOPED_TRACE(c.family);
      const auto contact = canalContact({&canal, c.a.origin, c.a.axis()}, {&canal, c.b.origin, c.b.axis()});
      ASSERT_TRUE(contact.has_value());
      const CaseErrors e = caseErrors(c, mass, referenceCollision(c, mass), contact);
      EXPECT_LT(e.normalDeg, 1e-6);
      EXPECT_LT(e.depth, 1e-12);
      if (c.a.axis().cross(c.b.axis()).norm() < 1e-12) {
        // Exactly parallel: a line contact. The canal takes the middle of its valley of
        // deepest pairs, which starts 2.97 mm past the shoulder it rounds (x = 0.043 m, where
        // the boattail's distance reaches 0.03 m); the reference, the middle of the true
        // cylinder (x = 0.125 m). They differ by half of that, by definition, not by error.
        EXPECT_NEAR(e.point, 0.5 * (0.0429705 - 0.04), 2e-5);
        continue;
      }
      EXPECT_LT(e.point, 1e-9);
      EXPECT_LT(e.impulse, 1e-9);
      EXPECT_LT(e.velocity, 1e-9);
      EXPECT_LT(e.rate, 1e-7);
    }
  }
}

// Every reported figure is finite, for every family, with a model that misses (a coarse
// chain) and one that always finds a contact.
TEST(ModelAgreement, ErrorsAreFiniteForFoundAndMissedContacts) {
  const RevolutionBody body = submunitionBody();
  const BodyMass mass = bodyMass(body);
  const ChainFit coarse = chainFromProfile(profileOf(body), 6);
  int missed = 0;
  for (const ContactCase& c : allFamilies(body, 8, kDepth)) {
    const Collision reference = referenceCollision(c, mass);
    ASSERT_GT(reference.impulse, 0.0) << c.family;
    const auto contact = chainContact({&coarse.chain, c.a.origin, c.a.axis()},
                                      {&coarse.chain, c.b.origin, c.b.axis()});
    missed += contact ? 0 : 1;
    const CaseErrors e = caseErrors(c, mass, reference, contact);
    for (double v : {e.point, e.normalDeg, e.depth, e.impulse, e.velocity, e.rate})
      EXPECT_TRUE(std::isfinite(v)) << c.family;
    if (!contact) {
      EXPECT_EQ(e.impulse, 1.0);
      EXPECT_DOUBLE_EQ(e.velocity, 1.0);
    }
    const CaseErrors exact = caseErrors(c, mass, reference, ElementContact{c.point, {}, c.normal, c.depth, 1});
    EXPECT_EQ(exact.impulse, 0.0);
    EXPECT_EQ(exact.velocity, 0.0);
    EXPECT_EQ(exact.rate, 0.0);
  }
  EXPECT_GT(missed, 0);
}

}  // namespace
}  // namespace scatter::accuracy
