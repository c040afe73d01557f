// The grid broadphase (core/broadphase.h) against brute force: over random scenes (uniform and
// clustered, mixed radii, one huge body, far from the origin) its candidates hold every pair
// whose bounding spheres overlap and every pair whose boxes overlap, and nothing else, once
// each, sorted; degenerate scenes (N = 0, 1, all in one cell, points, NaN); and the service's
// contacts are the same bits with the broadphase on and off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/broadphase.h"
#include "core/collision_service.h"
#include "core/thread_pool.h"
#include "geometry/relative_distance_test.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;

struct Scene {
  std::vector<Vec3> centers;
  std::vector<double> radii;
};

bool boxesOverlapExact(const Scene& s, int a, int b) {
  const double reach = s.radii[a] + s.radii[b];
  return (s.centers[a] - s.centers[b]).cwiseAbs().maxCoeff() <= reach;
}

// Checks the grid against brute force: sorted, a < b, no duplicates, every sphere-overlapping
// and box-overlapping pair present, nothing beyond the box test with its slack.
void checkAgainstBruteForce(const Scene& s, const char* what) {
  SCOPED_TRACE(what);
  GridBroadphase grid;
  const std::vector<BodyPair> got = grid.pairs(s.centers, s.radii);
  for (std::size_t k = 0; k < got.size(); ++k) {
    ASSERT_LT(got[k].first, got[k].second);
    if (k > 0) ASSERT_LT(got[k - 1], got[k]) << "unsorted or duplicated at " << k;
  }
  const int n = static_cast<int>(s.centers.size());
  std::vector<char> isCandidate;
  std::size_t k = 0;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const bool found = k < got.size() && got[k] == BodyPair{a, b};
      if (found) ++k;
      const bool spheres = relativeDistanceTest(s.centers[a], s.radii[a], s.centers[b], s.radii[b]);
      if (spheres || boxesOverlapExact(s, a, b)) {
        ASSERT_TRUE(found) << "missed (" << a << ", " << b << ")";
      }
      if (found) {
        const double reach = (s.radii[a] + s.radii[b]) * (1.0 + 2.0 * kBoxSlack);
        ASSERT_LE((s.centers[a] - s.centers[b]).cwiseAbs().maxCoeff(), reach);
      }
    }
  EXPECT_EQ(k, got.size());
  // A second call on the same object gives the same answer (scratch buffers are reset).
  EXPECT_EQ(grid.pairs(s.centers, s.radii), got);
}

Scene randomScene(Random& rng, int n, double box, double rLo, double rHi, const Vec3& offset,
                  bool clustered) {
  Scene s;
  std::vector<Vec3> clusterCentres;
  for (int c = 0; c < 5; ++c) clusterCentres.push_back(rng.inBox(box));
  for (int i = 0; i < n; ++i) {
    const Vec3 local = clustered ? Vec3(clusterCentres[i % 5] + rng.inBall(0.05 * box))
                                 : rng.inBox(box);
    s.centers.push_back(offset + local);
    s.radii.push_back(std::exp(rng.uniform(std::log(rLo), std::log(rHi))));
  }
  return s;
}

TEST(GridBroadphase, MatchesBruteForceOnRandomScenes) {
  Random rng(5001);
  const Vec3 far(1e7, -1e7, 3e6);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = rng.integer(2, 400);
    const bool clustered = trial % 2 == 1;
    const Vec3 offset = trial % 3 == 2 ? far : Vec3::Zero();
    // Equal radii, a mild spread (x3) and a wide one (x1000: many large bodies).
    const double spread = trial % 4 == 0 ? 1.0 : (trial % 4 == 1 ? 3.0 : 1000.0);
    Scene s = randomScene(rng, n, 2.0, 0.05, 0.05 * spread, offset, clustered);
    checkAgainstBruteForce(s, "random");
  }
}

// Both cell stores: a packed scene takes the dense array, a sparse or far-flung one the hash
// table; both against brute force.
TEST(GridBroadphase, DenseAndHashedCellsBothMatchBruteForce) {
  Random rng(5004);
  for (int trial = 0; trial < 20; ++trial) {
    const bool packed = trial % 2 == 0;
    Scene s = randomScene(rng, 1500, packed ? 0.9 : 20.0, 0.04, 0.06,
                          trial % 4 < 2 ? Vec3::Zero() : Vec3(-1e7, 1e7, 1e7), false);
    BroadphaseStats stats;
    GridBroadphase().pairs(s.centers, s.radii, &stats);
    EXPECT_EQ(stats.dense, packed);
    checkAgainstBruteForce(s, packed ? "dense" : "hashed");
  }
}

