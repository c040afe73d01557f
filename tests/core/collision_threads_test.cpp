// Issue 5: the collision service's results are the same bits for 1, 2 and more threads
// (contacts, their order, every impulse and every state after resolution), on scenes large
// enough to span many broadphase chunks, with a large body, non-centred chains and far-flung
// clusters (the hash-table grid); the impulse sweeps, which skip contacts whose bodies did
// not change, match the plain loop that evaluates every contact in every sweep; the thread
// pool runs each task once and rethrows the lowest task's exception; identical bodies share
// one interned (shape, mass) entry.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/broadphase.h"
#include "core/collision_service.h"
#include "core/impulse.h"
#include "core/thread_pool.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;

bool sameBits(const void* a, const void* b, std::size_t bytes) {
  return std::memcmp(a, b, bytes) == 0;
}
bool sameState(const BodyState& x, const BodyState& y) {
  return sameBits(x.positionInertial.data(), y.positionInertial.data(), 3 * sizeof(double)) &&
         sameBits(x.orientation.coeffs().data(), y.orientation.coeffs().data(), 4 * sizeof(double)) &&
         sameBits(x.velocityInertial.data(), y.velocityInertial.data(), 3 * sizeof(double)) &&
         sameBits(x.omegaBody.data(), y.omegaBody.data(), 3 * sizeof(double));
}
bool sameContact(const Contact& a, const Contact& b) {
  return a.bodyA == b.bodyA && a.bodyB == b.bodyB &&
         a.touchingElementPairs == b.touchingElementPairs &&
         sameBits(a.pointInertial.data(), b.pointInertial.data(), 3 * sizeof(double)) &&
         sameBits(a.normalInertial.data(), b.normalInertial.data(), 3 * sizeof(double)) &&
         sameBits(&a.depth, &b.depth, sizeof(double)) &&
         sameBits(a.armA.data(), b.armA.data(), 3 * sizeof(double)) &&
         sameBits(a.armB.data(), b.armB.data(), 3 * sizeof(double));
}

struct Scene {
  std::vector<std::shared_ptr<const Shape>> shapes;
  std::vector<MassProperties> masses;
  std::vector<BodyState> states;
};

// n bodies of four kinds (centred spheres, rods, rods whose chain sits off the c.g., one body
// 30x larger than the rest), a handful of distinct masses, uniform in a cube sized for a few
// contacts per ten bodies, or in `clusters` clusters 10^4 m apart (a sparse scene: the hash
// table of occupied cells).
Scene mixedScene(std::uint32_t seed, int n, int clusters) {
  Random rng(seed);
  std::vector<ChainSphere> rodSpheres;
  for (int k = -3; k <= 3; ++k) rodSpheres.push_back({0.04 * k, 0.04});
  const auto ball = makeChainShape(makeSingleSphere(0.1));
  const auto rod = makeChainShape(makeSphereChain(rodSpheres));
  const auto offRod = makeChainShape(makeSphereChain(rodSpheres), Mat3::Identity(), Vec3(0.05, 0.02, 0));
  const auto big = makeChainShape(makeSingleSphere(3.0));
  std::vector<MassProperties> masses;
  for (int k = 0; k < 5; ++k) masses.push_back(testing::randomMass(rng));
  Scene s;
  const double half = 0.5 * 0.33 * std::cbrt(static_cast<double>(n) / std::max(clusters, 1));
  for (int i = 0; i < n; ++i) {
    s.shapes.push_back(i == n / 2 ? big : (i % 3 == 0 ? ball : (i % 3 == 1 ? rod : offRod)));
    s.masses.push_back(masses[static_cast<std::size_t>(rng.integer(0, 4))]);
    BodyState st = testing::randomState(rng, half);
    if (clusters > 1) st.positionInertial += Vec3(1e4 * (i % clusters), -2e4 * (i % clusters), 0);
    s.states.push_back(st);
  }
  return s;
}

CollisionService serviceFor(const Scene& s, int threads, int maxSweeps = 1000) {
  CollisionSettings settings;
  settings.restitution = 0.8;
  settings.threads = threads;
  settings.maxSweeps = maxSweeps;
  settings.minBodiesForThreads = 0;  // threads even for these small scenes
  CollisionService service(settings);
  for (std::size_t i = 0; i < s.states.size(); ++i) service.addBody(s.shapes[i], s.masses[i]);
  return service;
}

