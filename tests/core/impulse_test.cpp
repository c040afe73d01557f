// Momentum exchange of a frictionless collision with restitution, model.md section 3 ([24],
// [33]-[36]): every closed form of section 4, and the invariants of section 3 on thousands of
// random spinning, arbitrarily oriented bodies with full asymmetric inertia tensors.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>

#include "core/host_integrator.h"
#include "core/impulse.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;

Mat3 dcmOf(const BodyState& s) { return rotationBodyToInertial(s).transpose(); }  // b

// Velocity of the body's material point at `point` [33]: u + (b^T w) x r.
Vec3 pointVelocity(const BodyState& s, const Vec3& point) {
  return s.velocityInertial + (rotationBodyToInertial(s) * s.omegaBody).cross(point - s.positionInertial);
}

ContactImpulse resolve(BodyState& a, const MassProperties& ma, BodyState& b,
                       const MassProperties& mb, const Vec3& point, const Vec3& normal, double cr) {
  return resolveContact(a, ma, dcmOf(a), b, mb, dcmOf(b), point, normal, cr);
}

BodyState at(const Vec3& position, const Vec3& velocity, const Quat& q = Quat::Identity()) {
  BodyState s;
  s.positionInertial = position;
  s.velocityInertial = velocity;
  s.orientation = q;
  return s;
}

// Section 4: equal masses, CR = 0, A at (V, 0, 0) hitting B at rest head on: both leave at V/2.
TEST(ImpulseClosedForm, EqualMassesPlasticHeadOnShareTheSpeed) {
  const double v = 3.0, r = 0.5;
  const MassProperties m = testing::solidSphereMass(2.0, r);
  Random rng(1);
  for (int i = 0; i < 10; ++i) {  // any attitudes: a sphere's inertia is isotropic
    BodyState a = at(Vec3(-r, 0, 0), Vec3(v, 0, 0), rng.rotation());
    BodyState b = at(Vec3(r, 0, 0), Vec3::Zero(), rng.rotation());
    const ContactImpulse c = resolve(a, m, b, m, Vec3::Zero(), Vec3(-1, 0, 0), 0.0);  // n: B to A
    ASSERT_TRUE(c.applied);
    EXPECT_NEAR(c.approachSpeed, v, 1e-15);
    EXPECT_NEAR(c.impulse, 0.5 * m.mass * v, 1e-14);  // G = S / (2/m)
    EXPECT_LE((a.velocityInertial - Vec3(0.5 * v, 0, 0)).norm(), 1e-15);
    EXPECT_LE((b.velocityInertial - Vec3(0.5 * v, 0, 0)).norm(), 1e-15);
    EXPECT_LE(a.omegaBody.norm(), 1e-15);  // central impulse: no spin
    EXPECT_LE(b.omegaBody.norm(), 1e-15);
  }
}

// Section 4: spheres, CR = 1, any masses, head on.
TEST(ImpulseClosedForm, ElasticHeadOnAnyMasses) {
  const double v = 2.5;
  for (auto [ma, mb] : {std::pair{1.0, 1.0}, {3.0, 1.0}, {1.0, 7.0}, {1e-3, 1e3}, {1e3, 1e-3}}) {
    const MassProperties pa = testing::solidSphereMass(ma, 0.2), pb = testing::solidSphereMass(mb, 0.3);
    BodyState a = at(Vec3(0, 0, 1.0), Vec3(0, 0, -v));  // falling onto B along -z
    BodyState b = at(Vec3(0, 0, 0.5), Vec3::Zero());
    ASSERT_TRUE(resolve(a, pa, b, pb, Vec3(0, 0, 0.8), Vec3(0, 0, 1), 1.0).applied);
    EXPECT_NEAR(a.velocityInertial.z(), -(ma - mb) * v / (ma + mb), 1e-14 * v) << ma << " " << mb;
    EXPECT_NEAR(b.velocityInertial.z(), -2.0 * ma * v / (ma + mb), 1e-14 * v) << ma << " " << mb;
    EXPECT_EQ(a.velocityInertial.x(), 0.0);
    EXPECT_EQ(b.velocityInertial.y(), 0.0);
  }
}