TEST(GridBroadphase, OneHugeBodyAmongSmallOnes) {
  Random rng(5002);
  Scene s = randomScene(rng, 500, 5.0, 0.02, 0.03, Vec3::Zero(), false);
  s.radii[137] = 3.0;
  BroadphaseStats stats;
  GridBroadphase().pairs(s.centers, s.radii, &stats);
  EXPECT_EQ(stats.largeBodies, 1);
  // Cells sized for the small bodies and their spacing (a sparse scene's cells grow to about
  // kDenseCellsPerBody a body: 0.6 m here), never for the huge one (6 m).
  EXPECT_LT(stats.cellSize, 1.0);
  checkAgainstBruteForce(s, "huge");
}

TEST(GridBroadphase, TouchingPairsAtTheLastBitFarFromOrigin) {
  // Equal spheres touching exactly along each axis, 10^7 m out, and on cell boundaries.
  Scene s;
  const Vec3 base(1e7, 1e7, -1e7);
  for (int i = 0; i < 20; ++i) {
    s.centers.push_back(base + Vec3(0.25 * i, 0.0, 0.0));
    s.radii.push_back(0.125);
    s.centers.push_back(base + Vec3(0.0, 0.25 * (i + 1), 0.5));
    s.radii.push_back(0.125);
  }
  checkAgainstBruteForce(s, "touching");
  const std::vector<BodyPair> got = GridBroadphase().pairs(s.centers, s.radii);
  EXPECT_GE(got.size(), 19u + 19u);
}

TEST(GridBroadphase, DegenerateScenes) {
  GridBroadphase grid;
  EXPECT_TRUE(grid.pairs({}, {}).empty());
  const std::vector<Vec3> one = {Vec3(1, 2, 3)};
  const std::vector<double> oneR = {0.5};
  EXPECT_TRUE(grid.pairs(one, oneR).empty());

  // All bodies in one place (one cell): every pair.
  Scene same;
  for (int i = 0; i < 50; ++i) {
    same.centers.push_back(Vec3(4, 4, 4));
    same.radii.push_back(0.1);
  }
  EXPECT_EQ(grid.pairs(same.centers, same.radii).size(), 50u * 49u / 2u);
  checkAgainstBruteForce(same, "one cell");

  // Points (radius 0): only coincident ones pair.
  Scene points;
  for (int i = 0; i < 10; ++i) {
    points.centers.push_back(Vec3(i % 3, 0, 0));
    points.radii.push_back(0.0);
  }
  checkAgainstBruteForce(points, "points");

  // A NaN centre and a NaN radius pair with nothing; an infinite radius meets everything.
  Scene bad = {{Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(std::nan(""), 0, 0), Vec3(0.2, 0, 0),
                Vec3(9, 9, 9)},
               {0.1, 0.1, 0.1, std::nan(""), std::numeric_limits<double>::infinity()}};
  const std::vector<BodyPair> got = grid.pairs(bad.centers, bad.radii);
  const std::vector<BodyPair> expected = {{0, 1}, {0, 4}, {1, 4}};
  EXPECT_EQ(got, expected);
}

// A crowd of kMaxCoincidentBodies or more at one centre, bit for bit, is refused before a pair
// is listed, naming the crowd by its two smallest ids; one body fewer is listed in full. As
// many bodies at distinct centres in one cell pass, and so do two crowds just under the bound
// side by side in it. Dense grid or hash table, one thread or two: the same error.
std::optional<CoincidentBodiesError> crowdError(const Scene& s, ThreadPool* pool = nullptr) {
  GridBroadphase grid;
  try {
    grid.build(s.centers, s.radii, pool);
  } catch (const CoincidentBodiesError& e) {
    EXPECT_EQ(grid.chunkCount(), 0);  // nothing left to hand out
    return e;
  }
  return std::nullopt;
}

