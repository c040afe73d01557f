// The collision service (model.md sections 1-3): the resolution loop on Newton's cradle, the
// sweep bound, the stage counters of the decision hierarchy, switches that never change the
// contacts, determinism bit for bit, and bodies far from the origin.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "core/collision_service.h"
#include "core/host_integrator.h"
#include "core/placement.h"
#include "geometry/chain_contact.h"
#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"
#include "geometry/revolution_profile.h"
#include "tests/core/test_bodies.h"
#include "tests/core/test_prism_mesh.h"

namespace scatter {
namespace {

using testing::Random;

std::shared_ptr<const Shape> sphereShape(double r) { return makeChainShape(makeSingleSphere(r)); }

// Nine spheres of radius 0.1 at spacing 0.1 along x: a rod 1 m long, 0.2 m thick.
std::shared_ptr<const Shape> rodShape() {
  std::vector<ChainSphere> s;
  for (int k = -4; k <= 4; ++k) s.push_back({0.1 * k, 0.1});
  return makeChainShape(makeSphereChain(s));
}

BodyState at(const Vec3& position, const Vec3& velocity = Vec3::Zero(), const Quat& q = Quat::Identity()) {
  BodyState s;
  s.positionInertial = position;
  s.velocityInertial = velocity;
  s.orientation = q;
  return s;
}

bool sameBits(const double* a, const double* b, int n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }
bool sameBits(const BodyState& x, const BodyState& y) {
  return sameBits(x.positionInertial.data(), y.positionInertial.data(), 3) &&
         sameBits(x.orientation.coeffs().data(), y.orientation.coeffs().data(), 4) &&
         sameBits(x.velocityInertial.data(), y.velocityInertial.data(), 3) &&
         sameBits(x.omegaBody.data(), y.omegaBody.data(), 3);
}
bool sameContacts(const std::vector<Contact>& a, const std::vector<Contact>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].bodyA != b[i].bodyA || a[i].bodyB != b[i].bodyB ||
        a[i].touchingElementPairs != b[i].touchingElementPairs ||
        !sameBits(a[i].pointInertial.data(), b[i].pointInertial.data(), 3) ||
        !sameBits(a[i].normalInertial.data(), b[i].normalInertial.data(), 3) ||
        !sameBits(&a[i].depth, &b[i].depth, 1))
      return false;
  }
  return true;
}

// Newton's cradle: five equal spheres in a row, touching exactly (radius 0.5 at x = 0, 1, ..
// 4), CR = 1. Contacts are resolved in order (0,1), (1,2), ...
struct Cradle {
  OwningCollisionService service;
  explicit Cradle(int maxSweeps, const Vec3& firstVelocity, const Vec3& lastVelocity)
      : service(CollisionSettings{1.0, maxSweeps, {}}) {
    const auto shape = sphereShape(0.5);
    const MassProperties m = testing::solidSphereMass(1.0, 0.5);
    for (int i = 0; i < 5; ++i)
      service.addBody(shape, m, at(Vec3(i, 0, 0), i == 0 ? firstVelocity : i == 4 ? lastVelocity : Vec3::Zero()));
  }
};