void expectSameContacts(const std::vector<Contact>& a, const std::vector<Contact>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    ASSERT_TRUE(sameContact(a[k], b[k])) << "contact " << k;
}

// Every field of two reports, bit for bit.
void expectSameReport(const CollisionReport& r, const CollisionReport& fresh) {
  expectSameContacts(r.contacts, fresh.contacts);
  ASSERT_EQ(r.impulses.size(), fresh.impulses.size());
  for (std::size_t k = 0; k < r.impulses.size(); ++k) {
    const AppliedImpulse &a = r.impulses[k], &b = fresh.impulses[k];
    ASSERT_TRUE(a.contactIndex == b.contactIndex && a.bodyA == b.bodyA && a.bodyB == b.bodyB &&
                a.sweep == b.sweep && sameBits(&a.impulse, &b.impulse, sizeof(double)) &&
                sameBits(&a.approachSpeed, &b.approachSpeed, sizeof(double)))
        << "impulse " << k;
  }
  EXPECT_EQ(r.sweeps, fresh.sweeps);
  EXPECT_EQ(r.sweepLimitReached, fresh.sweepLimitReached);
  for (auto [x, y] : {std::pair{r.counters.broadphase, fresh.counters.broadphase},
                      std::pair{r.counters.relativeDistance, fresh.counters.relativeDistance},
                      std::pair{r.counters.orientation, fresh.counters.orientation},
                      std::pair{r.counters.element, fresh.counters.element}}) {
    EXPECT_EQ(x.pairsIn, y.pairsIn);
    EXPECT_EQ(x.pairsPassed, y.pairsPassed);
  }
}

void expectSameForAllThreadCounts(const Scene& scene) {
  std::vector<BodyState> reference = scene.states;
  CollisionService one = serviceFor(scene, 1);
  const CollisionReport r1 = one.collide(reference);
  ASSERT_GT(r1.contacts.size(), 50u);
  ASSERT_GT(r1.impulses.size(), 50u);
  for (int threads : {2, 3, 8}) {
    SCOPED_TRACE(threads);
    CollisionService many = serviceFor(scene, threads);
    for (int step = 0; step < 2; ++step) {  // a second step reuses the scratch and the pool
      std::vector<BodyState> states = scene.states;
      expectSameReport(many.collide(states), r1);
      for (std::size_t i = 0; i < states.size(); ++i)
        ASSERT_TRUE(sameState(states[i], reference[i])) << "body " << i;
    }
  }
}

TEST(CollisionThreads, SameBitsForOneTwoAndManyThreads) {
  // 6000 bodies: 6 chunks of the grid, a large body (tested against all), ~1 contact per body.
  expectSameForAllThreadCounts(mixedScene(5101, 6000, 1));
}

TEST(CollisionThreads, SameBitsOnASparseSceneOfFarClusters) {
  const Scene scene = mixedScene(5102, 3000, 4);
  std::vector<Vec3> centres;
  std::vector<double> radii;
  for (std::size_t i = 0; i < scene.states.size(); ++i) {
    centres.push_back(scene.states[i].positionInertial +
                      rotationBodyToInertial(scene.states[i]) * scene.shapes[i]->boundingSphere.centerBody);
    radii.push_back(scene.shapes[i]->boundingSphere.radius);
  }
  BroadphaseStats stats;
  GridBroadphase().pairs(centres, radii, &stats);
  ASSERT_FALSE(stats.dense);  // the case this test is for: the hash table
  expectSameForAllThreadCounts(scene);
}

// The contacts come out in (bodyA, bodyB) order, each pair once, as the resolution needs.
TEST(CollisionThreads, ContactsInBodyOrder) {
  const Scene scene = mixedScene(5103, 4000, 1);
  const std::vector<Contact> contacts = serviceFor(scene, 4).findContacts(scene.states);  // 4 threads
  ASSERT_GT(contacts.size(), 100u);
  for (std::size_t k = 1; k < contacts.size(); ++k)
    ASSERT_LT(std::pair(contacts[k - 1].bodyA, contacts[k - 1].bodyB),
              std::pair(contacts[k].bodyA, contacts[k].bodyB));
}

