// The canal surface (geometry/canal_surface.h): rho(s) against closed forms, the contact
// against closed forms (spheres, capsules, cylinders parallel and crossed, a cone), against
// dense sphere chains as N grows, and fixed-seed random properties.
#include "geometry/canal_surface.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/chain_contact.h"
#include "geometry/revolution_profile.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

using testing::Random;

CanalSurface capsule(double length, double radius) {
  // Constant rho on [0, L]: the spheres sweep a capsule (a cylinder with hemispherical ends).
  CanalSurface canal;
  canal.knots = {0.0, length};
  CanalPiece piece;
  piece.alpha = radius;
  canal.pieces = {piece};
  canal.maxRadius = radius;
  return canal;
}

RevolutionProfile cylinderProfile(double length, double radius) {
  return {{{0.0, radius}, {length, radius}}};
}

// Closest points of segments p0 + s u (s in [0, 1]) and q0 + t v (t in [0, 1]), by dense
// sampling of s and the exact clamped t for each: an oracle independent of canal_surface.
double segmentDistance(const Vec3& p0, const Vec3& u, const Vec3& q0, const Vec3& v) {
  double best = 1e300;
  auto tryS = [&](double s) {
    const Vec3 p = p0 + s * u;
    const double t = std::clamp((p - q0).dot(v) / v.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - q0 - t * v).norm());
  };
  // Ternary search on a convex function of s (distance to a segment is convex).
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    const Vec3 a = p0 + m1 * u, b = p0 + m2 * u;
    const double ta = std::clamp((a - q0).dot(v) / v.squaredNorm(), 0.0, 1.0);
    const double tb = std::clamp((b - q0).dot(v) / v.squaredNorm(), 0.0, 1.0);
    if ((a - q0 - ta * v).norm() < (b - q0 - tb * v).norm()) hi = m2; else lo = m1;
  }
  tryS(0.5 * (lo + hi));
  tryS(0.0);
  tryS(1.0);
  return best;
}

void expectFinite(const ElementContact& c) {
  EXPECT_TRUE(c.point.allFinite());
  EXPECT_TRUE(c.pointFromB.allFinite());
  EXPECT_TRUE(c.normal.allFinite());
  EXPECT_NEAR(c.normal.norm(), 1.0, 1e-12);
  EXPECT_TRUE(std::isfinite(c.depth));
}

TEST(CanalRadius, CylinderIsDistanceToTheClosedProfile) {
  const CanalSurface canal = canalFromProfile(cylinderProfile(0.2, 0.03), 0.03);
  // rho = min(s, r, L - s): the flat ends are at distance s and L - s.
  for (double s : {0.0, 0.01, 0.03, 0.1, 0.17, 0.19, 0.2})
    EXPECT_NEAR(canalRadius(canal, s).rho, std::min({s, 0.03, 0.2 - s}), 1e-15) << s;
  EXPECT_TRUE(canal.concaveRadius);
  EXPECT_NEAR(canal.maxRadius, 0.03, 1e-12);
}

TEST(CanalRadius, SampledTangentOgiveIsTakenAsItsArc) {
  // Tangent ogive of radius R = 0.15 from the cylinder r = 0.03 at x = 0.21 to the tip at
  // 0.30: centre (0.21, -0.12). Inside it rho(s) = R - sqrt((s - 0.21)^2 + 0.12^2), smooth.
  RevolutionProfile profile{{{0.0, 0.022}, {0.04, 0.03}, {0.21, 0.03}}};
  for (int k = 1; k <= 24; ++k) {
    const double x = 0.21 + 0.09 * k / 24.0;
    profile.points.push_back({x, std::sqrt(0.15 * 0.15 - (x - 0.21) * (x - 0.21)) - 0.12});
  }
  profile.points.back().r = 0.0;
  const CanalSurface canal = canalFromProfile(profile, 5e-4);
  for (double s : {0.22, 0.24, 0.26}) {
    const CanalRadius r = canalRadius(canal, s);
    const double q = std::hypot(s - 0.21, 0.12);
    EXPECT_NEAR(r.rho, 0.15 - q, 1e-12) << s;
    EXPECT_NEAR(r.slope, -(s - 0.21) / q, 1e-12) << s;
  }
  EXPECT_TRUE(canal.concaveRadius);
  // The surface's normal is continuous at the tangent point: rho' is (about) 0 both sides.
  EXPECT_NEAR(canalRadius(canal, 0.2099).slope, 0.0, 1e-9);
}

