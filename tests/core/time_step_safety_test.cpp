// Time-step safety (core/time_step_safety.h): the tunnelling-risk test fires for a fast thin
// pair and not for a slow one; without the continuous check two fast bodies pass through each
// other between two end-of-step checks, with it they bounce at the time of impact with
// momentum and energy conserved; conservative advancement never passes the first contact and
// finds it to its stated distance (closed forms for spheres, sampled for spinning rods, FCL for
// meshes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/host_integrator.h"
#include "core/mesh_body.h"
#include "core/simulation.h"
#include "core/time_step_safety.h"
#include "io/scene.h"
#include "tests/core/test_bodies.h"
#include "tests/core/test_prism_mesh.h"

namespace scatter {
namespace {

using testing::Random;

BodyState moving(const Vec3& position, const Vec3& velocity, const Quat& q = Quat::Identity(),
                 const Vec3& omega = Vec3::Zero()) {
  BodyState s;
  s.positionInertial = position;
  s.velocityInertial = velocity;
  s.orientation = q;
  s.omegaBody = omega;
  return s;
}

// A rod of `count` spheres of radius r at spacing r along x, centred on its c.g.
SphereChain rodChain(int count, double r) {
  std::vector<ChainSphere> spheres;
  for (int k = 0; k < count; ++k) spheres.push_back({(k - 0.5 * (count - 1)) * r, r});
  return makeSphereChain(spheres);
}

MassProperties rodMass(double mass, double length, double r) {
  return makeMassProperties(
      mass, Vec3(0.5 * mass * r * r, mass * length * length / 12, mass * length * length / 12).asDiagonal());
}

// Two small spheres (radius 0.01 m, thickness 0.02 m) closing head on.
struct PairScene {
  CollisionService service;
  std::vector<BodyState> states;
  explicit PairScene(double speed, double halfGap = 0.53, double restitution = 1.0)
      : service(CollisionSettings{restitution, 1000, {}}) {
    const auto ball = makeChainShape(makeSingleSphere(0.01));
    service.addBody(ball, testing::solidSphereMass(1.0, 0.01));
    service.addBody(ball, testing::solidSphereMass(1.0, 0.01));
    states = {moving(Vec3(-halfGap, 0, 0), Vec3(speed, 0, 0)), moving(Vec3(halfGap, 0, 0), Vec3(-speed, 0, 0))};
  }
};

TEST(TimeStepSafety, ReachAndThickness) {
  const auto ball = makeChainShape(makeSingleSphere(0.25));
  EXPECT_NEAR(bodyReach(*ball), 0.25, 1e-12);
  EXPECT_NEAR(bodyThickness(*ball), 0.5, 1e-12);
  const auto rod = makeChainShape(rodChain(21, 0.05));  // 1.1 m long, 0.1 m thick
  EXPECT_NEAR(bodyThickness(*rod), 0.1, 1e-12);
  EXPECT_NEAR(bodyReach(*rod), 0.55, 1e-12);
  const MeshBody disc = makeMeshBody(testing::prismMesh(0.1, 1e-3, 32));  // a disc: its thickness
  EXPECT_NEAR(bodyThickness(*disc.shape), 1e-3, 1e-9);
}

// Fast and thin: 200 m/s closing, dt = 1e-3 s: 0.2 m a step against 0.02 m. Slow: 2 m/s,
// 2 mm a step, under half the thickness. Fast but farther apart than a step can close: none.
TEST(TimeStepSafety, RiskFiresForFastThinPairAndNotForSlowOne) {
  const double dt = 1e-3;
  PairScene fast(100.0, 0.1);
  const auto risks = tunnellingRisks(fast.service, fast.states, dt);
  ASSERT_EQ(risks.size(), 1u);
  EXPECT_EQ(risks[0].bodyA, 0);
  EXPECT_EQ(risks[0].bodyB, 1);
  EXPECT_NEAR(risks[0].travel, 0.2, 1e-12);
  EXPECT_NEAR(risks[0].thickness, 0.02, 1e-12);

  PairScene slow(1.0, 0.1);
  EXPECT_TRUE(tunnellingRisks(slow.service, slow.states, dt).empty());
  PairScene farApart(100.0, 0.53);  // gap 1.04 m > 0.2 m: not this step
  EXPECT_TRUE(tunnellingRisks(farApart.service, farApart.states, dt).empty());
  // The bound is the fraction of the thickness: 0.2 m is at risk for 0.5 x 0.02, not for 20 x 0.02.
  EXPECT_TRUE(tunnellingRisks(fast.service, fast.states, dt, 20.0).empty());

  // Spin alone: a rod 1.1 m long spinning at 100 rad/s beside another at rest. Its tip moves
  // 0.055 m a step at dt = 1e-3, more than half the rods' 0.1 m thickness.
  CollisionService rods;
  const auto rod = makeChainShape(rodChain(21, 0.05));
  rods.addBody(rod, rodMass(1.0, 1.1, 0.05));
  rods.addBody(rod, rodMass(1.0, 1.1, 0.05));
  std::vector<BodyState> spinning = {moving(Vec3::Zero(), Vec3::Zero(), Quat::Identity(), Vec3(0, 0, 100)),
                                     moving(Vec3(0, 0.5, 0.3), Vec3::Zero())};
  EXPECT_EQ(tunnellingRisks(rods, spinning, dt).size(), 1u);
  spinning[0].omegaBody = Vec3(0, 0, 1);
  EXPECT_TRUE(tunnellingRisks(rods, spinning, dt).empty());
  EXPECT_THROW(tunnellingRisks(rods, spinning, 0.0), std::invalid_argument);
}

// Many bodies: the risks are exactly the pairs that satisfy the definition, found by brute
// force (the grid and the O(N) early exit change nothing).
TEST(TimeStepSafety, RisksMatchTheDefinitionByBruteForce) {
  Random rng(77);
  CollisionService service;
  std::vector<BodyState> states;
  const auto ball = makeChainShape(makeSingleSphere(0.02));
  const auto rod = makeChainShape(rodChain(9, 0.02));
  for (int i = 0; i < 200; ++i) {
    const bool isRod = i % 3 == 0;
    service.addBody(isRod ? rod : ball, isRod ? rodMass(1.0, 0.2, 0.02) : testing::solidSphereMass(1.0, 0.02));
    states.push_back(moving(rng.inBox(1.0), rng.inBall(i % 5 == 0 ? 100.0 : 1.0), rng.rotation(),
                            rng.inBall(i % 7 == 0 ? 300.0 : 1.0)));
  }
  const double dt = 1e-3;
  std::vector<std::pair<BodyId, BodyId>> expected, borderline;
  for (int a = 0; a < 200; ++a)
    for (int b = a + 1; b < 200; ++b) {
      auto spin = [&](int i) {
        return service.shape(i).isCentredSphere ? 0.0 : states[i].omegaBody.norm() * bodyReach(service.shape(i));
      };
      const double closing = (states[a].velocityInertial - states[b].velocityInertial).norm();
      const double travel = (closing + spin(a) + spin(b)) * dt;
      const double thin = std::min(bodyThickness(service.shape(a)), bodyThickness(service.shape(b)));
      // Closest approach of the c.g.s over the step, sampled finely (the library solves it).
      double closest = 1e300;
      for (int k = 0; k <= 2000; ++k) {
        const double t = dt * k / 2000.0;
        closest = std::min(closest, (states[a].positionInertial - states[b].positionInertial +
                                     t * (states[a].velocityInertial - states[b].velocityInertial)).norm());
      }
      const double reach = bodyReach(service.shape(a)) + bodyReach(service.shape(b));
      if (!(travel > kTunnellingFraction * thin)) continue;
      if (closest <= reach) expected.emplace_back(a, b);
      else if (closest <= reach * (1 + 1e-5)) borderline.emplace_back(a, b);  // sampling can't tell
    }
  const auto risks = tunnellingRisks(service, states, dt);
  ASSERT_GT(expected.size(), 3u);  // the scene does have risks
  std::size_t k = 0;
  for (const TunnellingRisk& r : risks) {
    const std::pair<BodyId, BodyId> pair{r.bodyA, r.bodyB};
    if (k < expected.size() && expected[k] == pair) {
      ++k;
      continue;
    }
    EXPECT_NE(std::find(borderline.begin(), borderline.end(), pair), borderline.end())
        << r.bodyA << " " << r.bodyB;
  }
  EXPECT_EQ(k, expected.size());  // every expected pair, in order
}

SimulationResult run(PairScene& scene, bool continuous, double duration, double dt) {
  SimulationSettings settings;
  settings.duration = duration;
  settings.timeStep = dt;
  settings.continuousCollision = continuous;
  SimulationObserver none;
  return runSimulation(scene.service, scene.states, settings, none);
}

// Without the check: at dt = 1e-3 the spheres are 0.06 m apart after 5 steps and 0.14 m past
// each other after 6; no end-of-step check sees them touch, and they fly on (the warning
// counts the steps). With it: they meet at t = (1.06 - 0.02) / 200 = 5.2 ms, exchange
// velocities (equal masses, CR = 1), and come back apart, momentum and energy conserved.
TEST(TimeStepSafety, WithoutTheCheckTheyPassThroughWithItTheyBounce) {
  const double dt = 1e-3, duration = 0.012;
  PairScene plain(100.0);
  const SimulationResult through = run(plain, false, duration, dt);
  EXPECT_EQ(through.impulses, 0);
  EXPECT_GT(through.finalStates[0].positionInertial.x(), through.finalStates[1].positionInertial.x());
  EXPECT_EQ(through.finalStates[0].velocityInertial, Vec3(100, 0, 0));
  EXPECT_GE(through.timeStepSafety.stepsAtRisk, 1);
  EXPECT_TRUE(through.timeStepSafety.hasFirstRisk);
  EXPECT_NEAR(through.timeStepSafety.firstRiskTravel, 0.2, 1e-12);

  PairScene checked(100.0);
  std::vector<double> impactTimes;
  struct Times : SimulationObserver {
    std::vector<double>* times;
    void onCollisions(double t, const CollisionReport& r) override {
      for (std::size_t k = 0; k < r.impulses.size(); ++k) times->push_back(t);
    }
  } observer;
  observer.times = &impactTimes;
  SimulationSettings settings;
  settings.duration = duration;
  settings.timeStep = dt;
  settings.continuousCollision = true;
  const SimulationResult bounced = runSimulation(checked.service, checked.states, settings, observer);
  ASSERT_EQ(bounced.impulses, 1);
  EXPECT_EQ(bounced.timeStepSafety.impactsResolved, 1);
  ASSERT_EQ(impactTimes.size(), 1u);
  // Taken within kImpactDistanceFraction x 0.02 m of contact, i.e. 1e-7 s before it.
  EXPECT_LE(impactTimes[0], 5.2e-3 + 1e-12);
  EXPECT_GE(impactTimes[0], 5.2e-3 - 2e-7);
  const auto& f = bounced.finalStates;
  EXPECT_LT(f[0].positionInertial.x(), f[1].positionInertial.x());
  EXPECT_NEAR(f[0].velocityInertial.x(), -100.0, 1e-12);
  EXPECT_NEAR(f[1].velocityInertial.x(), 100.0, 1e-12);
  EXPECT_LE((bounced.final.linearMomentum - bounced.initial.linearMomentum).norm(), 1e-12 * 200);
  EXPECT_NEAR(bounced.final.energy, bounced.initial.energy, 1e-12 * bounced.initial.energy);
  EXPECT_LE((bounced.final.angularMomentum - bounced.initial.angularMomentum).norm(), 1e-12 * 100);
  // Every step: positions are those of the bounce at the impact time.
  const double tImpact = impactTimes[0];
  EXPECT_NEAR(f[0].positionInertial.x(), -0.53 + 100 * tImpact - 100 * (duration - tImpact), 1e-12);
}

// 100 pairs meeting at the same instant within one step (more than kMaxImpactsPerStep): all
// are resolved in one pass at that time, none passes through, and the totals hold.
TEST(TimeStepSafety, SimultaneousImpactsAllBounce) {
  CollisionService service;
  std::vector<BodyState> states;
  const auto ball = makeChainShape(makeSingleSphere(0.01));
  for (int p = 0; p < 100; ++p) {
    const Vec3 lane(0.0, 0.5 * (p % 10), 0.5 * (p / 10));
    for (double side : {-1.0, 1.0}) {
      service.addBody(ball, testing::solidSphereMass(1.0 + 0.01 * p, 0.01));
      states.push_back(moving(lane + Vec3(0.25 * side, 0, 0), Vec3(-100.0 * side, 0, 0)));
    }
  }
  SimulationSettings settings;
  settings.duration = 0.01;
  settings.timeStep = 1e-3;
  settings.continuousCollision = true;
  SimulationObserver none;
  const SimulationResult r = runSimulation(service, states, settings, none);
  EXPECT_EQ(r.impulses, 100);
  EXPECT_EQ(r.timeStepSafety.impactLimitSteps, 0);
  for (int p = 0; p < 100; ++p) {
    EXPECT_LT(r.finalStates[2 * p].positionInertial.x(), r.finalStates[2 * p + 1].positionInertial.x()) << p;
    EXPECT_NEAR(r.finalStates[2 * p].velocityInertial.x(), -100.0, 1e-9) << p;
  }
  EXPECT_NEAR(r.final.energy, r.initial.energy, 1e-12 * r.initial.energy);
  EXPECT_LE((r.final.linearMomentum - r.initial.linearMomentum).norm(), 1e-12 * 2e4);
}

// 70 pairs meeting at 70 different instants of one step: the first kMaxImpactsPerStep (64)
// are resolved, the step is then finished plainly, and the limit is reported.
TEST(TimeStepSafety, ImpactTimesBeyondTheLimitAreReported) {
  CollisionService service;
  std::vector<BodyState> states;
  const auto ball = makeChainShape(makeSingleSphere(0.01));
  const double dt = 1e-3;
  for (int p = 0; p < 70; ++p) {
    const Vec3 lane(0.0, 0.5 * (p % 10), 0.5 * (p / 10));
    // Closing at 200 m/s from a gap that takes (p + 1) / 80 of the step.
    const double halfGap = 0.01 + 0.5 * 200.0 * dt * (p + 1) / 80.0;
    for (double side : {-1.0, 1.0}) {
      service.addBody(ball, testing::solidSphereMass(1.0, 0.01));
      states.push_back(moving(lane + Vec3(halfGap * side, 0, 0), Vec3(-100.0 * side, 0, 0)));
    }
  }
  SimulationSettings settings;
  settings.duration = dt;
  settings.timeStep = dt;
  settings.continuousCollision = true;
  SimulationObserver none;
  const SimulationResult r = runSimulation(service, states, settings, none);
  EXPECT_EQ(r.timeStepSafety.impactLimitSteps, 1);
  EXPECT_EQ(r.timeStepSafety.impactsResolved, kMaxImpactsPerStep);
}

// A step without risk is the same step with or without the check, bit for bit.
TEST(TimeStepSafety, CheckChangesNothingWithoutRisk) {
  PairScene a(1.0, 0.02), b(1.0, 0.02);
  const SimulationResult plain = run(a, false, 0.05, 1e-3);
  const SimulationResult checked = run(b, true, 0.05, 1e-3);
  ASSERT_GE(plain.impulses, 1);  // they do collide, slowly
  EXPECT_EQ(plain.impulses, checked.impulses);
  EXPECT_EQ(checked.timeStepSafety.stepsAtRisk, 0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(plain.finalStates[i].positionInertial, checked.finalStates[i].positionInertial);
    EXPECT_EQ(plain.finalStates[i].velocityInertial, checked.finalStates[i].velocityInertial);
  }
}

// Spheres on straight lines: the first contact solves |d0 + v t| = r_A + r_B exactly.
// Conservative advancement returns a time no later than that, within the stopping distance
// (1e-3 of the thickness) over the closing rate of it, for head-on and oblique approaches.
TEST(TimeStepSafety, TimeOfImpactOfSpheresMatchesTheClosedForm) {
  Random rng(31);
  CollisionService service;
  const double rA = 0.03, rB = 0.05;
  service.addBody(makeChainShape(makeSingleSphere(rA)), testing::solidSphereMass(1.0, rA));
  service.addBody(makeChainShape(makeSingleSphere(rB)), testing::solidSphereMass(3.0, rB));
  int hits = 0;
  for (int i = 0; i < 500; ++i) {
    const Vec3 d0 = rng.unitVector() * rng.uniform(0.1, 1.0);  // A - B at t = 0
    const Vec3 miss = rng.inBall(0.07);
    const Vec3 v = (-d0 + miss).normalized() * rng.uniform(10.0, 1000.0);  // relative velocity of A
    const BodyState a0 = moving(Vec3(5, -2, 1) + d0, v + Vec3(1, 2, 3)), b0 = moving(Vec3(5, -2, 1), Vec3(1, 2, 3));
    const double dt = 2.0 * d0.norm() / v.norm();
    // |d0 + v t|^2 = R^2: t = (-d0.v - sqrt((d0.v)^2 - v.v (d0.d0 - R^2))) / v.v
    const double R = rA + rB, dv = d0.dot(v), vv = v.squaredNorm();
    const double disc = dv * dv - vv * (d0.squaredNorm() - R * R);
    const auto impact = timeOfImpact(service, 0, 1, a0, b0, dt, Vec3(0, 0, -9.81));
    if (disc < 0) {
      EXPECT_FALSE(impact) << i;
      continue;
    }
    const double exact = (-dv - std::sqrt(disc)) / vv;
    if (!impact) {  // a graze shallower than the stopping distance
      EXPECT_LE(std::sqrt(d0.squaredNorm() - dv * dv / vv), R + 1e-3 * 2 * rA * 1.01) << i;
      continue;
    }
    ++hits;
    const double slack = 1e-3 * 2 * rA;  // kImpactDistanceFraction x the thinner thickness
    EXPECT_LE(impact->time, exact * (1 + 1e-12)) << i;
    // Then the spheres are apart by at most the stopping distance (from the closed form).
    const double gapThen = (d0 + impact->time * v).norm() - R;
    EXPECT_GE(gapThen, -1e-12) << i;
    EXPECT_LE(gapThen, slack * (1 + 1e-9)) << i;
    EXPECT_NEAR(impact->distance, gapThen, 1e-12) << i;
    // The normal is B's, towards A, along the line of centres then.
    const Vec3 line = impact->stateA.positionInertial - impact->stateB.positionInertial;
    EXPECT_LE((impact->contact.normalInertial - line.normalized()).norm(), 1e-9) << i;
  }
  EXPECT_GT(hits, 300);
}

// Two rods, one spinning fast and both translating: the advanced time is never past the first
// contact (sampling the motion finely before it finds no contact), and at it the rods are
// within the stopping distance.
TEST(TimeStepSafety, TimeOfImpactOfSpinningRodsNeverPassesContact) {
  Random rng(5);
  CollisionService service;
  const auto rod = makeChainShape(rodChain(21, 0.01));  // 0.22 m long, 0.02 m thick
  service.addBody(rod, rodMass(1.0, 0.22, 0.01));
  service.addBody(rod, rodMass(2.0, 0.22, 0.01));
  int hits = 0;
  for (int i = 0; i < 40; ++i) {
    const BodyState a0 = moving(rng.unitVector() * 0.4, rng.inBall(5.0), rng.rotation(), rng.inBall(200.0));
    const BodyState b0 = moving(Vec3::Zero(), a0.positionInertial.normalized() * 20.0 + rng.inBall(2.0),
                                rng.rotation(), rng.inBall(50.0));
    const double dt = 0.05;
    const auto impact = timeOfImpact(service, 0, 1, a0, b0, dt, Vec3::Zero());
    if (!impact) continue;
    ++hits;
    EXPECT_LE(impact->distance, 1e-3 * 0.02);
    for (int k = 0; k < 200; ++k) {
      const double t = impact->time * k / 200.0;
      BodyState a = a0, b = b0;
      integrateBody(a, service.massProperties(0), Vec3::Zero(), t);
      integrateBody(b, service.massProperties(1), Vec3::Zero(), t);
      ASSERT_GT(bodySeparation(service, 0, 1, a, b).distance, 0.0) << i << " " << k;
    }
  }
  EXPECT_GT(hits, 5);
}

// Meshes: a sphere chain at 300 m/s into the face of a 1 mm thick disc mesh (FCL distance).
// A 1e-3 s step would carry it 0.3 m, through the disc; the check stops it at the face.
TEST(TimeStepSafety, TimeOfImpactWithAMeshDisc) {
  CollisionService service;
  const MeshBody disc = makeMeshBody(testing::prismMesh(0.1, 1e-3, 32));
  const double discMass = 2.0;
  service.addBody(disc.shape, makeMassProperties(discMass, discMass / disc.unitDensity.volume *
                                                               disc.unitDensity.inertiaAboutCentroid));
  service.addBody(makeChainShape(makeSingleSphere(0.01)), testing::solidSphereMass(0.1, 0.01));
  const BodyState discState = moving(Vec3(1, 1, 1), Vec3::Zero());
  const BodyState ball = moving(Vec3(1 - 0.2, 1.02, 1), Vec3(300, 0, 0));
  ASSERT_EQ(tunnellingRisks(service, std::vector<BodyState>{discState, ball}, 1e-3).size(), 1u);
  const auto impact = timeOfImpact(service, 0, 1, discState, ball, 1e-3, Vec3::Zero());
  ASSERT_TRUE(impact);
  // Face at x = 1 - 0.5e-3, ball surface at x = 0.8 + 300 t + 0.01.
  const double exact = (0.2 - 0.5e-3 - 0.01) / 300.0;
  EXPECT_LE(impact->time, exact * (1 + 1e-9));
  EXPECT_GE(impact->time, exact - 1e-3 * 1e-3 / 300.0 - 1e-12);
  // B is the ball: its outward normal towards A (the disc) is +x.
  EXPECT_LE((impact->contact.normalInertial - Vec3(1, 0, 0)).norm(), 1e-6);
}

// End to end with a mesh: the same ball at 300 m/s at the disc's face, dt = 1 ms. Without the
// check it is 0.1 m past the disc after one step and never touches it at a step's end; with it
// the ball rebounds off the face (CR = 1) with momentum and energy conserved.
TEST(TimeStepSafety, BallBouncesOffAThinMeshDiscOnlyWithTheCheck) {
  for (bool continuous : {false, true}) {
    CollisionService service;
    const MeshBody disc = makeMeshBody(testing::prismMesh(0.1, 1e-3, 32));
    service.addBody(disc.shape, makeMassProperties(2.0, 2.0 / disc.unitDensity.volume *
                                                            disc.unitDensity.inertiaAboutCentroid));
    service.addBody(makeChainShape(makeSingleSphere(0.01)), testing::solidSphereMass(0.1, 0.01));
    const std::vector<BodyState> states = {moving(Vec3(1, 1, 1), Vec3::Zero()),
                                           moving(Vec3(1 - 0.2, 1.02, 1), Vec3(300, 0, 0))};
    SimulationSettings settings;
    settings.duration = 3e-3;
    settings.timeStep = 1e-3;
    settings.continuousCollision = continuous;
    SimulationObserver none;
    const SimulationResult r = runSimulation(service, states, settings, none);
    SCOPED_TRACE(continuous);
    if (!continuous) {
      EXPECT_EQ(r.impulses, 0);
      EXPECT_GT(r.finalStates[1].positionInertial.x(), 1.0);  // through the disc
      continue;
    }
    ASSERT_EQ(r.impulses, 1);
    EXPECT_LT(r.finalStates[1].positionInertial.x(), 1.0);
    EXPECT_LT(r.finalStates[1].velocityInertial.x(), 0.0);  // rebounded
    EXPECT_GT(r.finalStates[0].velocityInertial.x(), 0.0);  // the disc was pushed
    EXPECT_LE((r.final.linearMomentum - r.initial.linearMomentum).norm(), 1e-12 * 30.0);
    EXPECT_NEAR(r.final.energy, r.initial.energy, 1e-12 * r.initial.energy);
  }
}

// The scene key and its check.
TEST(TimeStepSafety, SceneKeyContinuousCollision) {
  const std::string body =
      R"("bodies": [{"name": "a", "geometry": {"type": "sphere", "radius": 0.1}, "mass": 1,
          "inertia": [0.004, 0.004, 0.004]}])";
  const auto on = io::parseScene(
      R"({"duration": 1, "time_step": 0.1, "continuous_collision": true, )" + body + "}", "on.json");
  EXPECT_TRUE(on.continuousCollision);
  const auto off = io::parseScene(R"({"duration": 1, "time_step": 0.1, )" + body + "}", "off.json");
  EXPECT_FALSE(off.continuousCollision);
  try {
    io::parseScene(R"({"duration": 1, "time_step": 0.1, "continuous_collision": "yes", )" + body + "}",
                   "bad.json");
    FAIL() << "a string accepted";
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.key(), "continuous_collision");
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace scatter