// The plain loop of model.md section 3, which evaluates every contact in every sweep in
// (bodyA, bodyB) order, on the contacts the service found, against the service's resolution:
// the same impulses in the same order and the same bits in every state.
void expectThePlainSweeps(CollisionService& service, std::vector<BodyState> states,
                          int minSweeps, double minIsolatedShare) {
  std::vector<BodyState> plain = states;
  const CollisionReport report = service.collide(states);
  ASSERT_GE(report.sweeps, minSweeps);
  std::vector<int> degree(states.size(), 0);
  for (const Contact& c : report.contacts) {
    ++degree[c.bodyA];
    ++degree[c.bodyB];
  }
  int isolated = 0;
  for (const Contact& c : report.contacts) isolated += degree[c.bodyA] == 1 && degree[c.bodyB] == 1;
  ASSERT_GE(isolated, minIsolatedShare * static_cast<double>(report.contacts.size()));
  ASSERT_LT(isolated, static_cast<int>(report.contacts.size()));  // some clustered ones too
  std::vector<AppliedImpulse> applied;
  std::vector<ContactLever> levers;  // the attitudes do not change in the loop
  for (const Contact& c : report.contacts) levers.push_back(service.contactLeverOf(c, plain));
  int sweeps = 0;
  for (int sweep = 0; sweep < service.settings().maxSweeps; ++sweep) {
    bool any = false;
    for (std::size_t k = 0; k < report.contacts.size(); ++k) {
      const Contact& c = report.contacts[k];
      const ContactImpulse r = resolveContactWithLever(plain[c.bodyA], plain[c.bodyB], levers[k],
                                                       c.normalInertial,
                                                       service.settings().restitution);
      if (!r.applied) continue;
      any = true;
      applied.push_back({static_cast<int>(k), c.bodyA, c.bodyB, r.approachSpeed, r.impulse, sweep});
    }
    sweeps = sweep + 1;
    if (!any) break;
  }
  EXPECT_EQ(report.sweeps, sweeps);
  ASSERT_EQ(report.impulses.size(), applied.size());
  for (std::size_t k = 0; k < applied.size(); ++k) {
    EXPECT_EQ(report.impulses[k].contactIndex, applied[k].contactIndex) << k;
    EXPECT_EQ(report.impulses[k].sweep, applied[k].sweep) << k;
    EXPECT_TRUE(sameBits(&report.impulses[k].impulse, &applied[k].impulse, sizeof(double)));
    EXPECT_TRUE(sameBits(&report.impulses[k].approachSpeed, &applied[k].approachSpeed, sizeof(double)));
  }
  for (std::size_t i = 0; i < states.size(); ++i) ASSERT_TRUE(sameState(states[i], plain[i])) << i;
}

// The sweeps skip a contact whose bodies got no impulse since it was last evaluated, and the
// isolated contacts (their bodies' only ones) are resolved apart, on the threads. A crowded
// cluster needs many sweeps; a sparse scene is mostly isolated pairs with a few clusters.
TEST(CollisionThreads, SkippingUnchangedContactsMatchesThePlainSweeps) {
  Random rng(5104);
  const auto ball = makeChainShape(makeSingleSphere(0.1));
  CollisionService service;
  std::vector<BodyState> states;
  for (int i = 0; i < 400; ++i) {
    service.addBody(ball, testing::solidSphereMass(rng.uniform(0.5, 2.0), 0.1));
    BodyState st;
    st.positionInertial = rng.inBox(0.6);
    st.velocityInertial = rng.inBall(3.0);
    states.push_back(st);
  }
  expectThePlainSweeps(service, states, 4, 0.0);
}

TEST(CollisionThreads, IsolatedContactsOnThreadsMatchThePlainSweeps) {
  for (int threads : {1, 3}) {
    const Scene scene = mixedScene(5105, 5000, 1);
    CollisionSettings settings;
    settings.threads = threads;
    settings.minBodiesForThreads = 1;
    settings.restitution = 0.4;
    CollisionService service(settings);
    for (std::size_t i = 0; i < scene.states.size(); ++i) service.addBody(scene.shapes[i], scene.masses[i]);
    expectThePlainSweeps(service, scene.states, 2, 0.05);
  }
}

