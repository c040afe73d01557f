// The host 6DOF integrator: torque-free rotation of a rigid body (Euler's equations for a full
// inertia tensor, dH/dt = H x w in body axes, RK4 on (q, H)) and exact translation under
// constant gravity.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/host_integrator.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

struct Tumble {
  int signChanges = 0;             // of the intermediate-axis component of H (principal axes)
  double energyDrift = 0.0;        // max |E - E0| / E0
  double momentumNormDrift = 0.0;  // max | |H| - |H0| | / |H0|
  double inertialDrift = 0.0;      // max |L - L0| / |L0|, L = b^T I w
  double quaternionNormError = 0.0;
  std::vector<Vec3> principalOmega;  // w in principal axes, every 1000 steps
};

// Integrates `steps` steps; `principal` maps body axes to principal axes (rows: principal axes
// in body coordinates), so that the middle principal component can be watched.
Tumble tumble(BodyState s, const MassProperties& m, const Mat3& principal, double dt, int steps) {
  Tumble t;
  const double e0 = kineticEnergy(s, m);
  const Vec3 h0 = m.inertiaBody * s.omegaBody;
  const Vec3 l0 = rotationBodyToInertial(s) * h0;
  double previous = (principal * h0).y();
  for (int i = 1; i <= steps; ++i) {
    integrateBody(s, m, Vec3::Zero(), dt);
    const Vec3 h = m.inertiaBody * s.omegaBody;
    const double middle = (principal * h).y();
    if ((middle > 0) != (previous > 0)) ++t.signChanges;
    previous = middle;
    t.energyDrift = std::max(t.energyDrift, std::abs(kineticEnergy(s, m) - e0) / e0);
    t.momentumNormDrift = std::max(t.momentumNormDrift, std::abs(h.norm() - h0.norm()) / h0.norm());
    t.inertialDrift = std::max(t.inertialDrift, (rotationBodyToInertial(s) * h - l0).norm() / l0.norm());
    t.quaternionNormError = std::max(t.quaternionNormError, std::abs(s.orientation.norm() - 1.0));
    if (i % 1000 == 0) t.principalOmega.push_back(principal * s.omegaBody);
  }
  return t;
}

// Started near its intermediate axis, an asymmetric body flips over and over (the Dzhanibekov
// effect): the intermediate component of H changes sign repeatedly, while energy, |H| and the
// inertial angular momentum b^T I w hold to 1e-9 over 1e5 steps at |w| dt = 1e-3.
TEST(HostIntegrator, DzhanibekovFlipWithConservation) {
  const Vec3 moments(1.0, 2.0, 3.0);
  const MassProperties m = makeMassProperties(1.0, moments.asDiagonal());
  BodyState s;
  s.orientation = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  s.omegaBody = Vec3(0.03, 1.0, 0.03);
  const double dt = 1e-3 / s.omegaBody.norm();
  const Tumble t = tumble(s, m, Mat3::Identity(), dt, 100000);
  EXPECT_GE(t.signChanges, 4) << "no repeated flip";
  EXPECT_LT(t.energyDrift, 1e-9);
  EXPECT_LT(t.momentumNormDrift, 1e-9);
  EXPECT_LT(t.inertialDrift, 1e-9);
  EXPECT_LT(t.quaternionNormError, 1e-15);
  std::cout << "Dzhanibekov: " << t.signChanges << " sign changes in 100 s; drift energy "
            << t.energyDrift << ", |H| " << t.momentumNormDrift << ", inertial H " << t.inertialDrift
            << "\n";

  // Spin about the major or minor axis with the same perturbation: stable, no flip.
  for (const Vec3& w : {Vec3(1.0, 1e-3, 1e-3), Vec3(1e-3, 1e-3, 1.0)}) {
    BodyState stable = s;
    stable.omegaBody = w;
    const Tumble u = tumble(stable, m, Mat3::Identity(), dt, 20000);
    const Vec3 h = moments.cwiseProduct(w);
    const int axis = w.x() > w.z() ? 0 : 2;
    ASSERT_GT(h(axis), 0.0);
    for (const Vec3& wp : u.principalOmega) EXPECT_GT(wp(axis), 0.999 * w(axis));
  }
}

// The same body with its inertia given as a full tensor in turned body axes: the same motion
// (in principal axes), the same flips, the same conservation.
TEST(HostIntegrator, FullInertiaTensorTumblesTheSame) {
  const Vec3 moments(1.0, 2.0, 3.0);
  testing::Random rng(12);
  const Mat3 q = rng.rotation().toRotationMatrix();  // principal axes (columns) in body axes
  const MassProperties diagonal = makeMassProperties(1.0, moments.asDiagonal());
  const MassProperties full = makeMassProperties(1.0, q * moments.asDiagonal() * q.transpose());
  ASSERT_GT(std::abs(full.inertiaBody(0, 1)), 0.01);
  BodyState s;
  s.orientation = Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  s.omegaBody = Vec3(0.03, 1.0, 0.03);
  BodyState turned = s;
  // Body axes turned by q: the same inertial attitude of the principal axes, w in body axes.
  turned.orientation = Quat(s.orientation.toRotationMatrix() * q.transpose());
  turned.omegaBody = q * s.omegaBody;
  const double dt = 1e-3;
  const Tumble a = tumble(s, diagonal, Mat3::Identity(), dt, 100000);
  const Tumble b = tumble(turned, full, q.transpose(), dt, 100000);
  EXPECT_EQ(a.signChanges, b.signChanges);
  EXPECT_GE(b.signChanges, 4);
  EXPECT_LT(b.energyDrift, 1e-9);
  EXPECT_LT(b.momentumNormDrift, 1e-9);
  EXPECT_LT(b.inertialDrift, 1e-9);
  ASSERT_EQ(a.principalOmega.size(), b.principalOmega.size());
  // The runs differ by rounding only; near the separatrix the phase of the flips is sensitive
  // to it, so the agreement loosens slowly with time.
  double early = 0.0, late = 0.0;
  for (std::size_t i = 0; i < a.principalOmega.size(); ++i)
    (i < 20 ? early : late) = std::max(i < 20 ? early : late, (a.principalOmega[i] - b.principalOmega[i]).norm());
  std::cout << "diagonal vs full tensor, w difference: first 20 s " << early << ", to 100 s " << late << "\n";
  EXPECT_LT(early, 1e-9);
  EXPECT_LT(late, 1e-4);
}

