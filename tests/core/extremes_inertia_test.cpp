// Numerical extremes, inertia (issue 4 item 4): tensors with condition numbers up to 1e12
// (slender rods, L/r up to 1e6 in I3/I1), turned so that the small moment lives only in the
// cancellation of the entries. J v [26] and the impulse of [36] are checked against a
// __float128 solve of the same double tensor (the exact answer for the data as given, to
// 1e-34 x cond): refined J v keeps every digit (1e-15 relative stated), where the plain
// eigen-decomposition J loses cond x 4e-16. Angular momentum about a fixed point is conserved
// to 1e-13 of its scale across impulses on such bodies, and the host integrator's w = J H
// keeps energy and |H| over a run.
#include <gtest/gtest.h>

#include <cmath>

#include "core/host_integrator.h"
#include "core/impulse.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;
using Wide = __float128;

struct WideVec {
  Wide v[3];
};

Wide wideAbs(Wide x) { return x < 0 ? -x : x; }

// I x = b in __float128 by Gaussian elimination with partial pivoting: I's double entries are
// taken as exact.
WideVec wideSolve(const Mat3& inertia, const Vec3& b) {
  Wide a[3][4];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) a[i][j] = inertia(i, j);
    a[i][3] = b(i);
  }
  for (int c = 0; c < 3; ++c) {
    int p = c;
    for (int r = c + 1; r < 3; ++r)
      if (wideAbs(a[r][c]) > wideAbs(a[p][c])) p = r;
    for (int j = 0; j < 4; ++j) std::swap(a[c][j], a[p][j]);
    for (int r = c + 1; r < 3; ++r) {
      const Wide f = a[r][c] / a[c][c];
      for (int j = c; j < 4; ++j) a[r][j] -= f * a[c][j];
    }
  }
  WideVec x;
  for (int r = 2; r >= 0; --r) {
    Wide s = a[r][3];
    for (int j = r + 1; j < 3; ++j) s -= a[r][j] * x.v[j];
    x.v[r] = s / a[r][r];
  }
  return x;
}

// |x - reference| / |reference|, in double.
double relativeError(const Vec3& x, const WideVec& reference) {
  Wide e = 0, n = 0;
  for (int i = 0; i < 3; ++i) {
    const Wide d = static_cast<Wide>(x(i)) - reference.v[i];
    e += d * d;
    n += reference.v[i] * reference.v[i];
  }
  return std::sqrt(static_cast<double>(e / n));
}

Wide wideDot(const Vec3& a, const WideVec& b) {
  Wide s = 0;
  for (int i = 0; i < 3; ++i) s += static_cast<Wide>(a(i)) * b.v[i];
  return s;
}

// A rod-like tensor: I1 = m / cond along a random body direction, I2 = m, I3 = m (1 + 0.3 u)
// (inside the triangle inequality), turned by a random rotation.
Mat3 rodInertia(Random& rng, double mass, double condition) {
  const Vec3 moments(mass / condition, mass, mass * (1.0 + 0.3 * rng.uniform(0.0, 1.0 / condition)));
  const Mat3 q = rng.rotation().toRotationMatrix();
  return q * moments.asDiagonal() * q.transpose();
}

TEST(ExtremesInertia, RefinedInverseKeepsEveryDigitUpToCondition1e12) {
  Random rng(1212);
  for (double condition : {1.0, 1e3, 1e6, 1e9, 1e12}) {
    double worstPlain = 0.0, worstRefined = 0.0;
    for (int i = 0; i < 400; ++i) {
      const double mass = std::exp(rng.uniform(-5.0, 5.0));
      const MassProperties m = makeMassProperties(mass, rodInertia(rng, mass, condition));
      const Vec3 v = rng.unitVector() * std::exp(rng.uniform(-3.0, 3.0));
      const WideVec exact = wideSolve(m.inertiaBody, v);
      worstPlain = std::max(worstPlain, relativeError(m.inverseInertiaBody * v, exact));
      worstRefined = std::max(worstRefined, relativeError(inverseInertiaTimes(m, v), exact));
      ASSERT_TRUE(inverseInertiaTimes(m, v).allFinite());
    }
    SCOPED_TRACE(condition);
    // Stated: refined J v to 1e-15 relative at every condition number; plain J at most
    // 1e-15 x cond (it is the refinement that matters above kRefineInertiaCondition).
    EXPECT_LE(worstRefined, condition <= kRefineInertiaCondition ? 1e-15 * condition + 1e-15 : 1e-15);
    EXPECT_LE(worstPlain, 1e-15 * condition + 1e-15);
    if (condition >= 1e9) {
      EXPECT_GT(worstPlain, 1e3 * worstRefined);  // the loss the refinement repairs, measured
    }
    std::printf("cond %.0e: J v relative error, plain J %.2e, refined %.2e\n", condition, worstPlain,
                worstRefined);
  }
}