// A row of touching equal spheres struck from its last body (the highest id): with CR = 1 each
// sweep passes the blow one contact on, in (bodyA, bodyB) order, so the row takes a sweep a
// contact, past the sweeps whose impulses are put in order by rank (64; later ones by counting),
// on one thread and on three: the plain sweeps' impulses, in their order.
TEST(CollisionThreads, ARowStruckFromItsLastBodyMatchesThePlainSweeps) {
  const auto ball = makeChainShape(makeSingleSphere(0.1));
  const int n = 100;
  for (int threads : {1, 3}) {
    SCOPED_TRACE(threads);
    CollisionSettings settings;
    settings.threads = threads;
    settings.minBodiesForThreads = 1;
    CollisionService service(settings);
    std::vector<BodyState> states(n);
    for (int i = 0; i < n; ++i) {
      service.addBody(ball, testing::solidSphereMass(1.0, 0.1));
      states[i].positionInertial = Vec3(0.199 * i, 0.0, 0.0);
    }
    states[n - 1].velocityInertial = Vec3(-1.0, 0.0, 0.0);
    expectThePlainSweeps(service, states, n - 1, 0.0);
  }
}

// Enough clustered contacts that one thread too resolves them island by island
// (kIslandSweepsAbove), in one group, and three threads in 24: to the end or to a bound of 2
// sweeps, the same impulses, in the same order, as the plain sweeps.
TEST(CollisionThreads, IslandByIslandMatchesThePlainSweeps) {
  Random rng(5106);
  const auto ball = makeChainShape(makeSingleSphere(0.1));
  std::vector<MassProperties> masses;
  std::vector<BodyState> states;
  const int n = 16000;
  const double half = 0.5 * std::cbrt(n / 90.0);  // about 3 touching neighbours a body
  for (int i = 0; i < n; ++i) {
    masses.push_back(testing::solidSphereMass(rng.uniform(0.5, 2.0), 0.1));
    BodyState st;
    st.positionInertial = rng.inBox(half);
    st.velocityInertial = rng.inBall(3.0);
    states.push_back(st);
  }
  const auto islandService = [&](int threads, int maxSweeps) {
    CollisionSettings settings;
    settings.threads = threads;
    settings.minBodiesForThreads = 1;
    settings.maxSweeps = maxSweeps;
    CollisionService service(settings);
    for (const MassProperties& m : masses) service.addBody(ball, m);
    return service;
  };
  const std::vector<Contact> contacts = islandService(1, 1000).findContacts(states);
  std::vector<int> degree(states.size(), 0);
  for (const Contact& c : contacts) {
    ++degree[c.bodyA];
    ++degree[c.bodyB];
  }
  std::size_t clustered = 0;
  for (const Contact& c : contacts) clustered += degree[c.bodyA] > 1 || degree[c.bodyB] > 1;
  ASSERT_GT(clustered, kIslandSweepsAbove);
  for (int threads : {1, 3})
    for (int maxSweeps : {2, 1000}) {
      SCOPED_TRACE(::testing::Message() << threads << " threads, bound " << maxSweeps);
      CollisionService service = islandService(threads, maxSweeps);
      expectThePlainSweeps(service, states, std::min(4, maxSweeps), 0.0);
      std::vector<BodyState> again = states;  // the loop needs 4 or more sweeps: 2 leave some
      EXPECT_EQ(service.collide(again).sweepLimitReached, maxSweeps == 2);
    }
}