// Spin about a principal axis: w stays put and the attitude turns at that rate, q(t) =
// (cos(W t/2), 0, 0, sin(W t/2)).
TEST(HostIntegrator, SteadySpinAboutPrincipalAxis) {
  const MassProperties m = makeMassProperties(2.0, Vec3(1.0, 2.0, 3.0).asDiagonal());
  BodyState s;
  const double w = 2.0, dt = 5e-4;
  s.omegaBody = Vec3(0, 0, w);
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) integrateBody(s, m, Vec3::Zero(), dt);
  const double t = steps * dt;
  EXPECT_LE((s.omegaBody - Vec3(0, 0, w)).norm(), 1e-14);
  const Quat expected(std::cos(0.5 * w * t), 0, 0, std::sin(0.5 * w * t));
  EXPECT_LT(std::abs(std::abs(s.orientation.dot(expected)) - 1.0), 1e-12);
  EXPECT_LT(s.orientation.angularDistance(expected), 1e-9);
}

// Axisymmetric top (I1 = I2): w_z is constant and (w_x, w_y) turns at the body-frame
// precession rate (I3 - I1) / I1 * w_z.
TEST(HostIntegrator, AxisymmetricTopPrecessesAtTheClosedFormRate) {
  const double i1 = 1.0, i3 = 1.8;
  const MassProperties m = makeMassProperties(1.0, Vec3(i1, i1, i3).asDiagonal());
  BodyState s;
  s.omegaBody = Vec3(0.4, 0.0, 1.5);
  const double rate = (i3 - i1) / i1 * 1.5, dt = 5e-4;
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) integrateBody(s, m, Vec3::Zero(), dt);
  const double t = steps * dt;
  EXPECT_LE((s.omegaBody - Vec3(0.4 * std::cos(rate * t), 0.4 * std::sin(rate * t), 1.5)).norm(), 1e-10);
}

// Constant gravity: the c.g. follows the exact parabola x0 + v0 t + g t^2 / 2, whatever dt.
TEST(HostIntegrator, GravityGivesTheExactParabola) {
  const MassProperties m = makeMassProperties(3.0, Vec3(1.0, 2.0, 2.5).asDiagonal());
  const Vec3 g(0.3, -9.80665, 0.1), x0(1.0, 200.0, -3.0), v0(50.0, 20.0, -1.0);
  for (double dt : {1e-3, 0.01, 0.1}) {
    BodyState s;
    s.positionInertial = x0;
    s.velocityInertial = v0;
    s.omegaBody = Vec3(0.1, -0.2, 0.3);
    const int steps = static_cast<int>(std::lround(2.0 / dt));
    for (int i = 0; i < steps; ++i) integrateBody(s, m, g, dt);
    const double t = steps * dt;
    const Vec3 x = x0 + v0 * t + 0.5 * t * t * g, v = v0 + t * g;
    EXPECT_LE((s.positionInertial - x).norm(), 1e-12 * x.norm()) << dt;
    EXPECT_LE((s.velocityInertial - v).norm(), 1e-12 * v.norm()) << dt;
    EXPECT_NEAR(s.orientation.norm(), 1.0, 1e-15);
  }
}

// The quaternion stays unit to round-off at every step, for random spinning asymmetric bodies.
TEST(HostIntegrator, QuaternionStaysUnit) {
  testing::Random rng(21);
  for (int body = 0; body < 20; ++body) {
    const MassProperties m = testing::randomMass(rng);
    BodyState s = testing::randomState(rng, 1.0);
    for (int i = 0; i < 2000; ++i) {
      integrateBody(s, m, Vec3(0, 0, -9.81), 1e-3);
      ASSERT_NEAR(s.orientation.norm(), 1.0, 2e-16 * 4) << body << " " << i;
      ASSERT_TRUE(s.omegaBody.allFinite());
    }
  }
}

TEST(HostIntegrator, KineticEnergyAndAngularMomentumFormulas) {
  const MassProperties m = makeMassProperties(2.0, Vec3(1.0, 2.0, 2.5).asDiagonal());
  BodyState s;
  s.positionInertial = Vec3(0, 1, 0);
  s.velocityInertial = Vec3(3, 0, 0);
  s.omegaBody = Vec3(0, 0, 2);
  s.orientation = Quat(Eigen::AngleAxisd(0.5 * 3.141592653589793, Vec3::UnitX()));  // body z -> inertial -y
  EXPECT_DOUBLE_EQ(kineticEnergy(s, m), 0.5 * 2 * 9 + 0.5 * 2.5 * 4);
  // m x cross u = 2 (0,1,0) x (3,0,0) = (0,0,-6); b^T I w = 5 * (body z in inertial) = (0,-5,0).
  EXPECT_LE((angularMomentumAboutOrigin(s, m) - Vec3(0, -5, -6)).norm(), 1e-14);
}

}  // namespace
}  // namespace scatter