TEST(GridBroadphase, RefusesACrowdAtOneCentre) {
  ThreadPool pool(2);
  for (const bool sparse : {false, true}) {
    SCOPED_TRACE(sparse ? "hashed" : "dense");
    Random rng(5005);
    const Scene spread =
        randomScene(rng, 1000, sparse ? 20.0 : 0.9, 0.04, 0.06, Vec3::Zero(), false);
    BroadphaseStats stats;
    GridBroadphase().pairs(spread.centers, spread.radii, &stats);
    ASSERT_EQ(stats.dense, !sparse);
    // Every 7th body from 11 on put at one centre, half of them at x = -0.0.
    const auto withCrowd = [&](int crowd) {
      Scene s = spread;
      for (int k = 0; k < crowd; ++k) s.centers[11 + 7 * k] = Vec3(k % 2 ? -0.0 : 0.0, 0.5, 0.25);
      return s;
    };
    const Scene refused = withCrowd(kMaxCoincidentBodies);
    for (ThreadPool* p : {static_cast<ThreadPool*>(nullptr), &pool}) {
      const std::optional<CoincidentBodiesError> e = crowdError(refused, p);
      ASSERT_TRUE(e.has_value());
      EXPECT_EQ(e->count, kMaxCoincidentBodies);
      EXPECT_EQ(e->firstBody, 11);
      EXPECT_EQ(e->secondBody, 18);
      EXPECT_EQ(e->center, Vec3(0.0, 0.5, 0.25));
      EXPECT_NE(std::string(e->what()).find("64 bodies (ids 11, 18, ...)"), std::string::npos)
          << e->what();
    }
    const Scene kept = withCrowd(kMaxCoincidentBodies - 1);
    EXPECT_FALSE(crowdError(kept, &pool).has_value());
    checkAgainstBruteForce(kept, "one body under the bound");
  }

  // 200 bodies in one cell (well inside it), at distinct centres, or as two crowds of 63 at
  // two centres with the rest spread: no crowd.
  Random rng(5006);
  Scene packed;
  for (int i = 0; i < 200; ++i) {
    packed.centers.push_back(Vec3(1.0, 2.0, 3.0) + rng.inBox(1e-3));
    packed.radii.push_back(0.05);
  }
  BroadphaseStats stats;
  EXPECT_FALSE(crowdError(packed).has_value());
  EXPECT_EQ(GridBroadphase().pairs(packed.centers, packed.radii, &stats).size(), 200u * 199u / 2u);
  Scene twoCrowds = packed;
  for (int i = 0; i < 2 * (kMaxCoincidentBodies - 1); ++i)
    twoCrowds.centers[i] = Vec3(1.0, 2.0, 3.0 + (i % 2) * 1e-4);
  EXPECT_FALSE(crowdError(twoCrowds).has_value());
  twoCrowds.centers[198] = Vec3(1.0, 2.0, 3.0);  // one more on the first centre
  const std::optional<CoincidentBodiesError> e = crowdError(twoCrowds);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->count, kMaxCoincidentBodies);
  EXPECT_EQ(e->firstBody, 0);
  EXPECT_EQ(e->secondBody, 2);
}