TEST(CollisionService, NewtonsCradlePassesMomentumDownTheRow) {
  const double v = 2.0;
  Cradle cradle(1000, Vec3(v, 0, 0), Vec3::Zero());
  const CollisionReport r = cradle.service.collide();
  ASSERT_EQ(r.contacts.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(r.contacts[k].bodyA, k);
    EXPECT_EQ(r.contacts[k].bodyB, k + 1);
    EXPECT_EQ(r.contacts[k].depth, 0.0);  // touching exactly counts
  }
  // The impulse travels down the row in the first sweep; the second finds nothing approaching.
  ASSERT_EQ(r.impulses.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(r.impulses[k].sweep, 0);
  EXPECT_EQ(r.sweeps, 2);
  EXPECT_FALSE(r.sweepLimitReached);
  for (int i = 0; i < 4; ++i) EXPECT_LE(cradle.service.state(i).velocityInertial.norm(), 1e-15 * v) << i;
  EXPECT_LE((cradle.service.state(4).velocityInertial - Vec3(v, 0, 0)).norm(), 1e-15 * v);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(cradle.service.state(i).omegaBody, Vec3::Zero());
}

// Struck from the other end, each sweep moves the impulse one contact back against the
// resolution order: four sweeps with one impulse each, then a fifth that finds nothing.
TEST(CollisionService, CradleAgainstTheOrderNeedsOneSweepPerContact) {
  const double v = 3.0;
  Cradle cradle(1000, Vec3::Zero(), Vec3(-v, 0, 0));
  const CollisionReport r = cradle.service.collide();
  ASSERT_EQ(r.impulses.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(r.impulses[k].sweep, k);
    EXPECT_EQ(r.impulses[k].bodyB, 4 - k);
  }
  EXPECT_EQ(r.sweeps, 5);
  EXPECT_FALSE(r.sweepLimitReached);
  EXPECT_LE((cradle.service.state(0).velocityInertial - Vec3(-v, 0, 0)).norm(), 1e-15 * v);
  for (int i = 1; i < 5; ++i) EXPECT_LE(cradle.service.state(i).velocityInertial.norm(), 1e-15 * v);
}

TEST(CollisionService, SweepBoundReachedIsReported) {
  const double v = 3.0;
  Cradle one(1, Vec3::Zero(), Vec3(-v, 0, 0));
  const CollisionReport r = one.service.collide();
  EXPECT_EQ(r.sweeps, 1);
  EXPECT_EQ(r.impulses.size(), 1u);
  EXPECT_TRUE(r.sweepLimitReached);  // (2,3) still approaches
  EXPECT_LE((one.service.state(3).velocityInertial - Vec3(-v, 0, 0)).norm(), 1e-15 * v);
  // A bound the work fits in exactly: reached, but nothing approaches any more.
  Cradle four(4, Vec3::Zero(), Vec3(-v, 0, 0));
  const CollisionReport f = four.service.collide();
  EXPECT_EQ(f.sweeps, 4);
  EXPECT_EQ(f.impulses.size(), 4u);
  EXPECT_FALSE(f.sweepLimitReached);
  // Settings are validated.
  EXPECT_THROW(CollisionService(CollisionSettings{1.0, 0, {}}), std::invalid_argument);
  EXPECT_THROW(CollisionService(CollisionSettings{1.5, 10, {}}), std::invalid_argument);
  EXPECT_THROW(CollisionService(CollisionSettings{-0.1, 10, {}}), std::invalid_argument);
}

// A scene laid out so that each stage rejects known pairs (rods along x unless said):
//   0 rod at the origin, 1 rod beside it overlapping by 0.01: a contact;
//   2 rod 0.5 above 0: bounding spheres overlap, cylinders are apart (with 0 and 1);
//   3 rod 0.8 m off in -y and -z: the boxes of its bounding sphere and those of 0 and 1
//        overlap (broadphase candidates), the spheres do not; 2's box is apart;
//   4 rod at x = 10: the broadphase drops it;
//   5, 6 rods side by side 0.198 apart, shifted half a sphere spacing: cylinders overlap,
//        no sphere pair touches;
//   7, 8 centred spheres overlapping at x = 20: the orientation test is skipped for them.
TEST(CollisionService, StageCountersCountPairsInAndPassed) {
  CollisionService service;
  const auto rod = rodShape();
  const MassProperties m = testing::solidSphereMass(1.0, 0.3);
  std::vector<BodyState> states = {at(Vec3(0, 0, 0)),     at(Vec3(0, 0.19, 0)),  at(Vec3(0, 0, 0.5)),
                                   at(Vec3(0, -0.8, -0.8)),     at(Vec3(10, 0, 0)),    at(Vec3(2.05, 0.198, 0)),
                                   at(Vec3(2, 0, 0)),     at(Vec3(20, 0, 0)),    at(Vec3(20.3, 0, 0))};
  for (int i = 0; i < 7; ++i) service.addBody(rod, m);
  service.addBody(sphereShape(0.2), m);
  service.addBody(sphereShape(0.2), m);
  HierarchyCounters c;
  const std::vector<Contact> contacts = service.findContacts(states, &c);
  EXPECT_EQ(c.broadphase.pairsIn, 36u);
  EXPECT_EQ(c.broadphase.pairsPassed, 7u);  // pairs of {0,1,2}, (0,3), (1,3), (5,6), (7,8)
  EXPECT_EQ(c.relativeDistance.pairsIn, 7u);
  EXPECT_EQ(c.relativeDistance.pairsPassed, 5u);  // (0,1), (0,2), (1,2), (5,6), (7,8)
  EXPECT_EQ(c.orientation.pairsIn, 4u);           // not (7,8)
  EXPECT_EQ(c.orientation.pairsPassed, 2u);       // (0,1), (5,6)
  EXPECT_EQ(c.element.pairsIn, 3u);
  EXPECT_EQ(c.element.pairsPassed, 2u);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_EQ(contacts[0].bodyA, 0);
  EXPECT_EQ(contacts[0].bodyB, 1);
  EXPECT_EQ(contacts[0].touchingElementPairs, 9);
  EXPECT_LE((contacts[0].normalInertial - Vec3(0, -1, 0)).norm(), 1e-15);  // B (1) towards A (0)
  EXPECT_EQ(contacts[1].bodyA, 7);
  EXPECT_EQ(contacts[1].bodyB, 8);

  // Totals add up over collide() calls (nothing moves, so no impulses).
  service.collide(states);
  service.collide(states);
  const HierarchyCounters& t = service.totalCounters();
  EXPECT_EQ(t.broadphase.pairsIn, 72u);
  EXPECT_EQ(t.relativeDistance.pairsPassed, 10u);
  EXPECT_EQ(t.orientation.pairsIn, 8u);
  EXPECT_EQ(t.element.pairsPassed, 4u);

  // A switched-off stage counts nothing and passes everything on.
  service.setSwitches({false, false, false});
  HierarchyCounters off;
  const std::vector<Contact> all = service.findContacts(states, &off);
  EXPECT_EQ(off.broadphase.pairsPassed, 36u);
  EXPECT_EQ(off.relativeDistance.pairsIn, 0u);
  EXPECT_EQ(off.orientation.pairsIn, 0u);
  EXPECT_EQ(off.element.pairsIn, 36u);
  EXPECT_TRUE(sameContacts(all, contacts));
}

RevolutionProfile ogiveProfile() {
  RevolutionProfile p;
  const double noseLength = 0.3, radius = 0.1;
  const double rho = (radius * radius + noseLength * noseLength) / (2.0 * radius);
  for (int i = 0; i <= 8; ++i) {
    const double x = noseLength * i / 8.0, dx = noseLength - x;
    p.points.push_back({x - 0.5, std::sqrt(rho * rho - dx * dx) + radius - rho});
  }
  p.points.push_back({0.3, radius});
  p.points.push_back({0.5, 0.075});
  return p;
}

// A random cluster of mixed chains (ogive chains, rods, centred and off-centre spheres),
// arbitrarily oriented, spinning, many touching.
struct Scene {
  std::vector<std::shared_ptr<const Shape>> shapes;
  std::vector<MassProperties> masses;
  std::vector<BodyState> states;
};
Scene randomScene(std::uint64_t seed, int n, double box) {
  Random rng(seed);
  const std::vector<std::shared_ptr<const Shape>> kinds = {
      makeChainShape(chainFromProfile(ogiveProfile(), 12).chain), rodShape(), sphereShape(0.15),
      makeChainShape(makeSphereChain({{0.1, 0.12}}))};
  Scene s;
  for (int i = 0; i < n; ++i) {
    s.shapes.push_back(kinds[rng.integer(0, static_cast<int>(kinds.size()) - 1)]);
    s.masses.push_back(testing::randomMass(rng));
    BodyState b = testing::randomState(rng, box);
    s.states.push_back(b);
  }
  return s;
}
CollisionService serviceFor(const Scene& s, CollisionSettings settings) {
  CollisionService service(settings);
  for (std::size_t i = 0; i < s.shapes.size(); ++i) service.addBody(s.shapes[i], s.masses[i]);
  return service;
}

// The prefilters are conservative: every combination of switches finds the same contacts, bit
// for bit (model.md section 1).
TEST(CollisionService, SwitchingOffPrefiltersGivesIdenticalContacts) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    const Scene scene = randomScene(seed, 120, 1.5);
    CollisionService service = serviceFor(scene, {});
    const std::vector<Contact> reference = service.findContacts(scene.states);
    ASSERT_GT(reference.size(), 20u) << "the scene should be crowded";
    for (int mask = 0; mask < 8; ++mask) {
      service.setSwitches({(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0});
      HierarchyCounters c;
      const std::vector<Contact> contacts = service.findContacts(scene.states, &c);
      EXPECT_TRUE(sameContacts(contacts, reference)) << "switch mask " << mask << " seed " << seed;
      EXPECT_EQ(c.element.pairsPassed, reference.size());
      if (!(mask & 2)) EXPECT_EQ(c.relativeDistance.pairsIn, 0u);
      if (!(mask & 4)) EXPECT_EQ(c.orientation.pairsIn, 0u);
    }
  }
}