// A crowd at one centre (CoincidentBodiesError, core/broadphase.h) is refused by collide()
// and findContacts() on one thread or two with the same error, before a state is touched, and
// on every call (no list is kept from the refused build); a report or contact list that held a
// step is left empty; once the crowd is spread out, the same service gives a fresh service's
// report, bit for bit.
TEST(CollisionThreads, ACrowdAtOneCentreIsRefusedUntouched) {
  const Scene spread = mixedScene(5107, 3000, 1);
  Scene crowded = spread;
  for (int k = 0; k < kMaxCoincidentBodies; ++k)  // centred spheres (i % 3 == 0)
    crowded.states[30 + 3 * k].positionInertial = Vec3(0.1, 0.2, 0.3);
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    CollisionService service = serviceFor(crowded, threads);
    // A report and a contact list that hold a step of the spread scene: emptied by the error.
    CollisionReport report;
    std::vector<BodyState> before = spread.states;
    service.collide(before, report);
    ASSERT_FALSE(report.contacts.empty());
    ASSERT_FALSE(report.impulses.empty());
    std::vector<Contact> contacts = report.contacts;
    for (int call = 0; call < 2; ++call) {
      std::vector<BodyState> states = crowded.states;
      try {
        service.collide(states, report);
        ADD_FAILURE() << "the crowd was not refused";
      } catch (const CoincidentBodiesError& e) {
        EXPECT_EQ(e.count, kMaxCoincidentBodies);
        EXPECT_EQ(e.firstBody, 30);
        EXPECT_EQ(e.secondBody, 33);
        EXPECT_EQ(e.center, Vec3(0.1, 0.2, 0.3));
      }
      EXPECT_TRUE(report.contacts.empty());
      EXPECT_TRUE(report.impulses.empty());
      for (std::size_t i = 0; i < states.size(); ++i)
        ASSERT_TRUE(sameState(states[i], crowded.states[i])) << "body " << i;
      EXPECT_THROW(service.findContacts(states), CoincidentBodiesError);
      EXPECT_THROW(service.findContacts(states, contacts), CoincidentBodiesError);
      EXPECT_TRUE(contacts.empty());
      EXPECT_THROW(service.collide(states, report), CrowdRefusedError);  // the common base
    }
    std::vector<BodyState> a = spread.states, b = spread.states;
    CollisionService fresh = serviceFor(spread, threads);
    const CollisionReport expected = fresh.collide(b);
    ASSERT_GT(expected.contacts.size(), 50u);
    expectSameReport(service.collide(a), expected);
  }
}

// A crowd of bodies inside one another, at distinct centres (no CoincidentBodiesError) and
// too few to crowd the grid: 300 spheres within a micrometre make 44,850 contacts. Past the
// bound (here max(1,000, 0.1 a body)) the step is refused with TooManyContactsError on one
// thread or two, and the report is left empty, and every state as it was: bodies 0 and 3, two
// balls far from the rest, touching and approaching, are an isolated contact in the first chunk,
// which pass 2 would resolve before it reached the crowd. Under the default bound (32 a body,
// at least 2^20) the same step runs, finds every pair and resolves that one.
TEST(CollisionThreads, MoreContactsThanAnyPackingAreRefused) {
  Scene scene = mixedScene(5108, 3000, 1);
  Random rng(5109);
  for (int k = 0; k < 300; ++k)  // centred spheres (i % 3 == 0)
    scene.states[30 + 3 * k].positionInertial = Vec3(0.1, 0.2, 0.3) + rng.inBox(5e-7);
  scene.states[0].positionInertial = Vec3(20.0, 0.0, 0.0);
  scene.states[0].velocityInertial = Vec3(1.0, 0.0, 0.0);
  scene.states[3].positionInertial = Vec3(20.19, 0.0, 0.0);
  scene.states[3].velocityInertial = Vec3(-1.0, 0.0, 0.0);
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    CollisionService strict = serviceFor(scene, threads);
    CollisionSettings settings = strict.settings();
    settings.contactsRefusedAtLeast = 1000;
    settings.contactsPerBodyRefused = 0.1;
    strict = CollisionService(settings);
    for (std::size_t i = 0; i < scene.states.size(); ++i)
      strict.addBody(scene.shapes[i], scene.masses[i]);
    std::vector<BodyState> states = scene.states;
    CollisionReport report;
    try {
      strict.collide(states, report);
      ADD_FAILURE() << "not refused";
    } catch (const TooManyContactsError& e) {
      EXPECT_EQ(e.bodies, 3000);
      EXPECT_EQ(e.bound, 1000.0);
      EXPECT_GT(e.contactsFound, 1000);
      EXPECT_LT(e.contactsFound, 44850);  // the pair tests stopped
    }
    EXPECT_TRUE(report.contacts.empty());
    EXPECT_TRUE(report.impulses.empty());
    for (std::size_t i = 0; i < states.size(); ++i)
      ASSERT_TRUE(sameState(states[i], scene.states[i])) << "body " << i;
    EXPECT_THROW(strict.collide(states, report), CrowdRefusedError);  // the common base
    CollisionService plain = serviceFor(scene, threads);
    states = scene.states;
    const CollisionReport all = plain.collide(states);
    EXPECT_GE(all.contacts.size(), 44850u);
    ASSERT_FALSE(all.impulses.empty());
    EXPECT_EQ(all.impulses[0].bodyA, 0);
    EXPECT_EQ(all.impulses[0].bodyB, 3);
  }
  CollisionSettings bad;
  bad.contactsPerBodyRefused = 0.0;
  EXPECT_THROW(CollisionService{bad}, std::invalid_argument);
  bad.contactsPerBodyRefused = 32.0;
  bad.contactsRefusedAtLeast = std::nan("");
  EXPECT_THROW(CollisionService{bad}, std::invalid_argument);
}