// Below the threshold nothing changes: J v is the plain product, bit for bit.
TEST(ExtremesInertia, WellConditionedBodiesUseThePlainProduct) {
  Random rng(3);
  for (int i = 0; i < 100; ++i) {
    const MassProperties m = testing::randomMass(rng);
    ASSERT_LE(m.inertiaCondition, kRefineInertiaCondition);
    const Vec3 v = rng.unitVector();
    const Vec3 plain = m.inverseInertiaBody * v;
    ASSERT_EQ(inverseInertiaTimes(m, v), plain);
  }
}

// The impulse of [36] on a slender rod (cond 1e12, struck at a random point of its surface
// frame) against a sphere: G to 1e-13 of the __float128 value (q.J q is a dot product
// whose terms cancel when q is nearly normal to the rod's axis: 60 eps measured), and the angular momentum
// about a fixed point conserved to 1e-13 of its scale (which needs I (J q) = q to the digit).
TEST(ExtremesInertia, ImpulseOnARodAtCondition1e12) {
  Random rng(99);
  for (double condition : {1e6, 1e9, 1e12}) {
    SCOPED_TRACE(condition);
    double worst = 0.0, worstPlain = 0.0;
    for (int i = 0; i < 500; ++i) {
      const MassProperties rod = makeMassProperties(2.0, rodInertia(rng, 2.0, condition));
      const MassProperties ball = testing::solidSphereMass(0.5, 0.05);
      BodyState a, b;
      a.positionInertial = rng.inBox(1.0);
      a.orientation = rng.rotation();
      a.velocityInertial = rng.inBall(5.0);
      a.omegaBody = rng.inBall(2.0);
      b = a;
      b.positionInertial = a.positionInertial + rng.unitVector() * 0.6;
      b.orientation = rng.rotation();
      b.velocityInertial = rng.inBall(5.0);
      b.omegaBody = rng.inBall(2.0);
      const Vec3 point = a.positionInertial + rng.inBall(0.5);
      Vec3 normal = rng.unitVector();
      const Mat3 dcmA = rotationBodyToInertial(a).transpose(), dcmB = rotationBodyToInertial(b).transpose();
      const Vec3 armA = impulseMomentArm(dcmA, point - a.positionInertial, -normal);
      const Vec3 armB = impulseMomentArm(dcmB, point - b.positionInertial, normal);
      double s = approachSpeed(-normal, a.velocityInertial, armA, a.omegaBody, normal,
                               b.velocityInertial, armB, b.omegaBody);
      if (s < 0) normal = -normal;  // make it approach
      const BodyState a0 = a, b0 = b;
      const double cr = (i % 2) ? 1.0 : 0.0;
      const ContactImpulse c = resolveContact(a, rod, dcmA, b, ball, dcmB, point, normal, cr);
      if (!c.applied) continue;
      const Vec3 qA = impulseMomentArm(dcmA, point - a0.positionInertial, -normal);
      const Vec3 qB = impulseMomentArm(dcmB, point - b0.positionInertial, normal);
      const Wide k = static_cast<Wide>(rod.inverseMass) + ball.inverseMass +
                     wideDot(qA, wideSolve(rod.inertiaBody, qA)) + wideDot(qB, wideSolve(ball.inertiaBody, qB));
      const double exact = static_cast<double>((1 + static_cast<Wide>(cr)) * c.approachSpeed / k);
      worst = std::max(worst, std::abs(c.impulse - exact) / exact);
      // The plain product J q (the Mat3 form of [36]), for the record.
      const double plain = impulseMagnitude(cr, c.approachSpeed, rod.inverseMass, ball.inverseMass, qA,
                                            rod.inverseInertiaBody, qB, ball.inverseInertiaBody);
      worstPlain = std::max(worstPlain, std::abs(plain - exact) / exact);
      ASSERT_NEAR(c.impulse, exact, 1e-13 * exact) << i;
      ASSERT_TRUE(a.omegaBody.allFinite());
      // Angular momentum about a fixed point: positions unchanged, so m (x - c) x du + b^T I dw
      // summed over both must vanish.
      const Vec3 about = rng.inBox(3.0);
      auto l = [&](const BodyState& st, const MassProperties& m) {
        return Vec3(m.mass * (st.positionInertial - about).cross(st.velocityInertial) +
                    rotationBodyToInertial(st) * (m.inertiaBody * st.omegaBody));
      };
      auto size = [&](const BodyState& st, const MassProperties& m) {
        return m.mass * (st.positionInertial - about).norm() * st.velocityInertial.norm() +
               (m.inertiaBody * st.omegaBody).norm();
      };
      const double scale = size(a0, rod) + size(b0, ball) + size(a, rod) + size(b, ball);
      ASSERT_LE((l(a, rod) + l(b, ball) - l(a0, rod) - l(b0, ball)).norm(), 1e-13 * scale) << i;
    }
    std::printf("cond %.0e: worst relative error of G %.2e (plain J: %.2e)\n", condition, worst, worstPlain);
  }
}