// Pass 2's orientation counts [3]-[7] are those of the one-pair test on every pair past the
// relative distance test [1]-[2] that is not two centred spheres, in scenes of many chunks, on
// one thread and on three.
TEST(CollisionService, OrientationCountsAreThoseOfTheOnePairTest) {
  for (std::uint64_t seed : {21u, 22u}) {
    const Scene scene = randomScene(seed, 300, 2.0);
    const int n = static_cast<int>(scene.states.size());
    std::uint64_t tested = 0, passed = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const Shape &a = *scene.shapes[i], &b = *scene.shapes[j];
        const BodyState &sa = scene.states[i], &sb = scene.states[j];
        const BoundingSphere &ba = a.boundingSphere, &bb = b.boundingSphere;
        const Vec3 ca = sa.positionInertial + rotationBodyToInertial(sa) * ba.centerBody;
        const Vec3 cb = sb.positionInertial + rotationBodyToInertial(sb) * bb.centerBody;
        if (!relativeDistanceTest(ca, ba.radius, cb, bb.radius)) continue;
        if (a.isCentredSphere && b.isCentredSphere) continue;
        ++tested;
        passed += orientationTest(placeForPrefilters(a, sa).cylinder,
                                  placeForPrefilters(b, sb).cylinder);
      }
    ASSERT_GT(tested, 200u) << "several blocks of pairs";
    ASSERT_LT(passed, tested) << "the test must reject some";
    for (OrientationTestForm form : {OrientationTestForm::kOnePair, OrientationTestForm::kBatch})
      for (int threads : {1, 3}) {
        SCOPED_TRACE(::testing::Message() << "seed " << seed << " threads " << threads << " form "
                                          << static_cast<int>(form));
        CollisionSettings settings;
        settings.threads = threads;
        settings.minBodiesForThreads = 1;
        settings.orientationTestForm = form;
        CollisionService service = serviceFor(scene, settings);
        HierarchyCounters c;
        service.findContacts(scene.states, &c);
        EXPECT_EQ(c.orientation.pairsIn, tested);
        EXPECT_EQ(c.orientation.pairsPassed, passed);
      }
  }
}