TEST(CanalRadius, ShoulderRoundingIsTheClosedForm) {
  // Cylinder r = 0.03 to x = 0.1, cone to a point at x = 0.2 (turn theta = atan(0.3)): the
  // sphere touching both sides leaves the corner rho (1/cos(theta/2) - 1) inside.
  const RevolutionProfile profile{{{0.0, 0.03}, {0.1, 0.03}, {0.2, 0.0}}};
  const double theta = std::atan(0.3);
  const double expected = 0.03 * (1.0 / std::cos(0.5 * theta) - 1.0);
  const CanalSurface canal = canalFromProfile(profile, 1e-3);
  EXPECT_NEAR(canalDeviation(profile, canal), expected, 2e-3 * expected);
  EXPECT_THROW(canalFromProfile(profile, 0.5 * expected), std::invalid_argument);
  EXPECT_THROW(canalFromProfile(profile, 0.0), std::invalid_argument);
  // Every chain of inscribed spheres is inside the canal, so deviates at least as much.
  for (int n : {8, 64, 256})
    EXPECT_GE(chainFromProfile(profile, n).sideDeviation, canalDeviation(profile, canal) * 0.999);
}

TEST(CanalRadius, BoundingVolumesHoldEverySphere) {
  const RevolutionProfile profile{{{0.0, 0.022}, {0.04, 0.03}, {0.21, 0.03}, {0.3, 0.0}}};
  const CanalSurface canal = canalFromProfile(profile, 1e-3);
  const BoundingSphere sphere = canalBoundingSphere(canal);
  const BoundingCylinder cylinder = canalBoundingCylinder(canal);
  for (int i = 0; i <= 1000; ++i) {
    const double s = canal.s0() + (canal.s1() - canal.s0()) * i / 1000.0;
    const double rho = canalRadius(canal, s).rho;
    EXPECT_LE(std::abs(s - sphere.centerBody.x()) + rho, sphere.radius);
    EXPECT_LE(std::abs(s - cylinder.centerBody.x()) + rho, 0.5 * cylinder.length * (1 + 1e-12));
    EXPECT_LE(rho, cylinder.radius);
  }
  EXPECT_NEAR(cylinder.length, 0.3, 1e-12);  // both ends have rho = 0 at s0 and s1
  EXPECT_NEAR(sphere.radius, std::hypot(0.15, 0.022), 1e-9);  // the base disc's rim
  // A cone's base disc (r = 0.04) is wider than its largest sphere: the volumes hold it.
  const CanalSurface cone = canalFromProfile({{{0.0, 0.04}, {0.03, 0.0}}}, 0.05);
  EXPECT_LT(cone.maxRadius, 0.02);
  const BoundingCylinder coneCylinder = canalBoundingCylinder(cone);
  EXPECT_GE(coneCylinder.radius, 0.04);
  const BoundingSphere coneSphere = canalBoundingSphere(cone);
  EXPECT_GE(coneSphere.radius, std::hypot(coneSphere.centerBody.x(), 0.04));
}

