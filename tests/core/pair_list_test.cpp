// The broadphase's kept candidate list (core/pair_list.h): at every step its candidates are
// exactly GridBroadphase's for that step, in (a, b) order, whatever the list's history; it is
// kept while the bodies' relative motion stays within the skin (a common drift of any size
// costs nothing) and rebuilt once it does not, or when a body is added, a radius changes or a
// centre is not finite. Through the service, a kept list changes no contact.
#include "core/pair_list.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/broadphase.h"
#include "core/collision_service.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;

struct Spheres {
  std::vector<Vec3> centers;
  std::vector<double> radii;
};

// n spheres of radius 0.04-0.06 m uniform in a cube sized for about one touching neighbour.
Spheres randomSpheres(Random& rng, int n, const Vec3& offset = Vec3::Zero()) {
  Spheres s;
  const double side = std::cbrt(n * (4.0 / 3.0) * M_PI * 8.0 * 1.25e-4);
  for (int i = 0; i < n; ++i) {
    s.centers.push_back(offset +
                        Vec3(rng.uniform(0, side), rng.uniform(0, side), rng.uniform(0, side)));
    s.radii.push_back(rng.uniform(0.04, 0.06));
  }
  return s;
}

// The list's pairs filtered by the grid's box test at these spheres, chunk after chunk: what
// the collision service's pair loop takes as its candidates.
std::vector<BodyPair> listed(const PairList& list, const Spheres& s) {
  std::vector<BodyPair> out;
  for (int k = 0; k < list.chunkCount(); ++k)
    for (const auto& [a, b] : list.chunkPairs(k))
      if (boxesOverlap(s.centers[a], s.radii[a], s.centers[b], s.radii[b])) out.emplace_back(a, b);
  return out;
}

// A random walk of 60 steps, each body moving up to `step` per axis, the whole cloud drifting
// by `drift` per step: the list's candidates equal the grid's at every step.
void expectTheGridAlongAWalk(double step, const Vec3& drift, double skin, int minRebuilds,
                             int maxRebuilds) {
  Random rng(7201);
  Spheres s = randomSpheres(rng, 3000, Vec3(1e5, -3e4, 7.0));
  PairList list;
  GridBroadphase grid;
  int rebuilt = 0;
  std::size_t found = 0;
  for (int t = 0; t < 60; ++t) {
    rebuilt += list.update(s.centers, s.radii, skin);
    const std::vector<BodyPair> expected = grid.pairs(s.centers, s.radii);
    ASSERT_EQ(listed(list, s), expected) << "step " << t;
    found += expected.size();
    for (Vec3& c : s.centers) c += drift + rng.inBox(step);
  }
  EXPECT_GT(found, 60u * 1000u);
  EXPECT_GE(rebuilt, minRebuilds);
  EXPECT_LE(rebuilt, maxRebuilds);
  EXPECT_EQ(list.rebuilds(), rebuilt);
}

TEST(PairList, CandidatesAreTheGridsAtEveryStepOfAWalk) {
  // Slow relative motion: 2 mm a step against a 25 mm skin, a list lasts several steps.
  expectTheGridAlongAWalk(0.002, Vec3::Zero(), 0.025, 3, 20);
}

TEST(PairList, ACommonDriftCostsNoRebuild) {
  // 10 m a step of common motion, 0.1 mm of relative: one build for the whole walk.
  expectTheGridAlongAWalk(1e-4, Vec3(10.0, -3.0, 0.5), 0.025, 1, 1);
}

TEST(PairList, FastMotionRebuildsEveryStepAndStaysExact) {
  expectTheGridAlongAWalk(0.05, Vec3::Zero(), 0.025, 60, 60);
}

TEST(PairList, ZeroSkinRebuildsEveryCall) {
  Random rng(7202);
  const Spheres s = randomSpheres(rng, 500);
  PairList list;
  for (int t = 0; t < 3; ++t) EXPECT_TRUE(list.update(s.centers, s.radii, 0.0));
}