// randomScene's kinds and a mesh (a 12-sided prism, FCL's narrowphase), so that blocks of
// pass 2 mix pairs of centred spheres, which skip the orientation test, chain pairs and mesh
// pairs.
Scene randomSceneWithMeshes(std::uint64_t seed, int n, double box) {
  Random rng(seed);
  const std::vector<std::shared_ptr<const Shape>> kinds = {
      makeChainShape(chainFromProfile(ogiveProfile(), 12).chain), sphereShape(0.15),
      makeMeshShape(testing::prismMesh(0.08, 0.6, 12), Mat3::Identity()), sphereShape(0.1)};
  Scene s;
  for (int i = 0; i < n; ++i) {
    s.shapes.push_back(kinds[rng.integer(0, static_cast<int>(kinds.size()) - 1)]);
    s.masses.push_back(testing::randomMass(rng));
    s.states.push_back(testing::randomState(rng, box));
  }
  return s;
}

// Pass 2's two forms of the orientation test [3]-[7] (OrientationTestForm) give the same
// collide() report, bit for bit (contacts, counters, impulses, states), on one thread and on
// three: the batch's verdicts are the one-pair test's, and each pair's later stages run in the
// same order.
TEST(CollisionService, OrientationTestFormsGiveTheSameReport) {
  for (std::uint64_t seed : {31u, 32u}) {
    const Scene scene = randomSceneWithMeshes(seed, 260, 2.2);
    for (int threads : {1, 3}) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " threads " << threads);
      CollisionSettings settings;
      settings.restitution = 0.6;
      settings.threads = threads;
      settings.minBodiesForThreads = 1;
      std::vector<CollisionReport> reports;
      std::vector<std::vector<BodyState>> after;
      for (OrientationTestForm form : {OrientationTestForm::kOnePair, OrientationTestForm::kBatch,
                                       OrientationTestForm::kAuto}) {
        settings.orientationTestForm = form;
        CollisionService service = serviceFor(scene, settings);
        after.push_back(scene.states);
        reports.push_back(service.collide(after.back()));
      }
      const CollisionReport& one = reports[0];
      ASSERT_GT(one.counters.orientation.pairsIn, 3u * 32u) << "several blocks";
      ASSERT_LT(one.counters.orientation.pairsPassed, one.counters.orientation.pairsIn);
      ASSERT_GT(one.counters.orientation.pairsPassed, one.counters.element.pairsPassed);
      ASSERT_GT(one.impulses.size(), 20u);
      for (std::size_t r = 1; r < reports.size(); ++r) {
        const CollisionReport& other = reports[r];
        EXPECT_TRUE(sameContacts(one.contacts, other.contacts)) << "form " << r;
        for (auto [x, y] : {std::pair{one.counters.relativeDistance, other.counters.relativeDistance},
                            std::pair{one.counters.orientation, other.counters.orientation},
                            std::pair{one.counters.element, other.counters.element}}) {
          EXPECT_EQ(x.pairsIn, y.pairsIn) << "form " << r;
          EXPECT_EQ(x.pairsPassed, y.pairsPassed) << "form " << r;
        }
        ASSERT_EQ(one.impulses.size(), other.impulses.size()) << "form " << r;
        for (std::size_t i = 0; i < one.impulses.size(); ++i) {
          EXPECT_EQ(one.impulses[i].contactIndex, other.impulses[i].contactIndex);
          EXPECT_TRUE(sameBits(&one.impulses[i].impulse, &other.impulses[i].impulse, 1));
        }
        EXPECT_EQ(one.sweeps, other.sweeps);
        for (std::size_t i = 0; i < after[0].size(); ++i)
          EXPECT_TRUE(sameBits(after[0][i], after[r][i])) << "form " << r << " body " << i;
      }
    }
  }
}