TEST(CanalContact, TwoSpheresAreTheSpherePairClosedForm) {
  const CanalSurface a = canalSphere(0.0, 0.05), b = canalSphere(0.1, 0.03);
  // B's sphere is at s = 0.1 on its axis: 0.03 along x and 0.05 below A's centre.
  const Vec3 originA(1.0, 2.0, 3.0), originB = originA + Vec3(-0.07, 0.0, -0.05);
  const auto c = canalContact({&a, originA, Vec3::UnitX()}, {&b, originB, Vec3::UnitX()});
  const Vec3 centerA = originA, centerB = originB + 0.1 * Vec3::UnitX();
  const double distance = (centerA - centerB).norm();
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.08 - distance, 1e-15);
  EXPECT_LT((c->normal - (centerA - centerB) / distance).norm(), 1e-14);
  const Vec3 point = centerB + (0.03 - 0.5 * c->depth) * c->normal;
  EXPECT_LT((c->point - point).norm(), 1e-14);
  EXPECT_FALSE(canalContact({&a, originA + Vec3(0, 0, 0.1), Vec3::UnitX()},
                            {&b, originB, Vec3::UnitX()}));
}

TEST(CanalContact, CapsulesAreTheSegmentDistance) {
  Random random(41);
  int contacts = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double la = random.uniform(0.01, 0.3), lb = random.uniform(0.01, 0.3);
    const double ra = random.uniform(0.005, 0.05), rb = random.uniform(0.005, 0.05);
    const CanalSurface a = capsule(la, ra), b = capsule(lb, rb);
    const Vec3 axisA = random.unitVector(), axisB = random.unitVector();
    const Vec3 originA = random.inBox(0.1), originB = random.inBox(0.1);
    const double distance = segmentDistance(originA, la * axisA, originB, lb * axisB);
    const auto c = canalContact({&a, originA, axisA}, {&b, originB, axisB});
    if (distance > ra + rb + 1e-12) {
      EXPECT_FALSE(c) << trial;
      continue;
    }
    if (distance < 1e-6) continue;  // axes crossing: the normal is the fallback's
    ASSERT_TRUE(c) << trial;
    ++contacts;
    expectFinite(*c);
    EXPECT_NEAR(c->depth, ra + rb - distance, 1e-12 * (1 + distance)) << trial;
  }
  EXPECT_GT(contacts, 300);
}

TEST(CanalContact, ParallelCylindersSideBySideTouchAtTheMiddleOfTheOverlap) {
  const CanalSurface canal = canalFromProfile(cylinderProfile(0.2, 0.03), 0.03);
  // A's axis 0.05 above B's, shifted 0.06 along x: the overlap of the straight parts is
  // x in [0.09, 0.17] of B's s (both straight from s = 0.03 to 0.17).
  const Vec3 originA(0.06, 0.0, 0.05);
  for (double sign : {1.0, -1.0}) {
    const Vec3 axisA = sign * Vec3::UnitX();
    const Vec3 oA = sign > 0 ? originA : Vec3(originA + Vec3(0.2, 0, 0));
    const auto c = canalContact({&canal, oA, axisA}, {&canal, Vec3::Zero(), Vec3::UnitX()});
    ASSERT_TRUE(c);
    EXPECT_NEAR(c->depth, 0.01, 1e-14);
    EXPECT_LT((c->normal - Vec3::UnitZ()).norm(), 1e-14);
    EXPECT_NEAR(c->point.x(), 0.13, 1e-9);
    EXPECT_NEAR(c->point.z(), 0.025, 1e-14);
  }
}

TEST(CanalContact, CrossedCylindersTouchOnTheCommonPerpendicular) {
  const CanalSurface canal = canalFromProfile(cylinderProfile(0.2, 0.03), 0.03);
  // Both centred at their middles (s = 0.1), axes x and y, 0.055 apart in z.
  const Vec3 originA = Vec3(0.0, -0.1, 0.055), originB(-0.1, 0.0, 0.0);
  const auto c = canalContact({&canal, originA, Vec3::UnitY()}, {&canal, originB, Vec3::UnitX()});
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.005, 1e-14);
  EXPECT_LT((c->normal - Vec3::UnitZ()).norm(), 1e-14);
  EXPECT_LT((c->point - Vec3(0, 0, 0.0275)).norm(), 1e-12);
}