// Section 4: equal-mass spheres, CR = 1, oblique: they leave at right angles and B along the
// line of centres (billiards).
TEST(ImpulseClosedForm, ElasticObliqueEqualMassesLeaveAtRightAngles) {
  const double v = 4.0, r = 0.25;
  const MassProperties m = testing::solidSphereMass(0.17, r);
  for (double phi : {0.0, 0.1, 0.5, 1.0, 1.4, 1.57}) {
    const Vec3 line(std::cos(phi), std::sin(phi), 0.0);  // from A's centre to B's
    BodyState a = at(Vec3(1, 2, 3), Vec3(v, 0, 0));
    BodyState b = at(Vec3(1, 2, 3) + 2 * r * line, Vec3::Zero());
    const ContactImpulse c = resolve(a, m, b, m, Vec3(1, 2, 3) + r * line, -line, 1.0);
    ASSERT_TRUE(c.applied) << phi;
    const Vec3 ua = a.velocityInertial, ub = b.velocityInertial;
    EXPECT_NEAR(ua.dot(ub), 0.0, 1e-14 * v * v) << phi;
    EXPECT_LE((ub - v * std::cos(phi) * line).norm(), 1e-14 * v) << phi;  // along the line
    EXPECT_NEAR(ua.squaredNorm() + ub.squaredNorm(), v * v, 1e-14 * v * v);
    // Central impulse: r x n vanishes but for rounding, so no spin worth the name.
    EXPECT_LE((a.omegaBody.norm() + b.omegaBody.norm()) * r, 1e-13 * v);
  }
}

// Section 4: point mass m at speed V striking a free body (mass M, transverse inertia I) at arm d
// perpendicular to its axis: G = (1 + CR) V / (1/m + 1/M + d^2/I), c.g. speed G/M, spin G d/I.
// The whole configuration is also turned by random rotations: the answer turns with it.
TEST(ImpulseClosedForm, PointMassOnFreeBodyAtArm) {
  const double m = 0.2, bigM = 5.0, axial = 0.3, transverse = 1.5, d = 0.4, v = 7.0;
  const MassProperties point = testing::solidSphereMass(m, 1e-3);
  const MassProperties body = makeMassProperties(bigM, Vec3(axial, transverse, transverse).asDiagonal());
  Random rng(2);
  for (double cr : {0.0, 0.5, 1.0}) {
    for (int i = 0; i < 20; ++i) {
      const Quat turn = i == 0 ? Quat::Identity() : rng.rotation();
      const Mat3 q = turn.toRotationMatrix();
      const Vec3 origin = rng.inBox(5.0);
      // Body frame: axis x, contact at (d, 0, 0), normal of B +y, the point coming down -y.
      const Vec3 contact = origin + q * Vec3(d, 0, 0), n = q * Vec3::UnitY();
      BodyState b = at(origin, Vec3::Zero(), turn);
      BodyState a = at(contact + 1e-3 * n, -v * n);
      const ContactImpulse c = resolve(a, point, b, body, contact, n, cr);
      ASSERT_TRUE(c.applied);
      const double g = (1 + cr) * v / (1 / m + 1 / bigM + d * d / transverse);
      EXPECT_NEAR(c.impulse, g, 1e-14 * g);
      EXPECT_LE((b.velocityInertial - (-g / bigM) * n).norm(), 1e-14 * v);
      // Spin about body z, magnitude G d / I; the push at +x towards -y turns it negatively.
      EXPECT_LE((b.omegaBody - Vec3(0, 0, -g * d / transverse)).norm(), 1e-13 * v / d);
      EXPECT_LE((a.velocityInertial - (-v + g / m) * n).norm(), 1e-13 * v);
    }
  }
}

struct Pair {
  BodyState a, b;
  MassProperties ma, mb;
  Vec3 point, normal;
};