// A bound between the contacts and the near pairs: the step may not be refused, so its isolated
// contacts wait for the sweeps, each an island of its own; the report is the one of the default
// bound, bit for bit, on one thread or three.
TEST(CollisionThreads, IsolatedContactsDeferredUnderABoundGiveTheSameBits) {
  const Scene scene = mixedScene(5110, 3000, 1);
  for (int threads : {1, 3}) {
    SCOPED_TRACE(threads);
    CollisionService plain = serviceFor(scene, threads);
    std::vector<BodyState> expectedStates = scene.states;
    const CollisionReport expected = plain.collide(expectedStates);
    const std::uint64_t nearPairs = expected.counters.relativeDistance.pairsPassed;
    const std::size_t contacts = expected.contacts.size();
    ASSERT_GT(nearPairs, contacts + 100);
    // Impulses on contacts whose bodies touch nothing else: most are isolated contacts (their
    // bodies in no other near pair), which the default bound resolves in pass 2.
    std::vector<int> contactsOf(scene.states.size(), 0);
    for (const Contact& c : expected.contacts) ++contactsOf[c.bodyA], ++contactsOf[c.bodyB];
    std::size_t loneImpulses = 0;
    for (const AppliedImpulse& a : expected.impulses)
      loneImpulses += contactsOf[a.bodyA] == 1 && contactsOf[a.bodyB] == 1;
    ASSERT_GT(loneImpulses, 10u);
    CollisionSettings settings = plain.settings();
    settings.contactsRefusedAtLeast = 0.5 * static_cast<double>(contacts + nearPairs);
    settings.contactsPerBodyRefused = 1e-9;
    CollisionService bounded(settings);
    for (std::size_t i = 0; i < scene.states.size(); ++i)
      bounded.addBody(scene.shapes[i], scene.masses[i]);
    std::vector<BodyState> states = scene.states;
    expectSameReport(bounded.collide(states), expected);
    for (std::size_t i = 0; i < states.size(); ++i)
      ASSERT_TRUE(sameState(states[i], expectedStates[i])) << "body " << i;
  }
}

TEST(ThreadPool, RunsEveryTaskOnceAndRethrowsTheLowestFailure) {
  ThreadPool pool(4);
  EXPECT_EQ(pool.threadCount(), 4);
  std::vector<std::atomic<int>> runs(1000);
  pool.parallelFor(1000, [&](int k) { ++runs[k]; });
  for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
  for (int repeat = 0; repeat < 20; ++repeat) {
    try {
      pool.parallelFor(64, [](int k) {
        if (k % 10 == 7) throw std::runtime_error(std::to_string(k));
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "7");
    }
  }
  pool.parallelFor(0, [](int) { FAIL(); });
  // Each thread owns a block of the tasks and then takes what is left of the others': every
  // count (fewer tasks than threads, blocks of uneven sizes) runs each task once, also when
  // one block's tasks are slow and the other threads take them over.
  for (int count = 1; count <= 9; ++count) {
    for (bool slowFirstBlock : {false, true}) {
      std::vector<std::atomic<int>> once(static_cast<std::size_t>(count));
      pool.parallelFor(count, [&](int k) {
        if (slowFirstBlock && k < (count + 3) / 4)
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
        ++once[static_cast<std::size_t>(k)];
      });
      for (int k = 0; k < count; ++k)
        EXPECT_EQ(once[static_cast<std::size_t>(k)].load(), 1) << count << " tasks, task " << k;
    }
  }
}

// parallelForWithThread names the thread that runs each task: each thread's scratch is then
// written by that thread alone (the service's per-thread near-pair counts), so two tasks that
// ran at the same time never share an index, and the caller, which takes part, is 0.
TEST(ThreadPool, NamesTheThreadThatRunsEachTask) {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    constexpr int kTasks = 200;
    std::vector<int> ranOn(kTasks, -1);
    std::vector<std::atomic<int>> busy(static_cast<std::size_t>(threads));
    std::atomic<bool> shared{false};
    const std::thread::id caller = std::this_thread::get_id();
    std::atomic<bool> callerNotZero{false};
    pool.parallelForWithThread(kTasks, [&](int k, int thread) {
      ASSERT_GE(thread, 0);
      ASSERT_LT(thread, threads);
      if (busy[static_cast<std::size_t>(thread)].fetch_add(1) != 0) shared = true;
      if ((std::this_thread::get_id() == caller) != (thread == 0)) callerNotZero = true;
      std::this_thread::sleep_for(std::chrono::microseconds(50));
      ranOn[static_cast<std::size_t>(k)] = thread;
      busy[static_cast<std::size_t>(thread)].fetch_sub(1);
    });
    EXPECT_FALSE(shared) << threads << " threads: two running tasks had the same index";
    EXPECT_FALSE(callerNotZero) << threads << " threads";
    for (int k = 0; k < kTasks; ++k) EXPECT_GE(ranOn[static_cast<std::size_t>(k)], 0) << k;
  }
}