TEST(CanalContact, SphereAgainstConeSideIsTheDistanceToTheSide) {
  // Cone of base radius 0.04 at x = 0 to the tip at x = 0.12. A sphere of radius 0.01 whose
  // centre is at distance 0.008 outside the slant side, beside its middle.
  const RevolutionProfile profile{{{0.0, 0.04}, {0.12, 0.0}}};
  const CanalSurface cone = canalFromProfile(profile, 0.05);
  const Vec3 along = Vec3(0.12, -0.04, 0).normalized(), out = Vec3(0.04, 0.12, 0).normalized();
  const Vec3 foot = Vec3(0.0, 0.04, 0.0) + 0.5 * Vec3(0.12, -0.04, 0).norm() * along;
  const CanalSurface ball = canalSphere(0.0, 0.01);
  const auto c = canalContact({&ball, foot + 0.008 * out, Vec3::UnitX()},
                              {&cone, Vec3::Zero(), Vec3::UnitX()});
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.002, 1e-14);
  EXPECT_LT((c->normal - out).norm(), 1e-13);
  // And the chain of that cone reaches the same answer as it is refined.
  double previous = 1.0;
  for (int n : {32, 128, 512}) {
    const SphereChain chain = canalChain(cone, n);
    const SphereChain one = makeSingleSphere(0.01);
    const auto k = chainContact({&one, foot + 0.008 * out, Vec3::UnitX()},
                                {&chain, Vec3::Zero(), Vec3::UnitX()});
    const double error = k ? std::abs(k->depth - c->depth) : 0.002;
    EXPECT_LE(error, previous * 1.01) << n;
    previous = error;
  }
  EXPECT_LT(previous, 2e-5);
}

// A profile sampled as finely as a CAD export (thousands of points) must give the same
// contact as a coarse one: the ogive is still found as its arc, and a long run of pieces
// (a dense cone: every point a piece) is crossed by the descent, not cut off by it.
RevolutionProfile denseOgiveProfile(int samples) {
  RevolutionProfile profile{{{0.0, 0.022}, {0.04, 0.03}, {0.21, 0.03}}};
  for (int k = 1; k <= samples; ++k) {
    const double x = 0.21 + 0.09 * k / samples;
    profile.points.push_back({x, std::sqrt(0.15 * 0.15 - (x - 0.21) * (x - 0.21)) - 0.12});
  }
  profile.points.back().r = 0.0;
  return profile;
}

TEST(CanalContact, FinelySampledOgiveGivesTheCoarseContact) {
  const CanalSurface coarse = canalFromProfile(denseOgiveProfile(24), 5e-4);
  const CanalSurface dense = canalFromProfile(denseOgiveProfile(2800), 5e-4);
  EXPECT_LT(dense.pieceCount(), 40) << "the dense ogive is not taken as one arc";
  Random random(41);
  int found = 0;
  for (int trial = 0; trial < 64; ++trial) {
    // A cylinder pressed 0.3 mm into the ogive's side at a random station and roll.
    const double x = 0.22 + 0.06 * random.uniform(0.0, 1.0);
    const double surfaceR = std::sqrt(0.15 * 0.15 - (x - 0.21) * (x - 0.21)) - 0.12;
    const double roll = random.uniform(0.0, 2.0 * M_PI);
    const Vec3 radial(0.0, std::cos(roll), std::sin(roll));
    const Vec3 normal = (Vec3(x - 0.21, 0, 0) + (surfaceR + 0.12) * radial).normalized();
    const Vec3 surface = Vec3(x, 0, 0) + surfaceR * radial;
    const Vec3 axisB = normal.cross(Vec3::UnitX()).normalized();
    const CanalSurface rod = canalFromProfile(cylinderProfile(0.2, 0.01), 0.01);
    const Vec3 originB = surface + (0.01 - 3e-4) * normal - 0.1 * axisB;
    const auto a = canalContact({&rod, originB, axisB}, {&coarse, Vec3::Zero(), Vec3::UnitX()});
    const auto b = canalContact({&rod, originB, axisB}, {&dense, Vec3::Zero(), Vec3::UnitX()});
    ASSERT_TRUE(a) << trial;
    ASSERT_TRUE(b) << trial;
    ++found;
    EXPECT_NEAR(b->depth, a->depth, 1e-9) << trial;
    EXPECT_LT((b->normal - a->normal).norm(), 1e-7) << trial;
    EXPECT_LT((b->point - a->point).norm(), 1e-7) << trial;
  }
  EXPECT_EQ(found, 64);
}

