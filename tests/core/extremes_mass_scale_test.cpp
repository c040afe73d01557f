// Numerical extremes, masses, sizes and places (issue 4 item 4), through the collision
// service: mass ratios from 1e-9 to 1e9; body sizes from 1e-6 m to 1e4 m with the
// dimensionless answer unchanged (scale invariance); bodies 1e7 m from the origin;
// restitution exactly 0 and 1; grazing contacts with the approach speed going to zero. Every
// case holds the invariants of model.md section 3 to a stated relative tolerance:
//   linear momentum 1e-13 of sum |m u| + G; angular momentum about a fixed point 1e-13 of
//   sum m |x - c| |u| + |I w| (before and after); energy 1e-13 for CR = 1 (never a gain for
//   CR = 0); the post-collision normal relative velocity -CR times the pre-collision one to
//   1e-12 of the contact points' speeds; G equal to [36] formed from scratch to 1e-12.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/collision_service.h"
#include "tests/core/test_bodies.h"
#include "tests/core/test_chains.h"

namespace scatter {
namespace {

using testing::Random;

// Two rods (9 spheres of radius 0.1 m, 0.9 m of axis) touching at one sphere pair, sphere k
// of A on sphere l of B overlapping by depth, at random attitudes, positions about `offset`
// and scaled by `scale`, with random velocities scaled alike (rates unchanged).
struct PairCase {
  Quat qA, qB;
  int k = 0, l = 0;
  Vec3 direction;
  double depth = 0.0;
  Vec3 uA, uB, wA, wB;
};

PairCase randomPairCase(Random& rng) {
  PairCase c;
  c.qA = rng.rotation();
  c.qB = rng.rotation();
  c.k = rng.integer(0, 8);
  c.l = rng.integer(0, 8);
  c.direction = rng.unitVector();
  c.depth = rng.uniform(1e-4, 2e-2);
  c.uA = rng.inBall(5.0);
  c.uB = rng.inBall(5.0);
  c.wA = rng.inBall(10.0);
  c.wB = rng.inBall(10.0);
  return c;
}

struct Scene {
  CollisionService service;
  std::vector<BodyState> states;
};

Scene makeScene(const PairCase& c, double massA, double massB, double scale, const Vec3& offset,
                double restitution) {
  Scene s{CollisionService(CollisionSettings{restitution, 1000, {}}), {}};
  const double r = 0.1 * scale;
  const auto rod = makeChainShape(testing::rodChain(9, r));
  s.service.addBody(rod, testing::rodMass(massA, 0.9 * scale, r));
  s.service.addBody(rod, testing::rodMass(massB, 0.9 * scale, r));
  const SphereChain& chain = rod->chain;
  BodyState a, b;
  b.orientation = c.qB;
  a.orientation = c.qA;
  const Vec3 axisA = c.qA * Vec3::UnitX(), axisB = c.qB * Vec3::UnitX();
  const Vec3 centerB = chain.x[c.l] * axisB;
  const Vec3 centerA = centerB + c.direction * (2 * r - c.depth * scale);
  b.positionInertial = offset;
  a.positionInertial = offset + (centerA - chain.x[c.k] * axisA);
  a.velocityInertial = scale * c.uA;
  b.velocityInertial = scale * c.uB;
  a.omegaBody = c.wA;
  b.omegaBody = c.wB;
  s.states = {a, b};
  return s;
}

// One contact (else false), and the velocities reversed if the pair separates there, so the
// collision that follows applies an impulse.
bool makeApproaching(Scene& s) {
  const std::vector<Contact> contacts = s.service.findContacts(s.states);
  if (contacts.size() != 1) return false;
  const Contact& c = contacts[0];
  const double closing = c.normalInertial.dot(testing::pointVelocityAtArm(s.states[0], c.armA) -
                                              testing::pointVelocityAtArm(s.states[1], c.armB));
  if (closing > 0.0)
    for (BodyState& st : s.states) {
      st.velocityInertial = -st.velocityInertial;
      st.omegaBody = -st.omegaBody;
    }
  return true;
}

// The invariants of section 3 for a one-contact collision; `before` are the states before.
void expectInvariants(const Scene& s, const std::vector<BodyState>& before, const CollisionReport& r,
                      double restitution, const Vec3& about) {
  ASSERT_EQ(r.contacts.size(), 1u);
  ASSERT_FALSE(r.impulses.empty());
  double impulse = 0.0;
  for (const AppliedImpulse& i : r.impulses) impulse += i.impulse;
  for (const BodyState& st : s.states) {
    ASSERT_TRUE(st.velocityInertial.allFinite());
    ASSERT_TRUE(st.omegaBody.allFinite());
  }
  const testing::Totals t0 = testing::totals(s.service, before, about);
  const testing::Totals t1 = testing::totals(s.service, s.states, about);
  EXPECT_LE((t1.momentum - t0.momentum).norm(), 1e-13 * (t0.momentumScale + impulse));
  EXPECT_LE((t1.angularMomentum - t0.angularMomentum).norm(), 1e-13 * (t0.angularScale + t1.angularScale));
  if (restitution == 1.0) EXPECT_NEAR(t1.energy, t0.energy, 1e-13 * t0.energy);
  if (restitution == 0.0) EXPECT_LE(t1.energy, t0.energy * (1 + 1e-13));

  const Contact& c = r.contacts[0];
  auto closing = [&](const std::vector<BodyState>& st) {
    return c.normalInertial.dot(testing::pointVelocityAtArm(st[0], c.armA) -
                                testing::pointVelocityAtArm(st[1], c.armB));
  };
  const double speeds = testing::pointVelocityAtArm(before[0], c.armA).norm() +
                        testing::pointVelocityAtArm(before[1], c.armB).norm();
  EXPECT_NEAR(closing(s.states), -restitution * closing(before), 1e-12 * speeds);

  // [36] from scratch with inertial-axis inverses, for the first impulse.
  auto rotational = [&](int i) {
    const Mat3 rot = rotationBodyToInertial(before[i]);
    const Vec3 arm = i == 0 ? c.armA : c.armB;
    const Vec3 rn = arm.cross(c.normalInertial);
    return rn.dot(rot * s.service.massProperties(i).inertiaBody.inverse() * rot.transpose() * rn);
  };
  const double k = 1 / s.service.massProperties(0).mass + 1 / s.service.massProperties(1).mass +
                   rotational(0) + rotational(1);
  const double g = (1 + restitution) * (-closing(before)) / k;
  EXPECT_NEAR(r.impulses[0].impulse, g, 1e-12 * g);
}

TEST(ExtremesMassScale, MassRatiosFrom1e9Down1e9Up) {
  Random rng(909);
  for (double ratio : {1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6, 1e9}) {
    for (double cr : {0.0, 1.0}) {
      SCOPED_TRACE(::testing::Message() << "ratio " << ratio << " CR " << cr);
      int resolved = 0;
      for (int i = 0; i < 100; ++i) {
        Scene s = makeScene(randomPairCase(rng), 1.0, ratio, 1.0, Vec3::Zero(), cr);
        if (!makeApproaching(s)) continue;  // a second sphere pair touched too
        const std::vector<BodyState> before = s.states;
        const CollisionReport r = s.service.collide(s.states);
        if (r.impulses.empty()) continue;  // S at rounding level
        expectInvariants(s, before, r, cr, rng.inBox(3.0));
        if (::testing::Test::HasFailure()) return;
        ++resolved;
      }
      EXPECT_GT(resolved, 50);
    }
  }
}

// Sizes from 1e-6 m to 1e4 m: lengths and speeds scaled by s, masses kept, rates kept (so
// every dimensionless group is the same). The answer in units of the scale, u / s, w, G / s,
// equals the unit-size answer to 1e-12 of its own scale, and the invariants hold at each size.
TEST(ExtremesMassScale, ScaleInvarianceFromMicrometresToTenKilometres) {
  Random rng(606);
  int compared = 0;
  for (int i = 0; i < 100; ++i) {
    const PairCase c = randomPairCase(rng);
    const double cr = (i % 2) ? 1.0 : 0.0;
    Scene unit = makeScene(c, 1.0, 2.5, 1.0, Vec3::Zero(), cr);
    if (!makeApproaching(unit)) continue;
    const bool reversed = unit.states[0].velocityInertial != 1.0 * c.uA;
    const CollisionReport r1 = unit.service.collide(unit.states);
    if (r1.impulses.empty()) continue;
    for (double scale : {1e-6, 1e-3, 1e2, 1e4}) {
      SCOPED_TRACE(::testing::Message() << "case " << i << " scale " << scale);
      Scene s = makeScene(c, 1.0, 2.5, scale, Vec3::Zero(), cr);
      if (reversed)
        for (BodyState& st : s.states) {
          st.velocityInertial = -st.velocityInertial;
          st.omegaBody = -st.omegaBody;
        }
      const std::vector<BodyState> before = s.states;
      const CollisionReport r = s.service.collide(s.states);
      ASSERT_EQ(r.contacts.size(), 1u);
      ASSERT_EQ(r.impulses.size(), r1.impulses.size());
      expectInvariants(s, before, r, cr, scale * rng.inBox(3.0));
      const double vScale = unit.states[0].velocityInertial.norm() + unit.states[1].velocityInertial.norm();
      const double wScale = unit.states[0].omegaBody.norm() + unit.states[1].omegaBody.norm();
      for (int b = 0; b < 2; ++b) {
        EXPECT_LE((s.states[b].velocityInertial / scale - unit.states[b].velocityInertial).norm(), 1e-12 * vScale);
        EXPECT_LE((s.states[b].omegaBody - unit.states[b].omegaBody).norm(), 1e-12 * wScale);
      }
      EXPECT_NEAR(r.impulses[0].impulse / scale, r1.impulses[0].impulse, 1e-12 * r1.impulses[0].impulse);
      EXPECT_LE((r.contacts[0].normalInertial - r1.contacts[0].normalInertial).norm(), 1e-12);
      EXPECT_LE((r.contacts[0].armB / scale - r1.contacts[0].armB).norm(), 1e-12);
    }
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

// 1e7 m from the origin: the same configurations (positions there, the origin's copies made by
// exact subtraction of the offset) give the same velocities after the collision to 1e-12 of
// their scale, the same normals to 1e-12, and the invariants hold about a nearby fixed point.
TEST(ExtremesMassScale, TenThousandKilometresFromTheOrigin) {
  Random rng(107);
  const Vec3 offset(1e7, -1e7, 1e7);
  int compared = 0;
  for (int i = 0; i < 200; ++i) {
    const PairCase c = randomPairCase(rng);
    const double cr = (i % 2) ? 1.0 : 0.0;
    Scene far = makeScene(c, 1.0, 0.3, 1.0, offset, cr);
    if (!makeApproaching(far)) continue;
    Scene near = makeScene(c, 1.0, 0.3, 1.0, Vec3::Zero(), cr);
    for (int b = 0; b < 2; ++b) {
      near.states[b] = far.states[b];
      near.states[b].positionInertial = far.states[b].positionInertial - offset;  // exact
    }
    const std::vector<BodyState> before = far.states;
    const CollisionReport rFar = far.service.collide(far.states);
    const CollisionReport rNear = near.service.collide(near.states);
    if (rNear.impulses.empty()) continue;
    SCOPED_TRACE(i);
    ASSERT_EQ(rFar.contacts.size(), rNear.contacts.size());
    ASSERT_EQ(rFar.impulses.size(), rNear.impulses.size());
    expectInvariants(far, before, rFar, cr, offset + rng.inBox(2.0));
    const double vScale = before[0].velocityInertial.norm() + before[1].velocityInertial.norm();
    for (int b = 0; b < 2; ++b) {
      EXPECT_LE((far.states[b].velocityInertial - near.states[b].velocityInertial).norm(), 1e-12 * vScale);
      EXPECT_LE((far.states[b].omegaBody - near.states[b].omegaBody).norm(), 1e-12 * 20.0);
    }
    EXPECT_LE((rFar.contacts[0].normalInertial - rNear.contacts[0].normalInertial).norm(), 1e-12);
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

// Grazing: two spheres (radius 0.1 m) overlapping by 1 mm, A sliding past at 3 m/s with an
// approach of 3 sin(theta) m/s, theta from 1e-1 down to 1e-17. Above the documented floor
// (tolerance::kApproachSpeed, 1e-12 of the contact points' speeds) the impulse is applied
// and the invariants hold; below it nothing is applied and the states are untouched, bit for
// bit: S is then rounding noise of the velocities (never a NaN, never a kick).
TEST(ExtremesMassScale, GrazingContactsDownToZeroApproach) {
  for (double cr : {0.0, 1.0}) {
    for (int k = 1; k <= 17; ++k) {
      const double theta = std::pow(10.0, -k);
      SCOPED_TRACE(::testing::Message() << "theta " << theta << " CR " << cr);
      Scene s{CollisionService(CollisionSettings{cr, 1000, {}}), {}};
      const auto ball = makeChainShape(makeSingleSphere(0.1));
      s.service.addBody(ball, testing::solidSphereMass(1.0, 0.1));
      s.service.addBody(ball, testing::solidSphereMass(4.0, 0.1));
      BodyState a, b;
      a.positionInertial = Vec3(0.2 - 1e-3, 0, 0);
      a.velocityInertial = 3.0 * Vec3(-std::sin(theta), std::cos(theta), 0);
      s.states = {a, b};
      const std::vector<BodyState> before = s.states;
      const CollisionReport r = s.service.collide(s.states);
      ASSERT_EQ(r.contacts.size(), 1u);
      if (k <= 11) {
        ASSERT_EQ(r.impulses.size(), 1u);
        EXPECT_NEAR(r.impulses[0].approachSpeed, 3.0 * std::sin(theta), 1e-15);
        expectInvariants(s, before, r, cr, Vec3(1, 2, 3));
      } else if (k >= 13) {
        EXPECT_TRUE(r.impulses.empty());
        EXPECT_EQ(s.states[0].velocityInertial, before[0].velocityInertial);
        EXPECT_EQ(s.states[1].velocityInertial, before[1].velocityInertial);
      }
      for (const BodyState& st : s.states) EXPECT_TRUE(st.velocityInertial.allFinite());
    }
  }
}

}  // namespace
}  // namespace scatter
