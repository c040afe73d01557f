// The CLI's host loop (core/simulation.h): step count rounding, conservation over a run with
// collisions (CR = 1: energy, linear and angular momentum from SystemTotals), energy with the
// gravity potential, the observer's call order, determinism of a whole run, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <vector>

#include "core/host_integrator.h"
#include "core/simulation.h"
#include "geometry/revolution_profile.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

TEST(StepCount, RoundsToNearestWhenCloseElseUp) {
  EXPECT_EQ(stepCount(0.01, 1e-5), 1000);  // 999.9999999999999 in doubles
  EXPECT_EQ(stepCount(0.3, 0.1), 3);       // 2.9999999999999996
  EXPECT_EQ(stepCount(1.0, 0.1), 10);
  EXPECT_EQ(stepCount(1.0, 0.25), 4);
  EXPECT_EQ(stepCount(1.0, 0.3), 4);   // 3.33: the last step overshoots rather than stopping short
  EXPECT_EQ(stepCount(1.0, 0.6), 2);   // 1.67
  EXPECT_EQ(stepCount(1e-3, 1.0), 1);  // shorter than one step: one step
  EXPECT_EQ(stepCount(100.0, 1e-4), 1000000);
  EXPECT_EQ(stepCount(1.0 + 1e-6, 0.1), 11);  // 10.00001 is not within 1e-9 of 10
}

std::vector<ChainSphere> rodSpheres() {
  std::vector<ChainSphere> s;
  for (int k = -3; k <= 3; ++k) s.push_back({0.08 * k, 0.06});
  return s;
}

// A few bodies on collision courses: two rods crossing, a sphere hitting a rod's end off
// centre (so spins appear), and two spheres head on; spinning, arbitrary attitudes.
struct Scene {
  CollisionService service{CollisionSettings{1.0, 1000, {}}};
  std::vector<BodyState> states;
  void add(std::shared_ptr<const Shape> shape, const MassProperties& m, const BodyState& s) {
    service.addBody(std::move(shape), m);
    states.push_back(s);
  }
};

BodyState moving(const Vec3& x, const Vec3& v, const Quat& q, const Vec3& w) {
  BodyState s;
  s.positionInertial = x;
  s.velocityInertial = v;
  s.orientation = q;
  s.omegaBody = w;
  return s;
}

// A uniform body of the rod's shape: principal axes along its axis, as for every body of
// revolution (a full random tensor would make the attitude integrator, not the collisions,
// the largest error here).
MassProperties rodMass(double mass) {
  const RevolutionMassProperties u = chainMassProperties(makeSphereChain(rodSpheres()));
  const double density = mass / u.volume;
  return makeMassProperties(mass, Vec3(u.axialInertia, u.transverseInertia, u.transverseInertia).asDiagonal() * density);
}

void buildScene(Scene& s) {
  testing::Random rng(2024);
  const auto rod = makeChainShape(makeSphereChain(rodSpheres()));
  const auto ball = makeChainShape(makeSingleSphere(0.08));
  const Quat alongY(Eigen::AngleAxisd(0.5 * 3.141592653589793, Vec3::UnitZ()));
  s.add(rod, rodMass(1.0), moving(Vec3(0, 0, 0), Vec3(2, 0, 0), Quat::Identity(), Vec3(0.3, 0.5, -0.2)));
  s.add(rod, rodMass(1.7), moving(Vec3(0.6, 0.05, 0.02), Vec3(-2, 0, 0), alongY, Vec3(-0.4, 0.1, 0.6)));
  s.add(ball, testing::solidSphereMass(0.7, 0.08), moving(Vec3(2.0, 0.2, 1.0), Vec3(0, 0, -3), Quat::Identity(), Vec3(1, 2, 3)));
  s.add(rod, rodMass(0.8), moving(Vec3(1.85, 0.2, 0.0), Vec3(0, 0, 0.5), Quat::Identity(), Vec3::Zero()));
  s.add(ball, testing::solidSphereMass(1.3, 0.08), moving(Vec3(-2, 2, 0), Vec3(3, 0, 0), Quat::Identity(), Vec3::Zero()));
  s.add(ball, testing::solidSphereMass(0.4, 0.08), moving(Vec3(-1, 2.01, 0), Vec3(-3, 0, 0), rng.rotation(), Vec3(0, 5, 0)));
}