Pair randomApproachingPair(Random& rng) {
  for (;;) {
    Pair p{testing::randomState(rng, 3.0), testing::randomState(rng, 3.0), testing::randomMass(rng),
           testing::randomMass(rng), Vec3::Zero(), rng.unitVector()};
    p.b.positionInertial = p.a.positionInertial + rng.inBall(2.0);
    p.point = 0.5 * (p.a.positionInertial + p.b.positionInertial) + rng.inBall(0.5);
    // n.(v_A - v_B) < 0 approaches; flip the normal where it separates [36].
    const double closing = p.normal.dot(pointVelocity(p.a, p.point) - pointVelocity(p.b, p.point));
    if (std::abs(closing) < 1e-3) continue;
    if (closing > 0.0) p.normal = -p.normal;
    return p;
  }
}

Vec3 momentum(const Pair& p) {
  return p.ma.mass * p.a.velocityInertial + p.mb.mass * p.b.velocityInertial;
}
// Angular momentum about a fixed point c: m (x - c) x u + b^T I w, written out here.
Vec3 angularMomentumAbout(const BodyState& s, const MassProperties& m, const Vec3& c) {
  return m.mass * (s.positionInertial - c).cross(s.velocityInertial) +
         rotationBodyToInertial(s) * (m.inertiaBody * s.omegaBody);
}
double angularScale(const BodyState& s, const MassProperties& m, const Vec3& c) {
  return m.mass * (s.positionInertial - c).norm() * s.velocityInertial.norm() +
         (m.inertiaBody * s.omegaBody).norm();
}
double energy(const Pair& p) { return kineticEnergy(p.a, p.ma) + kineticEnergy(p.b, p.mb); }

// Section 3 invariants to round-off: linear momentum; angular momentum about the origin and
// about a random fixed point; energy for CR = 1 and the loss (1 - CR^2) S^2 / (2 K) otherwise;
// post-collision normal relative velocity = -CR times the pre-collision one; G from [36].
TEST(ImpulseInvariants, RandomSpinningAsymmetricBodies) {
  Random rng(8086);
  for (double cr : {0.0, 0.3, 1.0}) {
    SCOPED_TRACE(cr);
    for (int i = 0; i < 4000; ++i) {
      Pair p = randomApproachingPair(rng);
      const Pair before = p;
      const Vec3 fixed = rng.inBox(10.0);
      const double closingBefore =
          p.normal.dot(pointVelocity(p.a, p.point) - pointVelocity(p.b, p.point));
      // [36] from scratch: K = 1/m_A + 1/m_B + (r_A x n)^T I_A^-1 (r_A x n) + same for B,
      // with the inertia tensors inverted in inertial axes.
      auto rotational = [&](const BodyState& s, const MassProperties& m) {
        const Mat3 rot = rotationBodyToInertial(s);
        const Vec3 rn = (p.point - s.positionInertial).cross(p.normal);
        return rn.dot(rot * m.inertiaBody.inverse() * rot.transpose() * rn);
      };
      const double k = 1 / p.ma.mass + 1 / p.mb.mass + rotational(p.a, p.ma) + rotational(p.b, p.mb);
      const double gExpected = (1 + cr) * (-closingBefore) / k;

      const ContactImpulse c = resolve(p.a, p.ma, p.b, p.mb, p.point, p.normal, cr);
      ASSERT_TRUE(c.applied) << i;
      ASSERT_NEAR(c.approachSpeed, -closingBefore, 1e-12 * (std::abs(closingBefore) + 100)) << i;
      ASSERT_NEAR(c.impulse, gExpected, 1e-11 * gExpected) << i;

      const double pScale = before.ma.mass * before.a.velocityInertial.norm() +
                            before.mb.mass * before.b.velocityInertial.norm() + c.impulse;
      ASSERT_LE((momentum(p) - momentum(before)).norm(), 1e-13 * pScale) << i;

      for (const Vec3& about : {Vec3(Vec3::Zero()), fixed}) {
        const Vec3 lBefore = angularMomentumAbout(before.a, before.ma, about) +
                             angularMomentumAbout(before.b, before.mb, about);
        const Vec3 lAfter = angularMomentumAbout(p.a, p.ma, about) + angularMomentumAbout(p.b, p.mb, about);
        const double scale = angularScale(before.a, before.ma, about) + angularScale(before.b, before.mb, about) +
                             angularScale(p.a, p.ma, about) + angularScale(p.b, p.mb, about);
        ASSERT_LE((lAfter - lBefore).norm(), 1e-12 * scale) << i;
      }
      const Vec3 libBefore = angularMomentumAboutOrigin(before.a, before.ma) +
                             angularMomentumAboutOrigin(before.b, before.mb);
      const Vec3 libAfter = angularMomentumAboutOrigin(p.a, p.ma) + angularMomentumAboutOrigin(p.b, p.mb);
      ASSERT_LE((libAfter - libBefore).norm(),
                1e-12 * (angularScale(before.a, before.ma, Vec3::Zero()) +
                         angularScale(before.b, before.mb, Vec3::Zero()) +
                         angularScale(p.a, p.ma, Vec3::Zero()) + angularScale(p.b, p.mb, Vec3::Zero())))
          << i;

      const double lost = energy(before) - energy(p);
      const double s = -closingBefore;
      ASSERT_NEAR(lost, (1 - cr * cr) * s * s / (2 * k), 1e-12 * energy(before)) << i;

      const double closingAfter = p.normal.dot(pointVelocity(p.a, p.point) - pointVelocity(p.b, p.point));
      const double vScale = pointVelocity(before.a, p.point).norm() + pointVelocity(before.b, p.point).norm();
      ASSERT_NEAR(closingAfter, -cr * closingBefore, 1e-12 * vScale) << i;
      // Positions and attitudes are not touched.
      ASSERT_EQ(p.a.positionInertial, before.a.positionInertial);
      ASSERT_EQ(p.b.orientation.coeffs(), before.b.orientation.coeffs());
    }
  }
}