TEST(CanalContact, DenseConeIsCrossedPieceByPiece) {
  // The cone of SphereAgainstConeSideIsTheDistanceToTheSide given as 1000 collinear points
  // (merged into one side, so the base's side band covers the side by the rim), and as 1000
  // points that zig-zag by 1e-9 m (1000 pieces the descent must cross): the same closed form.
  // At f = 0.2 the sphere's centre lies behind the base's plane but outside the side: the
  // face must not claim it.
  RevolutionProfile profile;
  for (int k = 0; k <= 1000; ++k)
    profile.points.push_back({0.12 * k / 1000.0, 0.04 * (1.0 - k / 1000.0)});
  RevolutionProfile zigzag = profile;
  for (std::size_t k = 1; k + 1 < zigzag.points.size(); ++k)
    zigzag.points[k].r -= (k % 2) * 1e-9;
  const CanalSurface merged = canalFromProfile(profile, 0.05);
  EXPECT_LE(merged.pieceCount(), 4);
  const CanalSurface pieces = canalFromProfile(zigzag, 0.05);
  EXPECT_GT(pieces.pieceCount(), 500);
  const Vec3 along = Vec3(0.12, -0.04, 0).normalized(), out = Vec3(0.04, 0.12, 0).normalized();
  const CanalSurface ball = canalSphere(0.0, 0.01);
  // The zig-zag's side band is one sample long (the band follows the segment at the rim), so
  // by the rim (f = 0.2) only the merged cone is exact: a stated limit of the strips.
  for (const auto& [cone, f] : {std::pair{&merged, 0.2}, std::pair{&merged, 0.5},
                                std::pair{&merged, 0.8}, std::pair{&pieces, 0.5},
                                std::pair{&pieces, 0.8}}) {
    const Vec3 foot = Vec3(0.0, 0.04, 0.0) + f * Vec3(0.12, -0.04, 0).norm() * along;
    const auto c = canalContact({&ball, foot + 0.008 * out, Vec3::UnitX()},
                                {cone, Vec3::Zero(), Vec3::UnitX()});
    ASSERT_TRUE(c) << f;
    const double zigzagSlack = cone == &pieces ? 2e-9 : 1e-12;
    EXPECT_NEAR(c->depth, 0.002, zigzagSlack) << f;
    EXPECT_LT((c->normal - out).norm(), cone == &pieces ? 1e-6 : 1e-9) << f;
  }
}