// A scene of centred spheres only (three radii, so three body types; its clustered contacts
// keep CentredSpheresLevers) finds the all-pairs loop's contacts [8]-[11] over every pair of
// positions, bit for bit, arms included, with the stages on or off, on one thread and on three.
TEST(CollisionService, ASceneOfSpheresFindsTheAllPairsContacts) {
  Random rng(5201);
  const std::vector<std::shared_ptr<const Shape>> kinds = {sphereShape(0.05), sphereShape(0.08),
                                                           sphereShape(0.13)};
  std::vector<int> kindOf;
  std::vector<BodyState> states;
  for (int i = 0; i < 600; ++i) {
    kindOf.push_back(rng.integer(0, 2));
    states.push_back(at(rng.inBox(0.9), rng.inBall(2.0)));
  }
  std::vector<Contact> reference;
  for (int i = 0; i < 600; ++i)
    for (int j = i + 1; j < 600; ++j) {
      const Vec3 &pi = states[i].positionInertial, &pj = states[j].positionInertial;
      const auto element = chainContactAllPairs({&kinds[kindOf[i]]->chain, pi, Vec3::UnitX()},
                                                {&kinds[kindOf[j]]->chain, pj, Vec3::UnitX()});
      if (element)
        reference.push_back({i, j, element->point, element->normal, element->depth,
                             element->touchingPairs, element->pointFromB + (pj - pi),
                             element->pointFromB});
    }
  ASSERT_GT(reference.size(), 100u);
  for (int threads : {1, 3})
    for (int mask : {7, 0, 6}) {
      SCOPED_TRACE(::testing::Message() << threads << " threads, switches " << mask);
      CollisionSettings settings;
      settings.threads = threads;
      settings.minBodiesForThreads = 1;
      settings.switches = {(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0};
      CollisionService service(settings);
      for (int kind : kindOf) service.addBody(kinds[kind], testing::solidSphereMass(1.0, 0.1));
      HierarchyCounters counters;
      const std::vector<Contact> contacts = service.findContacts(states, &counters);
      ASSERT_TRUE(sameContacts(contacts, reference));
      for (std::size_t k = 0; k < contacts.size(); ++k)
        ASSERT_TRUE(sameBits(contacts[k].armA.data(), reference[k].armA.data(), 3) &&
                    sameBits(contacts[k].armB.data(), reference[k].armB.data(), 3))
            << k;
      EXPECT_EQ(counters.element.pairsPassed, reference.size());
      EXPECT_EQ(counters.orientation.pairsIn, 0u);
      if (mask & 2)
        EXPECT_EQ(counters.element.pairsIn, counters.relativeDistance.pairsPassed);
      std::vector<BodyState> moved = states;
      EXPECT_TRUE(sameContacts(service.collide(moved).contacts, reference));
    }
}

// Same input, same output, bit for bit: contacts, impulses, every state.
TEST(CollisionService, DeterministicBitForBit) {
  const Scene scene = randomScene(99, 150, 1.5);
  std::vector<BodyState> first = scene.states, second = scene.states;
  CollisionService a = serviceFor(scene, {0.7, 1000, {}});
  CollisionService b = serviceFor(scene, {0.7, 1000, {}});
  const CollisionReport ra = a.collide(first);
  const CollisionReport rb = b.collide(second);
  ASSERT_GT(ra.impulses.size(), 10u);
  EXPECT_TRUE(sameContacts(ra.contacts, rb.contacts));
  ASSERT_EQ(ra.impulses.size(), rb.impulses.size());
  for (std::size_t i = 0; i < ra.impulses.size(); ++i) {
    EXPECT_EQ(ra.impulses[i].contactIndex, rb.impulses[i].contactIndex);
    EXPECT_TRUE(sameBits(&ra.impulses[i].impulse, &rb.impulses[i].impulse, 1));
    EXPECT_EQ(ra.impulses[i].sweep, rb.impulses[i].sweep);
  }
  EXPECT_EQ(ra.sweeps, rb.sweeps);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_TRUE(sameBits(first[i], second[i])) << i;
  // And the same service again from the same states.
  std::vector<BodyState> third = scene.states;
  a.collide(third);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_TRUE(sameBits(first[i], third[i])) << i;
}

// The resolution loop conserves momentum (linear, angular about the origin) over a crowded
// cluster with many impulses, and energy for CR = 1.
TEST(CollisionService, ClusterResolutionConservesMomentumAndEnergy) {
  const Scene scene = randomScene(5, 150, 1.5);
  std::vector<BodyState> states = scene.states;
  CollisionService service = serviceFor(scene, {1.0, 100000, {}});
  const CollisionReport r = service.collide(states);
  ASSERT_GT(r.impulses.size(), 10u);
  EXPECT_FALSE(r.sweepLimitReached);
  Vec3 p0 = Vec3::Zero(), p1 = Vec3::Zero(), l0 = Vec3::Zero(), l1 = Vec3::Zero();
  double e0 = 0, e1 = 0, pScale = 0, lScale = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    const MassProperties& m = scene.masses[i];
    p0 += m.mass * scene.states[i].velocityInertial;
    p1 += m.mass * states[i].velocityInertial;
    pScale += m.mass * (scene.states[i].velocityInertial.norm() + states[i].velocityInertial.norm());
    l0 += angularMomentumAboutOrigin(scene.states[i], m);
    l1 += angularMomentumAboutOrigin(states[i], m);
    lScale += angularMomentumAboutOrigin(scene.states[i], m).norm() + angularMomentumAboutOrigin(states[i], m).norm();
    e0 += kineticEnergy(scene.states[i], m);
    e1 += kineticEnergy(states[i], m);
  }
  EXPECT_LE((p1 - p0).norm(), 1e-13 * pScale);
  EXPECT_LE((l1 - l0).norm(), 1e-13 * lScale);
  EXPECT_NEAR(e1, e0, 1e-13 * e0);
  // Nothing approaches any more: a second call applies nothing.
  const CollisionReport again = service.collide(states);
  EXPECT_TRUE(again.impulses.empty());
}