// One body moved by just over the skin relative to the rest is a rebuild; by just under, not.
TEST(PairList, TheSkinIsTheBound) {
  Random rng(7203);
  Spheres s = randomSpheres(rng, 800);
  const double skin = 0.02;
  PairList list;
  ASSERT_TRUE(list.update(s.centers, s.radii, skin));
  Spheres under = s, over = s;
  under.centers[17].y() += 0.999 * skin;
  over.centers[17].y() += 1.001 * skin;
  EXPECT_FALSE(list.update(under.centers, under.radii, skin));
  EXPECT_TRUE(list.update(over.centers, over.radii, skin));
  // Against the build of `over`, `s` is 1.001 skins back: a rebuild again.
  EXPECT_TRUE(list.update(s.centers, s.radii, skin));
}

TEST(PairList, AddedBodyChangedRadiusOrNonFiniteCentreRebuilds) {
  Random rng(7204);
  Spheres s = randomSpheres(rng, 800);
  const double skin = 0.02;
  PairList list;
  GridBroadphase grid;
  ASSERT_TRUE(list.update(s.centers, s.radii, skin));
  EXPECT_FALSE(list.update(s.centers, s.radii, skin));
  Spheres grown = s;
  grown.radii[5] *= 1.5;
  EXPECT_TRUE(list.update(grown.centers, grown.radii, skin));
  EXPECT_EQ(listed(list, grown), grid.pairs(grown.centers, grown.radii));
  Spheres more = s;
  more.centers.push_back(s.centers[3]);
  more.radii.push_back(0.05);
  EXPECT_TRUE(list.update(more.centers, more.radii, skin));
  EXPECT_EQ(listed(list, more), grid.pairs(more.centers, more.radii));
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    for (int axis = 0; axis < 3; ++axis) {  // x and y share a register in the SSE2 check, z not
      Spheres broken = s;
      broken.centers[9][axis] = bad;
      EXPECT_TRUE(list.update(broken.centers, broken.radii, skin)) << axis;
      EXPECT_TRUE(list.update(broken.centers, broken.radii, skin)) << axis;  // never kept
      EXPECT_EQ(listed(list, broken), grid.pairs(broken.centers, broken.radii));
      ASSERT_TRUE(list.update(s.centers, s.radii, skin));
    }
}

// The check of the displacements two axes a register (SSE2) and one axis at a time: the same
// spread and the same verdict over random moves, with non-finite coordinates on each axis,
// changed radii, bodies exactly where they were built (displacements of +-0) and blocks of
// every length from 0.
TEST(PairList, TheTwoFormsOfTheDisplacementCheckAgree) {
  Random rng(7206);
  Spheres built = randomSpheres(rng, 300, Vec3(-2e3, 5e2, 1e-3));
  const double skin = 0.02;
  PairList list;
  ASSERT_TRUE(list.update(built.centers, built.radii, skin));
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  int okCases = 0, notOkCases = 0;
  for (int trial = 0; trial < 400; ++trial) {
    Spheres now = built;
    const int moved = static_cast<int>(rng.uniform(0, 300));
    for (int k = 0; k < moved; ++k) {
      const int i = static_cast<int>(rng.uniform(0, 299.999));
      now.centers[i] += Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) * 0.01;
    }
    if (trial % 5 == 1)
      now.centers[static_cast<int>(rng.uniform(0, 299.999))][trial % 3] = bad[(trial / 5) % 3];
    if (trial % 7 == 2) now.radii[static_cast<int>(rng.uniform(0, 299.999))] *= 1.01;
    const int begin = static_cast<int>(rng.uniform(0, 300));
    const int end = begin + static_cast<int>(rng.uniform(0, 300.999 - begin));
    const DisplacementSpread simd = list.spreadOf(begin, end, now.centers, now.radii, true);
    const DisplacementSpread scalar = list.spreadOf(begin, end, now.centers, now.radii, false);
    ASSERT_EQ(simd.ok, scalar.ok) << trial;
    (scalar.ok ? okCases : notOkCases) += 1;
    if (!scalar.ok) continue;
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_EQ(simd.lo[axis], scalar.lo[axis]) << trial << " " << axis;
      EXPECT_EQ(simd.hi[axis], scalar.hi[axis]) << trial << " " << axis;
    }
  }
  // Both kinds of case were met.
  EXPECT_GT(okCases, 100);
  EXPECT_GT(notOkCases, 20);
}