double relativeDifference(const Vec3& a, const Vec3& b, double scale) { return (a - b).norm() / scale; }

// CR = 1 and no gravity: impulses conserve momentum (linear and angular about the origin) and
// energy exactly, free flight conserves them too; what is left is rounding and the attitude
// integrator's error, which at these rates is far below 1e-12.
TEST(RunSimulation, ConservesEnergyAndMomentumWithCollisions) {
  Scene s;
  buildScene(s);
  SimulationObserver quiet;
  const SimulationResult r = runSimulation(s.service, s.states, {1.0, 1e-3, 0.0, Vec3::Zero()}, quiet);
  EXPECT_EQ(r.steps, 1000);
  ASSERT_GE(r.impulses, 3) << "the scene must collide";
  EXPECT_EQ(r.sweepLimitHits, 0);
  double pScale = 0.0, lScale = 0.0;
  for (int i = 0; i < s.service.bodyCount(); ++i) {
    const MassProperties& m = s.service.massProperties(i);
    pScale += m.mass * s.states[i].velocityInertial.norm();
    lScale += angularMomentumAboutOrigin(s.states[i], m).norm() +
              angularMomentumAboutOrigin(r.finalStates[i], m).norm();
  }
  std::cout << r.impulses << " impulses; relative drift: energy "
            << std::abs(r.final.energy - r.initial.energy) / r.initial.kineticEnergy << ", momentum "
            << relativeDifference(r.final.linearMomentum, r.initial.linearMomentum, pScale)
            << ", angular momentum "
            << relativeDifference(r.final.angularMomentum, r.initial.angularMomentum, lScale) << "\n";
  EXPECT_NEAR(r.final.kineticEnergy, r.initial.kineticEnergy, 1e-12 * r.initial.kineticEnergy);
  EXPECT_NEAR(r.final.energy, r.initial.energy, 1e-12 * r.initial.kineticEnergy);
  EXPECT_LE(relativeDifference(r.final.linearMomentum, r.initial.linearMomentum, pScale), 1e-13);
  EXPECT_LE(relativeDifference(r.final.angularMomentum, r.initial.angularMomentum, lScale), 1e-12);
  // The collisions did exchange momentum: velocities changed.
  EXPECT_GT((r.finalStates[4].velocityInertial - s.states[4].velocityInertial).norm(), 1.0);
}

// With gravity, the energy kinetic + (-m g.x) is conserved: translation is integrated exactly
// and impulses conserve kinetic energy, so it drifts only at the level of rounding and of the
// attitude integrator. Linear momentum gains exactly M g t.
TEST(RunSimulation, EnergyWithGravityPotentialDriftsOnlyAtIntegratorLevel) {
  Scene s;
  buildScene(s);
  const Vec3 g(0, 0, -9.81);
  SimulationObserver quiet;
  const SimulationResult r = runSimulation(s.service, s.states, {1.0, 1e-3, 0.1, g}, quiet);
  ASSERT_GE(r.impulses, 3);
  double totalMass = 0.0, scale = 0.0;
  for (int i = 0; i < s.service.bodyCount(); ++i) {
    const MassProperties& m = s.service.massProperties(i);
    totalMass += m.mass;
    scale += m.mass * (s.states[i].velocityInertial.norm() + 9.81);
  }
  const double energyScale = r.initial.kineticEnergy + std::abs(r.initial.energy - r.initial.kineticEnergy) + totalMass * 9.81 * 5.0;
  EXPECT_NEAR(r.final.energy, r.initial.energy, 1e-10 * energyScale);
  EXPECT_GT(std::abs(r.final.kineticEnergy - r.initial.kineticEnergy), 1.0);  // gravity did work
  EXPECT_LE(relativeDifference(r.final.linearMomentum, r.initial.linearMomentum + totalMass * g * 1.0, scale), 1e-12);
}