TEST(CanalContact, DenseChainsConvergeToTheCanal) {
  // The submunition with a cone nose, crossed at random over its side: as N grows the
  // chain's deepest overlap approaches the canal's depth from below (the chain is inside the
  // canal), and the averaged normal approaches the canal's normal.
  const RevolutionProfile profile{{{0.0, 0.022}, {0.04, 0.03}, {0.21, 0.03}, {0.3, 0.0}}};
  const CanalSurface canal = canalFromProfile(profile, 1e-3);
  Random random(7);
  double depthError[4] = {0, 0, 0, 0}, angle[4] = {0, 0, 0, 0};
  const int counts[4] = {16, 64, 256, 1024};
  SphereChain chains[4];
  // canalChain places spheres as chainFromProfile does (the profile has no arcs), without
  // chainFromProfile's deviation check, which costs N^2.
  for (int i = 0; i < 4; ++i) chains[i] = canalChain(canal, counts[i]);
  int cases = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vec3 axisA = random.unitVector();
    const Vec3 axisB = (axisA.cross(random.unitVector())).normalized();  // crossed, 90 degrees
    const Vec3 originB = -0.15 * axisB + random.inBox(0.01);
    const Vec3 normal = axisA.cross(axisB).normalized();
    const Vec3 originA = -0.15 * axisA + 0.056 * normal;
    const auto c = canalContact({&canal, originA, axisA}, {&canal, originB, axisB});
    if (!c || c->depth < 0.003) continue;  // deep enough for the 16-sphere chains' bumps
    ++cases;
    for (int i = 0; i < 4; ++i) {
      const auto k = chainContact({&chains[i], originA, axisA}, {&chains[i], originB, axisB});
      ASSERT_TRUE(k);
      EXPECT_LE(k->depth, c->depth + 1e-12);
      depthError[i] = std::max(depthError[i], c->depth - k->depth);
      angle[i] = std::max(angle[i], std::acos(std::min(1.0, k->normal.dot(c->normal))));
    }
  }
  ASSERT_GT(cases, 20);
  for (int i = 1; i < 4; ++i) {
    EXPECT_LT(depthError[i], depthError[i - 1]);
    EXPECT_LT(angle[i], angle[i - 1] + 1e-6);
  }
  EXPECT_LT(depthError[3], 1e-5);
  EXPECT_LT(angle[3], 1e-3);
}

TEST(CanalContact, SwappingTheBodiesFlipsTheNormal) {
  const RevolutionProfile profile{{{0.0, 0.022}, {0.04, 0.03}, {0.21, 0.03}, {0.3, 0.0}}};
  const CanalSurface canal = canalFromProfile(profile, 1e-3);
  Random random(11);
  int contacts = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 axisA = random.unitVector(), axisB = random.unitVector();
    const Vec3 originA = random.inBox(0.12), originB = random.inBox(0.12);
    const auto ab = canalContact({&canal, originA, axisA}, {&canal, originB, axisB});
    const auto ba = canalContact({&canal, originB, axisB}, {&canal, originA, axisA});
    ASSERT_EQ(ab.has_value(), ba.has_value()) << trial;
    if (!ab) continue;
    ++contacts;
    expectFinite(*ab);
    if (ab->depth < 0.02) {  // deep crossings may have several equally deep pairs
      EXPECT_NEAR(ab->depth, ba->depth, 1e-12) << trial;
      EXPECT_LT((ab->normal + ba->normal).norm(), 1e-6) << trial;
      EXPECT_LT((ab->point - ba->point).norm(), 1e-6) << trial;
    }
  }
  EXPECT_GT(contacts, 300);
}

TEST(CanalContact, RigidMotionMovesTheContactWithTheBodies) {
  const RevolutionProfile profile{{{0.0, 0.022}, {0.04, 0.03}, {0.21, 0.03}, {0.3, 0.0}}};
  const CanalSurface canal = canalFromProfile(profile, 1e-3);
  Random random(12);
  int contacts = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Vec3 axisA = random.unitVector(), axisB = random.unitVector();
    const Vec3 originA = random.inBox(0.1), originB = random.inBox(0.1);
    const auto c = canalContact({&canal, originA, axisA}, {&canal, originB, axisB});
    if (!c || c->depth > 0.02) continue;
    ++contacts;
    const Mat3 R = random.rotation().toRotationMatrix();
    const Vec3 shift = random.inBox(1e3);
    const auto moved = canalContact({&canal, R * originA + shift, R * axisA},
                                    {&canal, R * originB + shift, R * axisB});
    ASSERT_TRUE(moved) << trial;
    EXPECT_NEAR(moved->depth, c->depth, 1e-9) << trial;
    EXPECT_LT((moved->normal - R * c->normal).norm(), 1e-6) << trial;
    EXPECT_LT((moved->pointFromB - R * c->pointFromB).norm(), 1e-7) << trial;
  }
  EXPECT_GT(contacts, 60);
}