// Two spheres centred on their c.g.s, touching on the line of centres [10]-[11]: r x n = 0, so
// q = 0 exactly [24] (centredSpheresLever). Against the general lever, whose rounded r x n is
// round-off: the same impulse to round-off, and the spins are left bit for bit (any inertia
// tensor, any attitude, any spin); momentum and, for CR = 1, energy are conserved.
TEST(ImpulseInvariants, CentredSpheresLeverHasNoTorqueAndMatchesTheGeneralLever) {
  Random rng(2026);
  for (double cr : {0.0, 0.6, 1.0}) {
    SCOPED_TRACE(cr);
    for (int i = 0; i < 2000; ++i) {
      const MassProperties ma = testing::randomMass(rng), mb = testing::randomMass(rng);
      BodyState a = testing::randomState(rng, 3.0), b = testing::randomState(rng, 3.0);
      const double rhoA = rng.uniform(0.01, 1.0), rhoB = rng.uniform(0.01, 1.0);
      b.positionInertial = a.positionInertial + rng.unitVector() * ((rhoA + rhoB) * rng.uniform(0.9, 1.0));
      const Vec3 separation = a.positionInertial - b.positionInertial;  // R [8]
      const Vec3 normal = separation / separation.norm();               // [11], B towards A
      const double depth = rhoA + rhoB - separation.norm();
      const Vec3 armB = (rhoB - 0.5 * depth) * normal;                  // [10], from B's c.g.
      const Vec3 armA = armB - separation;
      if (normal.dot(a.velocityInertial - b.velocityInertial) >= 0.0) a.velocityInertial *= -1.0;
      if (normal.dot(a.velocityInertial - b.velocityInertial) > -1e-3) continue;

      const ContactLever general = contactLever(ma, dcmOf(a), armA, mb, dcmOf(b), armB, normal);
      const ContactLever centred = centredSpheresLever(ma, armA, mb, armB);
      // Round-off only, of the lengths the arms were formed from (r_A = r_B - R).
      const double armScale = separation.norm() + armB.norm();
      ASSERT_LE(general.armA.norm(), 1e-14 * armScale) << i;
      ASSERT_LE(general.armB.norm(), 1e-14 * armScale) << i;
      EXPECT_EQ(centred.armA, Vec3::Zero());
      EXPECT_EQ(centred.jqB, Vec3::Zero());
      EXPECT_EQ(centred.armLengthA, general.armLengthA);

      BodyState ga = a, gb = b, ca = a, cb = b;
      const ContactImpulse g = resolveContactWithLever(ga, gb, general, normal, cr);
      const ContactImpulse c = resolveContactWithLever(ca, cb, centred, normal, cr);
      ASSERT_TRUE(c.applied && g.applied) << i;
      // The general S [33] has q.w of round-off in it: |q| |w| at most.
      const double spinTerm = 1e-14 * armScale * (a.omegaBody.norm() + b.omegaBody.norm());
      ASSERT_NEAR(c.impulse, g.impulse,
                  1e-13 * g.impulse + (1 + cr) * spinTerm / centred.effectiveInverseMass)
          << i;
      ASSERT_EQ(ca.omegaBody, a.omegaBody) << i;  // no torque, to the bit
      ASSERT_EQ(cb.omegaBody, b.omegaBody) << i;
      const Vec3 pBefore = ma.mass * a.velocityInertial + mb.mass * b.velocityInertial;
      const Vec3 pAfter = ma.mass * ca.velocityInertial + mb.mass * cb.velocityInertial;
      ASSERT_LE((pAfter - pBefore).norm(),
                1e-13 * (ma.mass * a.velocityInertial.norm() + mb.mass * b.velocityInertial.norm()))
          << i;
      const double closingBefore = normal.dot(a.velocityInertial - b.velocityInertial);
      const double closingAfter = normal.dot(ca.velocityInertial - cb.velocityInertial);
      ASSERT_NEAR(closingAfter, -cr * closingBefore,
                  1e-12 * (a.velocityInertial.norm() + b.velocityInertial.norm()))
          << i;
      if (cr == 1.0) {
        const double before = kineticEnergy(a, ma) + kineticEnergy(b, mb);
        ASSERT_NEAR(kineticEnergy(ca, ma) + kineticEnergy(cb, mb), before, 1e-12 * before) << i;
      }
    }
  }
}