// parallelForBodies hands a host every body once, in blocks that split [0, N) in order, on the
// pool when the service would step on it and on the caller otherwise; a host that writes its
// states there gets the step it would get writing them itself.
TEST(CollisionThreads, ParallelForBodiesCoversEveryBodyOnce) {
  const auto ball = makeChainShape(makeSingleSphere(0.1));
  const MassProperties mass = testing::solidSphereMass(1.0, 0.1);
  for (int threads : {1, 2, 3}) {
    for (int n : {0, 5, 20000, 30001}) {
      CollisionSettings settings;
      settings.threads = threads;
      CollisionService service(settings);
      service.reserveBodies(n);
      for (int i = 0; i < n; ++i) service.addBody(ball, mass);
      std::vector<std::atomic<int>> visits(static_cast<std::size_t>(n));
      std::atomic<bool> badRange{false}, offCaller{false};
      const std::thread::id caller = std::this_thread::get_id();
      service.parallelForBodies([&](int begin, int end) {
        if (begin < 0 || end > n || begin >= end) badRange = true;
        if (std::this_thread::get_id() != caller) offCaller = true;
        for (int i = begin; i < end; ++i) ++visits[static_cast<std::size_t>(i)];
      });
      EXPECT_FALSE(badRange) << threads << " threads, " << n << " bodies";
      for (int i = 0; i < n; ++i)
        ASSERT_EQ(visits[static_cast<std::size_t>(i)].load(), 1) << "body " << i << " of " << n;
      // Below minBodiesForThreads (20,000) or on one thread, the caller runs every block.
      if (threads == 1 || n < settings.minBodiesForThreads) EXPECT_FALSE(offCaller) << n;
    }
  }
  // The step after a host wrote its states through it: the same bits as after writing them on
  // the calling thread.
  testing::Random rng(5);
  const int n = 24000;
  std::vector<BodyState> poses(n);
  for (BodyState& b : poses) {
    b.positionInertial = Vec3(rng.uniform(0, 6), rng.uniform(0, 6), rng.uniform(0, 6));
    b.velocityInertial = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  CollisionSettings two;
  two.threads = 2;
  CollisionService a(two), b(two);
  for (int i = 0; i < n; ++i) {
    a.addBody(ball, mass);
    b.addBody(ball, mass);
  }
  std::vector<BodyState> statesA = poses, statesB(n);
  b.parallelForBodies([&](int begin, int end) {
    std::copy(poses.begin() + begin, poses.begin() + end, statesB.begin() + begin);
  });
  const CollisionReport reportA = a.collide(statesA), reportB = b.collide(statesB);
  ASSERT_GT(reportA.impulses.size(), 100u);
  ASSERT_EQ(reportA.impulses.size(), reportB.impulses.size());
  EXPECT_EQ(std::memcmp(statesA.data(), statesB.data(), sizeof(BodyState) * statesA.size()), 0);
}

TEST(CollisionThreads, BadThreadCountIsRejected) {
  CollisionSettings settings;
  settings.threads = -1;
  EXPECT_THROW(CollisionService{settings}, std::invalid_argument);
  CollisionService service;
  EXPECT_THROW(service.setThreads(-2), std::invalid_argument);
  EXPECT_NO_THROW(service.setThreads(0));  // all cores
  EXPECT_GE(resolvedThreadCount(0), 1);
  CollisionSettings spin;
  spin.workerSpinMicroseconds = -1;
  EXPECT_THROW(CollisionService{spin}, std::invalid_argument);
}

// Workers that sleep at once (no polling) and workers that poll give the same bits.
TEST(CollisionThreads, SameBitsWithAndWithoutPolling) {
  const Scene scene = mixedScene(5106, 3000, 1);
  std::vector<std::vector<BodyState>> results;
  for (int spinMicroseconds : {0, 2000}) {
    CollisionSettings settings;
    settings.threads = 2;
    settings.minBodiesForThreads = 1;
    settings.workerSpinMicroseconds = spinMicroseconds;
    CollisionService service(settings);
    for (std::size_t i = 0; i < scene.states.size(); ++i) service.addBody(scene.shapes[i], scene.masses[i]);
    std::vector<BodyState> states = scene.states;
    for (int step = 0; step < 3; ++step) service.collide(states);
    results.push_back(states);
  }
  for (std::size_t i = 0; i < scene.states.size(); ++i)
    ASSERT_TRUE(sameState(results[0][i], results[1][i])) << i;
}

// A report (and a contact list) handed back step after step holds only its last step: the
// same bits as a fresh one, through a step with many contacts, one with none (the bodies 100x
// further apart), one that ends at the sweep bound and one that does not, on one thread (the
// contacts written in place) and on three (joined from the chunks).
TEST(CollisionThreads, AReusedReportHoldsOnlyItsOwnStep) {
  const Scene scene = mixedScene(5107, 3000, 1);
  std::vector<BodyState> apart = scene.states;
  for (BodyState& b : apart) b.positionInertial *= 100.0;
  for (int threads : {1, 3}) {
    SCOPED_TRACE(threads);
    CollisionService reusing = serviceFor(scene, threads), fresh = serviceFor(scene, threads);
    CollisionService reusingBounded = serviceFor(scene, threads, 1);
    CollisionService freshBounded = serviceFor(scene, threads, 1);
    CollisionReport report;
    std::vector<Contact> contacts;
    for (int step = 0; step < 6; ++step) {
      SCOPED_TRACE(step);
      const std::vector<BodyState>& poses = step % 3 == 1 ? apart : scene.states;
      const bool bounded = step == 2;  // one sweep: some contact still approaches
      std::vector<BodyState> a = poses, b = poses;
      (bounded ? reusingBounded : reusing).collide(a, report);
      const CollisionReport expected = (bounded ? freshBounded : fresh).collide(b);
      EXPECT_EQ(expected.sweepLimitReached, bounded);
      if (step % 3 == 1) EXPECT_TRUE(expected.contacts.empty());
      else EXPECT_GT(expected.impulses.size(), 50u);
      expectSameReport(report, expected);
      for (std::size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(sameState(a[i], b[i])) << i;
      reusing.findContacts(poses, contacts);
      expectSameContacts(contacts, fresh.findContacts(poses));
    }
  }
}

// 3000 bodies of 2 shapes and 3 masses hold 6 interned entries and a 4-byte index each; every
// body reads back its own shape and mass properties.
TEST(CollisionThreads, IdenticalBodiesShareOneEntry) {
  Random rng(5105);
  const auto a = makeChainShape(makeSingleSphere(0.1));
  const auto b = makeChainShape(makeSingleSphere(0.2));
  const MassProperties m[3] = {testing::randomMass(rng), testing::randomMass(rng),
                               testing::randomMass(rng)};
  CollisionService service;
  service.reserveBodies(3000);
  for (int i = 0; i < 3000; ++i) service.addBody(i % 2 ? a : b, m[i % 3]);
  EXPECT_EQ(service.bodyTypeCount(), 6);
  EXPECT_EQ(service.memory().bodyRecords, 3000 * sizeof(std::uint32_t));
  for (int i = 0; i < 3000; ++i) {
    EXPECT_EQ(&service.shape(i), (i % 2 ? a : b).get());
    EXPECT_TRUE(sameBits(&service.massProperties(i), &m[i % 3], sizeof(MassProperties)));
  }
  // A copy has the same bodies and works on its own.
  CollisionService copy = service;
  EXPECT_EQ(copy.bodyCount(), 3000);
  EXPECT_EQ(&copy.shape(7), a.get());
}

}  // namespace
}  // namespace scatter