TEST(CanalContact, DegenerateOverlapsHaveFiniteFallbacks) {
  const CanalSurface canal = canalFromProfile(cylinderProfile(0.2, 0.03), 0.03);
  const CanalPlacement b{&canal, Vec3::Zero(), Vec3::UnitX()};
  // Coincident: the same placement. Parallel, concentric: +z by chainFallbackNormal.
  const auto same = canalContact(b, b);
  ASSERT_TRUE(same);
  expectFinite(*same);
  EXPECT_NEAR(same->depth, 0.06, 1e-14);
  // Coaxial, end to end, overlapping by 0.01: the normal is along the axis.
  const auto ends = canalContact({&canal, Vec3(0.19, 0, 0), Vec3::UnitX()}, b);
  ASSERT_TRUE(ends);
  expectFinite(*ends);
  EXPECT_LT((ends->normal - Vec3::UnitX()).norm(), 1e-12);
  // One axis through the other body, crossing B's axis: the normal is across both axes.
  const auto through = canalContact({&canal, Vec3(0.1, -0.1, 0), Vec3::UnitY()}, b);
  ASSERT_TRUE(through);
  expectFinite(*through);
  EXPECT_NEAR(through->depth, 0.06, 1e-12);
  EXPECT_NEAR(std::abs(through->normal.z()), 1.0, 1e-12);
  // Antiparallel, coincident axes, shifted: no NaN.
  const auto anti = canalContact({&canal, Vec3(0.25, 0, 0), -Vec3::UnitX()}, b);
  ASSERT_TRUE(anti);
  expectFinite(*anti);
}

TEST(CanalContact, FlatEndFaceAndRimAreExact) {
  // A cylinder (r = 0.03, s from 0 to 0.2) and a ball of radius 0.01 (A) near its base at
  // s = 0, whose outward normal is -x. Off the axis the end sphere alone would tilt the normal
  // by asin(y / r_e); the disc feature keeps the face.
  const CanalSurface cylinder = canalFromProfile(cylinderProfile(0.2, 0.03), 0.03);
  EXPECT_EQ(cylinder.flatStartRadius, 0.03);
  EXPECT_EQ(cylinder.flatEndRadius, 0.03);
  const CanalSurface ball = canalSphere(0.0, 0.01);
  const CanalPlacement b{&cylinder, Vec3(1, 2, 3), Vec3::UnitX()};
  const auto face = canalContact({&ball, Vec3(1 - 0.008, 2.015, 3), Vec3::UnitY()}, b);
  ASSERT_TRUE(face);
  EXPECT_NEAR(face->depth, 0.002, 1e-14);
  EXPECT_LT((face->normal + Vec3::UnitX()).norm(), 1e-14);
  EXPECT_LT((face->point - Vec3(1 + 0.001, 2.015, 3)).norm(), 1e-14);  // mid-overlap [10]
  // The rim edge: nearest the circle of radius 0.03 in the plane s = 0.
  const auto rim = canalContact({&ball, Vec3(1 - 0.005, 2.035, 3), Vec3::UnitY()}, b);
  ASSERT_TRUE(rim);
  EXPECT_NEAR(rim->depth, 0.01 - std::sqrt(2.0) * 0.005, 1e-13);
  EXPECT_LT((rim->normal - Vec3(-1, 1, 0).normalized()).norm(), 1e-9);
  // The same with the roles swapped: the normal flips.
  const auto swapped = canalContact(b, {&ball, Vec3(1 - 0.005, 2.035, 3), Vec3::UnitY()});
  ASSERT_TRUE(swapped);
  EXPECT_NEAR(swapped->depth, rim->depth, 1e-15);
  EXPECT_LT((swapped->normal + rim->normal).norm(), 1e-12);
  EXPECT_LT((swapped->point - rim->point).norm(), 1e-12);
}