bool sameBits(const BodyState& x, const BodyState& y) {
  auto same = [](const double* u, const double* v, int n) { return std::memcmp(u, v, n * sizeof(double)) == 0; };
  return same(x.positionInertial.data(), y.positionInertial.data(), 3) &&
         same(x.orientation.coeffs().data(), y.orientation.coeffs().data(), 4) &&
         same(x.velocityInertial.data(), y.velocityInertial.data(), 3) &&
         same(x.omegaBody.data(), y.omegaBody.data(), 3);
}

// A pair that overlaps but separates, or slides past, gets no impulse, bit for bit.
TEST(ImpulseInvariants, NoImpulseWhenNotApproaching) {
  Random rng(404);
  for (int i = 0; i < 2000; ++i) {
    Pair p = randomApproachingPair(rng);
    p.normal = -p.normal;  // now separating
    const Pair before = p;
    const ContactImpulse c = resolve(p.a, p.ma, p.b, p.mb, p.point, p.normal, 1.0);
    ASSERT_FALSE(c.applied);
    ASSERT_EQ(c.impulse, 0.0);
    ASSERT_LT(c.approachSpeed, 0.0);
    ASSERT_TRUE(sameBits(p.a, before.a));
    ASSERT_TRUE(sameBits(p.b, before.b));
  }
  // Sliding: equal-mass spheres passing each other tangentially (S = 0 exactly).
  const MassProperties m = testing::solidSphereMass(1.0, 0.5);
  BodyState a = at(Vec3(0, 0.5, 0), Vec3(1, 0, 0)), b = at(Vec3(0, -0.5, 0), Vec3(-1, 0, 0));
  const ContactImpulse c = resolve(a, m, b, m, Vec3::Zero(), Vec3::UnitY(), 1.0);
  EXPECT_FALSE(c.applied);
  EXPECT_EQ(a.velocityInertial, Vec3(1, 0, 0));
  EXPECT_EQ(b.velocityInertial, Vec3(-1, 0, 0));
  // Both at rest: nothing, and no NaN from the zero velocity scale.
  BodyState ra = at(Vec3(0, 0.5, 0), Vec3::Zero()), rb = at(Vec3(0, -0.5, 0), Vec3::Zero());
  EXPECT_FALSE(resolve(ra, m, rb, m, Vec3::Zero(), Vec3::UnitY(), 1.0).applied);
  EXPECT_TRUE(ra.velocityInertial.allFinite());
}