struct Recorder : SimulationObserver {
  struct Output {
    double time;
    std::vector<BodyState> states;
  };
  std::vector<Output> outputs;
  std::vector<double> collisionTimes;
  std::vector<std::int64_t> progress;
  void onOutput(double time, std::span<const BodyState> states) override {
    outputs.push_back({time, {states.begin(), states.end()}});
  }
  void onCollisions(double time, const CollisionReport& report) override {
    EXPECT_FALSE(report.contacts.empty());
    collisionTimes.push_back(time);
  }
  void onProgress(std::int64_t step, std::int64_t steps) override {
    EXPECT_EQ(steps, 250);
    progress.push_back(step);
  }
};

// The observer sees t = 0 first, with the states as given (before any impulse, even for bodies
// touching and approaching at t = 0), then every output interval, then the end.
TEST(RunSimulation, ObserverGetsTimeZeroFirstThenIntervals) {
  CollisionService service(CollisionSettings{1.0, 1000, {}});
  const auto ball = makeChainShape(makeSingleSphere(0.5));
  const MassProperties m = testing::solidSphereMass(1.0, 0.5);
  service.addBody(ball, m);
  service.addBody(ball, m);
  std::vector<BodyState> states(2);
  states[0].positionInertial = Vec3(0, 0, 0);
  states[0].velocityInertial = Vec3(1, 0, 0);
  states[1].positionInertial = Vec3(0.999, 0, 0);  // overlapping and approaching at t = 0
  Recorder rec;
  const SimulationResult r = runSimulation(service, states, {0.25, 1e-3, 0.1, Vec3::Zero()}, rec);
  ASSERT_GE(rec.outputs.size(), 3u);
  EXPECT_EQ(rec.outputs.front().time, 0.0);
  EXPECT_EQ(rec.outputs.front().states[0].velocityInertial, Vec3(1, 0, 0));  // before the impulse
  EXPECT_EQ(rec.outputs.front().states[1].velocityInertial, Vec3::Zero());
  ASSERT_FALSE(rec.collisionTimes.empty());
  EXPECT_EQ(rec.collisionTimes.front(), 0.0);  // the check at t = 0
  // Outputs at 0, 0.1, 0.2 and the end 0.25, in increasing time.
  std::vector<double> times;
  for (const auto& o : rec.outputs) times.push_back(o.time);
  ASSERT_EQ(times.size(), 4u);
  EXPECT_NEAR(times[1], 0.1, 1e-12);
  EXPECT_NEAR(times[2], 0.2, 1e-12);
  EXPECT_NEAR(times[3], 0.25, 1e-12);
  // Progress once per step, in order.
  ASSERT_EQ(rec.progress.size(), 250u);
  for (std::size_t i = 0; i < rec.progress.size(); ++i) EXPECT_EQ(rec.progress[i], static_cast<std::int64_t>(i + 1));
  // The head-on exchange happened at t = 0: B carries the speed at the end.
  EXPECT_NEAR(r.finalStates[1].velocityInertial.x(), 1.0, 1e-15);
  EXPECT_NEAR(r.finalStates[0].velocityInertial.x(), 0.0, 1e-15);
  // Output interval 0: every step, plus t = 0.
  Recorder every;
  std::vector<BodyState> fresh(2);
  fresh[1].positionInertial = Vec3(3, 0, 0);
  CollisionService quiet;
  quiet.addBody(ball, m);
  quiet.addBody(ball, m);
  every.progress.reserve(250);
  runSimulation(quiet, fresh, {0.25, 1e-3, 0.0, Vec3::Zero()}, every);
  EXPECT_EQ(every.outputs.size(), 251u);
  // An interval no longer than the step is every step too, at the same times: equal to the
  // step, just under it, and so short (1e-300 s) that adding it to 0.001 s changes nothing
  // (counted up interval by interval, that never reached the first step).
  for (double interval : {1e-3, 0.999e-3, 1e-12, 1e-300}) {
    Recorder fine;
    runSimulation(quiet, fresh, {0.25, 1e-3, interval, Vec3::Zero()}, fine);
    ASSERT_EQ(fine.outputs.size(), every.outputs.size()) << interval;
    for (std::size_t i = 0; i < fine.outputs.size(); ++i)
      EXPECT_EQ(fine.outputs[i].time, every.outputs[i].time) << interval;
  }
  // Just over the step: the first step at or past each multiple of the interval, so the
  // first output after t = 0 is at 2 ms, and one output fewer than every step.
  Recorder coarse;
  runSimulation(quiet, fresh, {0.25, 1e-3, 1.001e-3, Vec3::Zero()}, coarse);
  ASSERT_GE(coarse.outputs.size(), 3u);
  EXPECT_NEAR(coarse.outputs[1].time, 2e-3, 1e-15);
  EXPECT_EQ(coarse.outputs.size(), every.outputs.size() - 1);
}

