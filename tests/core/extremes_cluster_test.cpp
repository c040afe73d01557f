// Numerical extremes, many simultaneous contacts (issue 4 item 4): a jammed cluster of 50
// bodies, every one overlapping its neighbours and driven into the middle. The resolution loop
// (CollisionService::collide) must end, and say truthfully whether it hit its bound:
// sweepLimitReached is set exactly when some contact still approaches afterwards. Momentum
// (1e-13), angular momentum about a fixed point (1e-13) and, for CR = 1, energy (1e-13) hold
// whatever the loop did (stated relative tolerances), and no state is ever non-finite. The
// host loop counts the checks that hit the bound (SimulationResult::sweepLimitHits; the CLI
// warns).
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "core/simulation.h"
#include "tests/core/test_bodies.h"
#include "tests/core/test_chains.h"

namespace scatter {
namespace {

using testing::Random;

struct Cluster {
  CollisionService service;
  std::vector<BodyState> states;
};

// 50 bodies on a 4 x 4 x 4 lattice (the first 50 sites) at 0.19 m spacing: spheres of radius
// 0.1 and short rods, overlapping each neighbour by about 1 cm, jittered, spinning, and moving
// into the centre at 1..3 m/s.
Cluster jammedCluster(Random& rng, double restitution, int maxSweeps, int threads = 1) {
  CollisionSettings settings{restitution, maxSweeps, {}};
  settings.threads = threads;
  settings.minBodiesForThreads = 1;  // the island path, even for 50 bodies
  Cluster c{CollisionService(settings), {}};
  const auto ball = makeChainShape(makeSingleSphere(0.1));
  const auto rod = makeChainShape(testing::rodChain(3, 0.1));
  const Vec3 centre(0.285, 0.285, 0.285);
  for (int i = 0; i < 50; ++i) {
    const bool isRod = i % 5 == 0;
    c.service.addBody(isRod ? rod : ball,
                      isRod ? testing::rodMass(1.5, 0.2, 0.1) : testing::solidSphereMass(1.0, 0.1));
    BodyState s;
    s.positionInertial = 0.19 * Vec3(i % 4, (i / 4) % 4, i / 16) + rng.inBall(0.003);
    s.orientation = rng.rotation();
    s.velocityInertial = (centre - s.positionInertial).normalized() * rng.uniform(1.0, 3.0);
    s.omegaBody = rng.inBall(10.0);
    c.states.push_back(s);
  }
  return c;
}

bool anyApproaching(CollisionService& service, std::vector<BodyState> states) {
  return !service.collide(states).impulses.empty();
}

void expectConserved(const Cluster& c, const std::vector<BodyState>& before, double restitution) {
  for (const BodyState& s : c.states) ASSERT_TRUE(s.velocityInertial.allFinite() && s.omegaBody.allFinite());
  const Vec3 about(0.1, 0.9, -0.4);
  const testing::Totals t0 = testing::totals(c.service, before, about);
  const testing::Totals t1 = testing::totals(c.service, c.states, about);
  EXPECT_LE((t1.momentum - t0.momentum).norm(), 1e-13 * (t0.momentumScale + t1.momentumScale));
  EXPECT_LE((t1.angularMomentum - t0.angularMomentum).norm(), 1e-13 * (t0.angularScale + t1.angularScale));
  if (restitution == 1.0) EXPECT_NEAR(t1.energy, t0.energy, 1e-13 * t0.energy);
  if (restitution == 0.0) EXPECT_LE(t1.energy, t0.energy * (1 + 1e-13));
}

TEST(ExtremesCluster, JammedFiftyBodiesEndAndReportTheBoundTruthfully) {
  for (double cr : {0.0, 0.5, 1.0}) {
    for (int maxSweeps : {1, 3, 1000}) {
      Random rng(50);
      Cluster c = jammedCluster(rng, cr, maxSweeps);
      const std::vector<BodyState> before = c.states;
      const CollisionReport r = c.service.collide(c.states);
      SCOPED_TRACE(::testing::Message() << "CR " << cr << " maxSweeps " << maxSweeps);
      ASSERT_GE(r.contacts.size(), 100u);  // jammed: every body touches several
      EXPECT_LE(r.sweeps, maxSweeps);
      EXPECT_EQ(r.sweepLimitReached, anyApproaching(c.service, c.states));
      if (maxSweeps <= 3) EXPECT_TRUE(r.sweepLimitReached);  // a jam is not undone in 3 sweeps
      if (!r.sweepLimitReached) EXPECT_LT(r.sweeps, maxSweeps + 1);
      expectConserved(c, before, cr);
      std::printf("CR %.1f, bound %4d: %zu contacts, %4d sweeps, %5zu impulses, limit %s\n", cr,
                  maxSweeps, r.contacts.size(), r.sweeps, r.impulses.size(),
                  r.sweepLimitReached ? "reached" : "not reached");
    }
  }
}

// On threads the jam is resolved island by island (one island here, in one group): the bound
// is reached, or not, in the same sweep, with the same impulses and states, as on one thread.
TEST(ExtremesCluster, JammedClusterOnThreadsEndsAsOnOneThread) {
  for (int maxSweeps : {1, 3, 1000}) {
    SCOPED_TRACE(maxSweeps);
    Random rngOne(52), rngMany(52);
    Cluster one = jammedCluster(rngOne, 0.5, maxSweeps, 1);
    Cluster many = jammedCluster(rngMany, 0.5, maxSweeps, 3);
    const CollisionReport r1 = one.service.collide(one.states);
    const CollisionReport r3 = many.service.collide(many.states);
    EXPECT_EQ(r3.sweeps, r1.sweeps);
    EXPECT_EQ(r3.sweepLimitReached, r1.sweepLimitReached);
    if (maxSweeps <= 3) EXPECT_TRUE(r3.sweepLimitReached);
    ASSERT_EQ(r3.impulses.size(), r1.impulses.size());
    for (std::size_t k = 0; k < r1.impulses.size(); ++k) {
      EXPECT_EQ(r3.impulses[k].contactIndex, r1.impulses[k].contactIndex);
      EXPECT_EQ(r3.impulses[k].impulse, r1.impulses[k].impulse);
    }
    for (std::size_t i = 0; i < one.states.size(); ++i) {
      EXPECT_EQ(many.states[i].velocityInertial, one.states[i].velocityInertial) << i;
      EXPECT_EQ(many.states[i].omegaBody, one.states[i].omegaBody) << i;
    }
  }
}

// The host loop over a few steps of the jam: every check that hits the bound is counted.
TEST(ExtremesCluster, HostLoopCountsTheChecksThatHitTheBound) {
  Random rng(51);
  Cluster tight = jammedCluster(rng, 0.0, 2);
  SimulationSettings settings;
  settings.duration = 5e-4;
  settings.timeStep = 1e-4;
  SimulationObserver none;
  const SimulationResult r = runSimulation(tight.service, tight.states, settings, none);
  EXPECT_GE(r.sweepLimitHits, 1);
  EXPECT_LE(r.sweepLimitHits, r.steps + 1);
  for (const BodyState& s : r.finalStates) EXPECT_TRUE(s.velocityInertial.allFinite());
}

}  // namespace
}  // namespace scatter