// The approach threshold of [36]: an impulse only where S > kApproachSpeed (|u_A| + |u_B| +
// |w_A| |r_A| + |w_B| |r_B|), 2-norms. S is set to f times that threshold, from half of it to
// three times it, with 0.1% either side of it: the decision is the rule's every time.
TEST(ImpulseInvariants, ApproachThresholdIsTheTwoNormRule) {
  Random rng(1212);
  int applied = 0, refused = 0;
  for (int i = 0; i < 3000; ++i) {
    const MassProperties ma = testing::randomMass(rng), mb = testing::randomMass(rng);
    BodyState a = testing::randomState(rng, 3.0), b = testing::randomState(rng, 3.0);
    const Vec3 normal = rng.unitVector(), armA = rng.inBall(1.0), armB = rng.inBall(1.0);
    const ContactLever lever = contactLever(ma, dcmOf(a), armA, mb, dcmOf(b), armB, normal);
    auto speedOf = [&](const BodyState& x, const BodyState& y) {
      return approachSpeed(-normal, x.velocityInertial, lever.armA, x.omegaBody, normal,
                           y.velocityInertial, lever.armB, y.omegaBody);
    };
    auto scaleOf = [&](const BodyState& x, const BodyState& y) {
      return x.velocityInertial.norm() + y.velocityInertial.norm() +
             x.omegaBody.norm() * lever.armLengthA + y.omegaBody.norm() * lever.armLengthB;
    };
    const double f = std::array{0.5, 0.999, 1.001, 1.2, 1.5, 1.7, 1.8, 3.0}[i % 8];
    for (int k = 0; k < 3; ++k)  // S is linear in b's velocity along n; the scale hardly moves
      b.velocityInertial += (f * 1e-12 * scaleOf(a, b) - speedOf(a, b)) * normal;
    const double s = speedOf(a, b);
    const bool expected = s > 0.0 && s > 1e-12 * scaleOf(a, b);
    BodyState ra = a, rb = b;
    const ContactImpulse r = resolveContactWithLever(ra, rb, lever, normal, 0.5);
    ASSERT_EQ(r.applied, expected) << i << " f " << f << " S / threshold " << s / (1e-12 * scaleOf(a, b));
    (expected ? applied : refused) += 1;
  }
  EXPECT_GT(applied, 1500);
  EXPECT_GT(refused, 500);
}

// [24] and [33]: q = b (r x n), and S computed from q and w equals -n.(v_A - v_B).
TEST(ImpulseInvariants, MomentArmAndApproachSpeedMatchPointVelocities) {
  Random rng(77);
  for (int i = 0; i < 1000; ++i) {
    const Pair p = randomApproachingPair(rng);
    const Mat3 ba = dcmOf(p.a), bb = dcmOf(p.b);
    const Vec3 qa = impulseMomentArm(ba, p.point - p.a.positionInertial, -p.normal);
    const Vec3 qb = impulseMomentArm(bb, p.point - p.b.positionInertial, p.normal);
    ASSERT_LE((rotationBodyToInertial(p.a) * qa - (p.point - p.a.positionInertial).cross(-p.normal)).norm(), 1e-14);
    const double s = approachSpeed(-p.normal, p.a.velocityInertial, qa, p.a.omegaBody, p.normal,
                                   p.b.velocityInertial, qb, p.b.omegaBody);
    const double closing = p.normal.dot(pointVelocity(p.a, p.point) - pointVelocity(p.b, p.point));
    ASSERT_NEAR(s, -closing, 1e-12 * 100);
  }
}

}  // namespace
}  // namespace scatter