// Centred spheres strike each other through their centres: q = 0 exactly [24], so a crowded
// cluster of non-spinning spheres, each with an arbitrary (turned, asymmetric) inertia tensor
// and attitude, leaves every one of them without spin, to the bit. The rounded r x n of the
// general lever would give each a spin of round-off.
TEST(CollisionService, CentredSpheresStrikeWithoutTorque) {
  Random rng(77);
  CollisionService service(CollisionSettings{1.0, 100000, {}});
  std::vector<BodyState> states;
  for (int i = 0; i < 150; ++i) {
    service.addBody(sphereShape(i % 2 ? 0.15 : 0.1), testing::randomMass(rng));
    BodyState b = testing::randomState(rng, 0.8);
    b.omegaBody = Vec3::Zero();
    states.push_back(b);
  }
  const CollisionReport r = service.collide(states);
  ASSERT_GT(r.impulses.size(), 50u);
  for (std::size_t i = 0; i < states.size(); ++i)
    ASSERT_EQ(states[i].omegaBody, Vec3::Zero()) << i;
}

// Bodies 1e7 m from the origin: the same contact (relative to the offset) and the same
// velocities after it as at the origin, to the precision positions have there (ulp(1e7) is
// 2^-29 m, about 2e-9 m). The relative placement is a multiple of that ulp, so both scenes are
// exactly the same configuration. The element test works on sphere centres relative to B's
// c.g. [8], so the normal keeps its digits (1e-12 here; it would be ulp/|R|, ~1e-7, from
// inertial centres), and only the contact point carries the ulp of its position.
TEST(CollisionService, FarFromOriginSameAsAtOrigin) {
  const Vec3 offset(1e7, -1e7, 1e7);
  const double ulp = std::ldexp(1.0, -29);
  ASSERT_EQ(std::nextafter(1e7, 2e7) - 1e7, ulp);
  Random rng(31);
  const auto rod = rodShape();
  const auto ogive = makeChainShape(chainFromProfile(ogiveProfile(), 12).chain);
  int impulses = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const MassProperties ma = testing::randomMass(rng), mb = testing::randomMass(rng);
    const Quat qa = rng.rotation(), qb = rng.rotation();
    // B's c.g. near A's, on the ulp grid at 1e7.
    const Vec3 d = (rng.unitVector() * rng.uniform(0.02, 0.15) / ulp).array().round() * ulp;
    BodyState a0 = at(Vec3::Zero(), rng.inBall(5.0), qa);
    BodyState b0 = at(d, -a0.velocityInertial + rng.inBall(1.0), qb);  // mostly approaching
    a0.omegaBody = rng.inBall(3.0);
    BodyState a1 = a0, b1 = b0;
    a1.positionInertial += offset;
    b1.positionInertial += offset;
    ASSERT_EQ(b1.positionInertial - a1.positionInertial, d);  // the same configuration
    std::vector<BodyState> near = {a0, b0}, far = {a1, b1};
    CollisionService s0({0.5, 1000, {}}), s1({0.5, 1000, {}});
    for (CollisionService* s : {&s0, &s1}) {
      s->addBody(rod, ma);
      s->addBody(ogive, mb);
    }
    // The shortest line of centres among the touching sphere pairs.
    double shortest = 1e300;
    const SphereChain& ca = rod->chain;
    const SphereChain& cb = ogive->chain;
    const Vec3 axisA = qa * Vec3::UnitX(), axisB = qb * Vec3::UnitX();
    for (int k = 0; k < ca.size(); ++k)
      for (int l = 0; l < cb.size(); ++l) {
        const double r = (ca.x[k] * axisA - d - cb.x[l] * axisB).norm();
        if (r <= ca.radius[k] + cb.radius[l]) shortest = std::min(shortest, r);
      }
    const CollisionReport r0 = s0.collide(near), r1 = s1.collide(far);
    ASSERT_EQ(r0.contacts.size(), 1u) << trial;
    ASSERT_EQ(r1.contacts.size(), 1u) << trial;
    const Contact& c0 = r0.contacts[0];
    const Contact& c1 = r1.contacts[0];
    ASSERT_LT(shortest, 1e300) << trial;
    const double normalTolerance = 1e-12;
    EXPECT_EQ(c0.touchingElementPairs, c1.touchingElementPairs) << trial;
    EXPECT_LE((c1.pointInertial - offset - c0.pointInertial).norm(), 8 * ulp) << trial;
    EXPECT_LE((c1.normalInertial - c0.normalInertial).norm(), normalTolerance) << trial;
    EXPECT_NEAR(c1.depth, c0.depth, 8 * ulp) << trial;
    ASSERT_EQ(r0.impulses.size(), r1.impulses.size());
    impulses += static_cast<int>(r0.impulses.size());
    for (int i = 0; i < 2; ++i) {
      const double scale = a0.velocityInertial.norm() + b0.velocityInertial.norm() + 3.0;
      EXPECT_LE((far[i].velocityInertial - near[i].velocityInertial).norm(), 10 * normalTolerance * scale) << trial;
      EXPECT_LE((far[i].omegaBody - near[i].omegaBody).norm(), 100 * normalTolerance * scale) << trial;
    }
  }
  EXPECT_GT(impulses, 15);  // most trials approach and get an impulse
}

}  // namespace
}  // namespace scatter