TEST(CanalContact, TheSideByAFlatEndIsExact) {
  // 1 cm from the base the side is out of the spheres' reach (the end sphere, radius 0.03 at
  // s = 0.03, is 2.9 mm inside it there); the band strip keeps the true side.
  const CanalSurface cylinder = canalFromProfile(cylinderProfile(0.2, 0.03), 0.03);
  ASSERT_EQ(cylinder.strips.size(), 4u);  // face and band at each end
  const CanalSurface ball = canalSphere(0.0, 0.01);
  const auto c = canalContact({&ball, Vec3(0.01, 0.0, 0.038), Vec3::UnitX()},
                              {&cylinder, Vec3::Zero(), Vec3::UnitX()});
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.002, 1e-14);
  EXPECT_LT((c->normal - Vec3::UnitZ()).norm(), 1e-14);
  EXPECT_LT((c->point - Vec3(0.01, 0.0, 0.029)).norm(), 1e-14);  // mid-overlap [10]
}

TEST(CanalContact, PointedNoseIntoAFlatBaseMeetsTheFace) {
  // A's cone nose (tip at s = 0.15, along +x) 0.3 mm past B's base plane x = 0.2 (B's base
  // at s = 0, axis +x, origin at x = 0.2), 1 cm off B's axis: depth 0.3 mm, normal -x.
  const RevolutionProfile nose{{{0.0, 0.03}, {0.1, 0.03}, {0.15, 0.0}}};
  const CanalSurface a = canalFromProfile(nose, 0.01);
  const CanalSurface b = canalFromProfile(cylinderProfile(0.2, 0.03), 0.03);
  const auto c = canalContact({&a, Vec3(0.2 - 0.15 + 0.0003, 0.01, 0), Vec3::UnitX()},
                              {&b, Vec3(0.2, 0, 0), Vec3::UnitX()});
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.0003, 1e-12);
  EXPECT_LT((c->normal + Vec3::UnitX()).norm(), 1e-12);
  EXPECT_LT((c->point - Vec3(0.2 + 0.00015, 0.01, 0)).norm(), 1e-9);
}

TEST(CanalChainContact, ChainSpheresAgainstTheCanalAverageLikeChainContact) {
  // A single-sphere chain against a canal equals canalContact with canalSphere.
  const RevolutionProfile profile{{{0.0, 0.022}, {0.04, 0.03}, {0.21, 0.03}, {0.3, 0.0}}};
  const CanalSurface canal = canalFromProfile(profile, 1e-3);
  const SphereChain one = makeSingleSphere(0.02);
  const CanalSurface ball = canalSphere(0.0, 0.02);
  Random random(5);
  int contacts = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 at = random.inBox(0.05), axis = random.unitVector(), chainAxis = random.unitVector();
    const CanalPlacement cp{&canal, Vec3(-0.15, 0, 0), axis};
    const auto direct = canalContact({&ball, at, chainAxis}, cp);
    const auto viaChain = canalChainContact(cp, {&one, at, chainAxis}, false);
    ASSERT_EQ(direct.has_value(), viaChain.has_value());
    if (!direct) continue;
    ++contacts;
    EXPECT_NEAR(direct->depth, viaChain->depth, 1e-15);
    EXPECT_LT((direct->normal - viaChain->normal).norm(), 1e-15);
    EXPECT_LT((direct->point - viaChain->point).norm(), 1e-15);
    const auto swapped = canalChainContact(cp, {&one, at, chainAxis}, true);
    ASSERT_TRUE(swapped);
    EXPECT_LT((swapped->normal + direct->normal).norm(), 1e-9);
  }
  EXPECT_GT(contacts, 10);
}

}  // namespace
}  // namespace scatter