// The host integrator on a tumbling rod tensor at cond 1e9 (w = J H refined in every RK4
// stage): energy and |H| hold to 1e-9 over 1e4 steps at |w| dt = 1e-2 (stated; the plain
// product drifts at cond x eps a stage).
TEST(ExtremesInertia, IntegratorOnABadlyConditionedTensor) {
  Random rng(17);
  const double condition = 1e9;
  const MassProperties m = makeMassProperties(1.0, rodInertia(rng, 1.0, condition));
  BodyState s;
  s.orientation = rng.rotation();
  // |w| = 1 in a random direction: H = I w is almost all transverse, and its axial part (1e-9
  // of it) is what w = J H must recover at every stage.
  s.omegaBody = rng.unitVector();
  const double e0 = kineticEnergy(s, m);
  const double h0 = (m.inertiaBody * s.omegaBody).norm();
  const double dt = 1e-2 / s.omegaBody.norm();
  for (int i = 0; i < 10000; ++i) integrateBody(s, m, Vec3::Zero(), dt);
  EXPECT_NEAR(kineticEnergy(s, m), e0, 1e-9 * e0);
  EXPECT_NEAR((m.inertiaBody * s.omegaBody).norm(), h0, 1e-9 * h0);
  EXPECT_NEAR(s.orientation.norm(), 1.0, 1e-15);
}

// A flat disc, L/r = 1e-3: I_axial = m r^2 / 2, I_transverse = m r^2 / 4 + m L^2 / 12, on the
// triangle inequality's bound to 1e-6: accepted, J I = identity to 1e-15.
TEST(ExtremesInertia, FlatDiscSitsOnTheTriangleBound) {
  const double m = 0.3, r = 0.05, length = 5e-5;
  const Mat3 inertia = Vec3(0.5 * m * r * r, 0.25 * m * r * r + m * length * length / 12,
                            0.25 * m * r * r + m * length * length / 12).asDiagonal();
  EXPECT_FALSE(inertiaProblem(inertia));
  const MassProperties p = makeMassProperties(m, inertia);
  EXPECT_NEAR(p.inertiaCondition, 2.0, 1e-5);
  EXPECT_LE((p.inverseInertiaBody * p.inertiaBody - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace scatter