// A scene crowded beyond any packing (CrowdedSceneError): 20,000 spheres of 1 cm at distinct
// centres within a millimetre, one cell, would test 20,000 x 19,999 / 2 pairs. Refused before
// a pair is listed, with the count, the bodies and the fullest cell, from the dense grid or
// the hash table (one far body), on one thread or two. Not refused: 5,000 in one cell (under
// the floor of 2^24 pairs) and a bundle of 16,000 rods' bounding spheres packed side by side
// (radius 0.15 m, 3 cm apart across, 30 cm along: a hundred in a cell), which tests about
// 1,300 pairs a body.
TEST(GridBroadphase, RefusesASceneCrowdedBeyondAnyPacking) {
  ThreadPool pool(2);
  Random rng(5007);
  const auto crowd = [&](int count, bool farBody) {
    Scene s;
    for (int i = 0; i < count; ++i) {
      s.centers.push_back(Vec3(2.0, 3.0, 4.0) + rng.inBox(5e-4));
      s.radii.push_back(0.01);
    }
    if (farBody) {
      s.centers.push_back(Vec3(1e4, -1e4, 5e3));
      s.radii.push_back(0.01);
    }
    return s;
  };
  for (const bool farBody : {false, true}) {
    SCOPED_TRACE(farBody ? "hashed" : "dense");
    BroadphaseStats stats;
    GridBroadphase().build(crowd(50, farBody).centers, crowd(50, farBody).radii, nullptr, &stats);
    EXPECT_EQ(stats.dense, !farBody);
    const Scene s = crowd(20000, farBody);
    for (ThreadPool* p : {static_cast<ThreadPool*>(nullptr), &pool}) {
      GridBroadphase grid;
      try {
        grid.build(s.centers, s.radii, p);
        ADD_FAILURE() << "not refused";
      } catch (const CrowdedSceneError& e) {
        EXPECT_EQ(e.testedPairs, 20000.0 * 19999.0 / 2.0);
        EXPECT_EQ(e.bodies, static_cast<int>(s.centers.size()));
        // The hash table's cells start at the far body's corner: the crowd may straddle two.
        if (farBody)
          EXPECT_GE(e.fullestCellBodies, 10000);
        else
          EXPECT_EQ(e.fullestCellBodies, 20000);
        EXPECT_GE(e.cellSize, 0.02);
        EXPECT_LT((e.fullestCellCenter - Vec3(2.0, 3.0, 4.0)).cwiseAbs().maxCoeff(), e.cellSize);
        EXPECT_NE(std::string(e.what()).find("are the positions in metres?"), std::string::npos);
      }
      EXPECT_EQ(grid.chunkCount(), 0);
      EXPECT_THROW(grid.build(s.centers, s.radii, p), CrowdRefusedError);  // the common base
    }
  }
  EXPECT_NO_THROW(GridBroadphase().build(crowd(5000, false).centers, crowd(5000, false).radii));
  Scene bundle;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      for (int k = 0; k < 10; ++k) {
        bundle.centers.push_back(Vec3(0.03 * i, 0.03 * j, 0.3 * k));
        bundle.radii.push_back(0.15);
      }
  EXPECT_NO_THROW(GridBroadphase().build(bundle.centers, bundle.radii, &pool));
}

// The service with the broadphase on and off: the same contacts, bit for bit, over scenes of
// random rods and spheres (some far from the origin).
bool sameBits(const double* a, const double* b, int n) {
  return std::memcmp(a, b, n * sizeof(double)) == 0;
}

TEST(GridBroadphase, ServiceContactsIdenticalWithBroadphaseOnAndOff) {
  Random rng(5003);
  std::vector<ChainSphere> rodSpheres;
  for (int k = -4; k <= 4; ++k) rodSpheres.push_back({0.1 * k, 0.1});
  const auto rod = makeChainShape(makeSphereChain(rodSpheres));
  const auto ball = makeChainShape(makeSingleSphere(0.15));
  const auto big = makeChainShape(makeSingleSphere(2.0));
  for (int trial = 0; trial < 12; ++trial) {
    CollisionService on, off;
    off.setSwitches({false, true, true});
    const int n = 150;
    const Vec3 offset = trial % 2 ? Vec3(1e7, 2e6, -1e7) : Vec3::Zero();
    std::vector<BodyState> states;
    for (int i = 0; i < n; ++i) {
      const auto& shape = i == 7 ? big : (i % 3 ? rod : ball);
      const MassProperties m = testing::randomMass(rng);
      on.addBody(shape, m);
      off.addBody(shape, m);
      BodyState st = testing::randomState(rng, 2.5);
      st.positionInertial += offset;
      states.push_back(st);
    }
    HierarchyCounters cOn, cOff;
    const std::vector<Contact> a = on.findContacts(states, &cOn);
    const std::vector<Contact> b = off.findContacts(states, &cOff);
    EXPECT_GT(a.size(), 0u);
    EXPECT_EQ(cOn.broadphase.pairsIn, static_cast<std::uint64_t>(n) * (n - 1) / 2);
    EXPECT_EQ(cOn.relativeDistance.pairsPassed, cOff.relativeDistance.pairsPassed);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].bodyA, b[k].bodyA);
      EXPECT_EQ(a[k].bodyB, b[k].bodyB);
      EXPECT_EQ(a[k].touchingElementPairs, b[k].touchingElementPairs);
      EXPECT_TRUE(sameBits(a[k].pointInertial.data(), b[k].pointInertial.data(), 3));
      EXPECT_TRUE(sameBits(a[k].normalInertial.data(), b[k].normalInertial.data(), 3));
      EXPECT_TRUE(sameBits(&a[k].depth, &b[k].depth, 1));
      EXPECT_TRUE(sameBits(a[k].armA.data(), b[k].armA.data(), 3));
      EXPECT_TRUE(sameBits(a[k].armB.data(), b[k].armB.data(), 3));
    }
  }
}

}  // namespace
}  // namespace scatter
