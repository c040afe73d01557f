// Numerical extremes, the host integrator (issue 4 item 4): high spin, |w| dt up to 0.5 a
// step, and long runs of 10^6 steps. RK4's own error at |w| dt = 0.5 is 1e-6 of the energy a
// step (measured, docs/stability.md), so steps above kMaxRotationPerSubstep are substepped;
// these tests hold energy, |H| and the inertial angular momentum to stated tolerances at
// every |w| dt, the attitude to a fine-step reference, and |q| = 1 to round-off throughout.
#include <gtest/gtest.h>

#include <cmath>

#include "core/host_integrator.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;

// A tumbling asymmetric body started near its intermediate axis (the hardest case: the
// Dzhanibekov flips), full tensor turned in body axes.
struct Tumbler {
  MassProperties mass;
  BodyState state;
};

Tumbler tumbler(Random& rng) {
  const Mat3 turn = rng.rotation().toRotationMatrix();
  Tumbler t{makeMassProperties(1.0, turn * Vec3(1.0, 2.0, 2.7).asDiagonal() * turn.transpose()), {}};
  t.state.orientation = rng.rotation();
  t.state.omegaBody = turn * Vec3(0.3, 5.0, 0.4);  // |w| = 5.03 rad/s
  return t;
}

Vec3 inertialMomentum(const BodyState& s, const MassProperties& m) {
  return rotationBodyToInertial(s) * (m.inertiaBody * s.omegaBody);
}

TEST(ExtremesIntegrator, SubstepCounts) {
  EXPECT_EQ(substepsFor(0.0).substeps, 1);
  EXPECT_EQ(substepsFor(kMaxRotationPerSubstep).substeps, 1);
  EXPECT_EQ(substepsFor(0.5).substeps, 25);
  EXPECT_FALSE(substepsFor(0.5).substepLimitReached);
  EXPECT_EQ(substepsFor(kMaxRotationPerSubstep * kMaxSubsteps).substeps, kMaxSubsteps);
  EXPECT_TRUE(substepsFor(1000.0).substepLimitReached);
  EXPECT_EQ(substepsFor(1000.0).substeps, kMaxSubsteps);
  EXPECT_EQ(substepsFor(std::nan("")).substeps, 1);  // a NaN is the host's to report, not a loop
}

// |w| dt from 0.01 to 0.5, 20 s of tumbling each (10^4 down to 200 steps, 16 flips): energy
// to 1e-10 relative, inertial H to 1e-8, attitude within 1e-7 rad of a reference taken with
// 64 x smaller steps (stated). Without substeps, 0.5 gave 2.4e-4 in energy, 3.4e-4 in H and
// 1.1e-2 rad over the same 20 s (measured, docs/stability.md).
TEST(ExtremesIntegrator, HighSpinUpToHalfARadianAStep) {
  Random rng(2024);
  for (double rotation : {0.01, 0.05, 0.1, 0.2, 0.5}) {
    SCOPED_TRACE(rotation);
    Tumbler t = tumbler(rng);
    const double dt = rotation / t.state.omegaBody.norm();
    const int steps = static_cast<int>(std::lround(20.0 / dt));
    BodyState reference = t.state;
    const double e0 = kineticEnergy(t.state, t.mass);
    const Vec3 h0 = inertialMomentum(t.state, t.mass);
    for (int i = 0; i < steps; ++i) {
      const IntegrationStep step = integrateBody(t.state, t.mass, Vec3::Zero(), dt);
      ASSERT_FALSE(step.substepLimitReached);
      for (int k = 0; k < 64; ++k) integrateBody(reference, t.mass, Vec3::Zero(), dt / 64);
    }
    const double energy = std::abs(kineticEnergy(t.state, t.mass) - e0) / e0;
    const double momentum = (inertialMomentum(t.state, t.mass) - h0).norm() / h0.norm();
    const double attitude = t.state.orientation.angularDistance(reference.orientation);
    std::printf("|w| dt %.2f (%d substeps): over 20 s energy %.1e, inertial H %.1e, attitude %.1e rad\n",
                rotation, substepsFor(rotation).substeps, energy, momentum, attitude);
    EXPECT_LE(energy, 1e-10);
    EXPECT_LE(momentum, 1e-8);
    EXPECT_LE(attitude, 1e-7);
    EXPECT_NEAR(t.state.orientation.norm(), 1.0, 1e-15);
  }
}

// 10^6 steps of a spinning, tumbling body at |w| dt = 5e-3 (one RK4 step each, 1000 s, about
// 800 flips): |q|^2 - 1 stays within 4 ulps at every step; energy and inertial H drift by at
// most 1e-9 relative over the run (stated; 3.6e-10 and 1.9e-10 measured, RK4's truncation
// of 4e-16 a step adding up).
TEST(ExtremesIntegrator, MillionStepsKeepTheQuaternionUnitAndTheInvariants) {
  Random rng(7);
  Tumbler t = tumbler(rng);
  const double dt = 5e-3 / t.state.omegaBody.norm();
  const double e0 = kineticEnergy(t.state, t.mass);
  const Vec3 h0 = inertialMomentum(t.state, t.mass);
  double worstUnit = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    integrateBody(t.state, t.mass, Vec3::Zero(), dt);
    worstUnit = std::max(worstUnit, std::abs(t.state.orientation.squaredNorm() - 1.0));
  }
  EXPECT_LE(worstUnit, 4 * 2.2e-16);
  const double energyDrift = std::abs(kineticEnergy(t.state, t.mass) - e0) / e0;
  const double momentumDrift = (inertialMomentum(t.state, t.mass) - h0).norm() / h0.norm();
  EXPECT_LE(energyDrift, 1e-9);
  EXPECT_LE(momentumDrift, 1e-9);
  std::printf("1e6 steps at |w| dt = 5e-3: |q|^2 - 1 at most %.1e, energy drift %.1e, "
              "inertial H drift %.1e\n", worstUnit, energyDrift, momentumDrift);
}

// Beyond the substep limit the integrator says so (and the host warns: see
// simulation_test / the CLI), and still returns finite, unit-quaternion states.
TEST(ExtremesIntegrator, SpinBeyondTheSubstepLimitIsReported) {
  Random rng(1);
  Tumbler t = tumbler(rng);
  const double dt = 200.0 / t.state.omegaBody.norm();  // 200 rad in one step
  const IntegrationStep step = integrateBody(t.state, t.mass, Vec3::Zero(), dt);
  EXPECT_TRUE(step.substepLimitReached);
  EXPECT_TRUE(t.state.omegaBody.allFinite());
  EXPECT_NEAR(t.state.orientation.norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace scatter