// Through the service: a host loop of 40 steps of a mixed scene gives the same contacts,
// impulses and states with the list kept (default skin) as rebuilt every step (skin 0).
TEST(PairList, AKeptListChangesNothingTheServiceFinds) {
  Random rng(7205);
  const auto ball = makeChainShape(makeSingleSphere(0.05));
  std::vector<ChainSphere> rodSpheres;
  for (int k = -3; k <= 3; ++k) rodSpheres.push_back({0.02 * k, 0.02});
  const auto rod = makeChainShape(makeSphereChain(rodSpheres));
  CollisionSettings kept, rebuilt;
  rebuilt.pairListSkin = 0.0;
  CollisionService a(kept), b(rebuilt);
  std::vector<BodyState> states;
  const int n = 2000;
  const double side = std::cbrt(n * 33.5 * 1.25e-4);
  for (int i = 0; i < n; ++i) {
    const bool isBall = i % 3 != 0;
    const MassProperties mass = testing::solidSphereMass(rng.uniform(0.5, 2.0), 0.05);
    a.addBody(isBall ? ball : rod, mass);
    b.addBody(isBall ? ball : rod, mass);
    BodyState st;
    st.positionInertial = Vec3(rng.uniform(0, side), rng.uniform(0, side), rng.uniform(0, side));
    st.orientation = rng.rotation();
    st.velocityInertial = rng.inBall(1.0);
    st.omegaBody = rng.inBall(5.0);
    states.push_back(st);
  }
  std::vector<BodyState> sa = states, sb = states;
  std::size_t contacts = 0;
  for (int t = 0; t < 40; ++t) {
    const CollisionReport ra = a.collide(sa);
    const CollisionReport rb = b.collide(sb);
    ASSERT_EQ(ra.contacts.size(), rb.contacts.size()) << t;
    for (std::size_t k = 0; k < ra.contacts.size(); ++k) {
      EXPECT_EQ(ra.contacts[k].bodyA, rb.contacts[k].bodyA);
      EXPECT_EQ(ra.contacts[k].bodyB, rb.contacts[k].bodyB);
      EXPECT_EQ(ra.contacts[k].normalInertial, rb.contacts[k].normalInertial);
    }
    EXPECT_EQ(ra.impulses.size(), rb.impulses.size());
    EXPECT_EQ(ra.counters.broadphase.pairsPassed, rb.counters.broadphase.pairsPassed);
    contacts += ra.contacts.size();
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(sa[i].velocityInertial, sb[i].velocityInertial) << t << " " << i;
      ASSERT_EQ(sa[i].omegaBody, sb[i].omegaBody);
      for (std::vector<BodyState>* s : {&sa, &sb}) {
        (*s)[i].positionInertial += 0.004 * (*s)[i].velocityInertial;  // 4 ms steps
        (*s)[i].orientation =
            Quat((*s)[i].orientation * Quat(Eigen::AngleAxisd(0.004 * (*s)[i].omegaBody.norm(),
                                                              (*s)[i].omegaBody.normalized())));
      }
    }
  }
  EXPECT_GT(contacts, 40u * 100u);
}

// A build the grid refuses (a crowd at one centre, CoincidentBodiesError) leaves no list to
// keep: the same crowd is refused again rather than served from the failed build, and once it
// is spread out the list is rebuilt and is the grid's.
TEST(PairList, ARefusedCrowdLeavesNoList) {
  Random rng(7203);
  const Spheres spread = randomSpheres(rng, 800);
  Spheres crowded = spread;
  for (int k = 0; k < kMaxCoincidentBodies; ++k) crowded.centers[5 + 3 * k] = spread.centers[5];
  PairList list;
  EXPECT_TRUE(list.update(spread.centers, spread.radii, 0.01));
  EXPECT_THROW(list.update(crowded.centers, crowded.radii, 0.01), CoincidentBodiesError);
  EXPECT_THROW(list.update(crowded.centers, crowded.radii, 0.01), CoincidentBodiesError);
  EXPECT_TRUE(list.update(spread.centers, spread.radii, 0.01));
  EXPECT_EQ(listed(list, spread), GridBroadphase().pairs(spread.centers, spread.radii));
}

TEST(PairList, BadSkinIsRejected) {
  CollisionSettings s;
  s.pairListSkin = -0.1;
  EXPECT_THROW(CollisionService{s}, std::invalid_argument);
  s.pairListSkin = std::numeric_limits<double>::infinity();
  EXPECT_THROW(CollisionService{s}, std::invalid_argument);
}

}  // namespace
}  // namespace scatter