// A whole run, twice: identical final states bit for bit.
TEST(RunSimulation, DeterministicBitForBit) {
  Scene a, b;
  buildScene(a);
  buildScene(b);
  SimulationObserver quiet;
  const SimulationSettings settings{1.0, 1e-3, 0.0, Vec3(0, 0, -9.81)};
  const SimulationResult ra = runSimulation(a.service, a.states, settings, quiet);
  const SimulationResult rb = runSimulation(b.service, b.states, settings, quiet);
  ASSERT_EQ(ra.impulses, rb.impulses);
  for (std::size_t i = 0; i < ra.finalStates.size(); ++i) {
    const BodyState &x = ra.finalStates[i], &y = rb.finalStates[i];
    EXPECT_EQ(0, std::memcmp(x.positionInertial.data(), y.positionInertial.data(), 3 * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(x.orientation.coeffs().data(), y.orientation.coeffs().data(), 4 * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(x.velocityInertial.data(), y.velocityInertial.data(), 3 * sizeof(double)));
    EXPECT_EQ(0, std::memcmp(x.omegaBody.data(), y.omegaBody.data(), 3 * sizeof(double)));
  }
}

TEST(RunSimulation, ValidationAndNonFiniteStates) {
  CollisionService service;
  const auto ball = makeChainShape(makeSingleSphere(0.5));
  service.addBody(ball, testing::solidSphereMass(1.0, 0.5));
  SimulationObserver quiet;
  std::vector<BodyState> one(1);
  EXPECT_THROW(runSimulation(service, one, {0.0, 1e-3, 0.0, Vec3::Zero()}, quiet), std::invalid_argument);
  EXPECT_THROW(runSimulation(service, one, {1.0, 0.0, 0.0, Vec3::Zero()}, quiet), std::invalid_argument);
  EXPECT_THROW(runSimulation(service, one, {1.0, 1e-3, -1.0, Vec3::Zero()}, quiet), std::invalid_argument);
  EXPECT_THROW(runSimulation(service, std::vector<BodyState>(2), {1.0, 1e-3, 0.0, Vec3::Zero()}, quiet),
               std::invalid_argument);
  one[0].velocityInertial.x() = std::numeric_limits<double>::quiet_NaN();
  try {
    runSimulation(service, one, {1.0, 1e-3, 0.0, Vec3::Zero()}, quiet);
    ADD_FAILURE() << "no SimulationError";
  } catch (const SimulationError& e) {
    EXPECT_EQ(e.body, 0);
    EXPECT_EQ(e.time, 0.0);
  }
}

// The host's record of its time-step limits: the largest |w| dt, the body steps beyond the
// attitude integrator's substep limit (a body at 1e5 rad/s with dt = 1 ms: 100 rad a step),
// and none of it for a calm run.
// The integration runs on the service's threads (parallelForBodies): a run of 20,000 bodies
// (three blocks) with collisions, some spinning past the attitude integrator's limit, gives
// the same bits and the same limits for 1, 2 and 3 threads.
TEST(RunSimulation, SameBitsForAnyThreadCount) {
  const auto ball = makeChainShape(makeSingleSphere(0.05));
  const auto rod = makeChainShape(makeSphereChain(rodSpheres()));
  const auto run = [&](int threads) {
    CollisionSettings collision;
    collision.threads = threads;
    collision.minBodiesForThreads = 0;
    CollisionService service(collision);
    testing::Random rng(77);
    std::vector<BodyState> states;
    for (int i = 0; i < 20000; ++i) {
      service.addBody(i % 2 ? ball : rod, testing::randomMass(rng));
      BodyState s = testing::randomState(rng, 12.0);
      if (i % 997 == 0) s.omegaBody = Vec3(0, 0, 1e5);  // past the substep limit at 1e-3 s
      states.push_back(s);
    }
    SimulationObserver none;
    return runSimulation(service, states, SimulationSettings{4e-3, 1e-3, 0.0, Vec3(0, 0, -9.81)},
                         none);
  };
  const SimulationResult one = run(1);
  ASSERT_GT(one.impulses, 100);
  ASSERT_GT(one.timeStepSafety.substepLimitHits, 0);
  for (int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    const SimulationResult many = run(threads);
    EXPECT_EQ(many.impulses, one.impulses);
    EXPECT_EQ(many.timeStepSafety.substepLimitHits, one.timeStepSafety.substepLimitHits);
    EXPECT_EQ(many.timeStepSafety.maxRotationPerStep, one.timeStepSafety.maxRotationPerStep);
    ASSERT_EQ(many.finalStates.size(), one.finalStates.size());
    for (std::size_t i = 0; i < one.finalStates.size(); ++i) {
      const BodyState &x = many.finalStates[i], &y = one.finalStates[i];
      ASSERT_EQ(0, std::memcmp(x.positionInertial.data(), y.positionInertial.data(), 3 * sizeof(double))) << i;
      ASSERT_EQ(0, std::memcmp(x.orientation.coeffs().data(), y.orientation.coeffs().data(), 4 * sizeof(double))) << i;
      ASSERT_EQ(0, std::memcmp(x.velocityInertial.data(), y.velocityInertial.data(), 3 * sizeof(double))) << i;
      ASSERT_EQ(0, std::memcmp(x.omegaBody.data(), y.omegaBody.data(), 3 * sizeof(double))) << i;
    }
  }
}

TEST(RunSimulation, RecordsTheAttitudeIntegratorsLimits) {
  CollisionService service;
  service.addBody(makeChainShape(makeSingleSphere(0.1)), testing::solidSphereMass(1.0, 0.1));
  service.addBody(makeChainShape(makeSingleSphere(0.1)), testing::solidSphereMass(1.0, 0.1));
  std::vector<BodyState> states(2);
  states[1].positionInertial = Vec3(5, 0, 0);
  states[0].omegaBody = Vec3(0, 0, 1e5);
  states[1].omegaBody = Vec3(0, 0, 1);
  SimulationSettings settings;
  settings.duration = 3e-3;
  settings.timeStep = 1e-3;
  SimulationObserver none;
  const SimulationResult fast = runSimulation(service, states, settings, none);
  EXPECT_EQ(fast.timeStepSafety.substepLimitHits, 3);
  EXPECT_NEAR(fast.timeStepSafety.maxRotationPerStep, 100.0, 1e-9);
  EXPECT_FALSE(fast.timeStepSafety.hasFirstRisk);  // a spinning sphere moves none of its surface
  states[0].omegaBody = Vec3(0, 0, 1);
  const SimulationResult calm = runSimulation(service, states, settings, none);
  EXPECT_EQ(calm.timeStepSafety.substepLimitHits, 0);
  EXPECT_NEAR(calm.timeStepSafety.maxRotationPerStep, 1e-3, 1e-15);
}

}  // namespace
}  // namespace scatter
