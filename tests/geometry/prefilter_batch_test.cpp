// The orientation test over a batch (geometry/prefilter_batch.h) against the one-pair
// test of model.md [3]-[7]: the same verdict for every pair, on both instruction paths, for
// random pairs, the degenerate orientations, pairs touching to the ulp and non-finite input;
// and both prefilters in one batch (prefilterBatch) against the one-pair [1]-[2] && [3]-[7].
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "geometry/orientation_test.h"
#include "geometry/prefilter_batch.h"
#include "geometry/relative_distance_test.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

struct CylinderColumns {
  std::vector<double> cx, cy, cz, ux, uy, uz, half, radius;
  void push(const CylinderInertial& c) {
    cx.push_back(c.center.x());
    cy.push_back(c.center.y());
    cz.push_back(c.center.z());
    ux.push_back(c.axis.x());
    uy.push_back(c.axis.y());
    uz.push_back(c.axis.z());
    half.push_back(c.halfLength);
    radius.push_back(c.radius);
  }
  CylinderArrays arrays() const {
    return {cx.data(), cy.data(), cz.data(), ux.data(), uy.data(), uz.data(), half.data(),
            radius.data()};
  }
};

struct Pairs {
  std::vector<CylinderInertial> a, b;
  void add(const CylinderInertial& ca, const CylinderInertial& cb) {
    a.push_back(ca);
    b.push_back(cb);
  }
};

// Runs both paths over pairs [0, count) and checks each verdict against orientationTest, and
// that nothing past `count` is written. Returns how many passed.
int expectSameVerdicts(const Pairs& pairs, int count) {
  CylinderColumns a, b;
  for (int i = 0; i < count; ++i) {
    a.push(pairs.a[i]);
    b.push(pairs.b[i]);
  }
  int passed = 0;
  for (BatchInstructions use : kEveryBatchPath) {
    std::vector<unsigned char> pass(static_cast<std::size_t>(count) + 8, 7);
    orientationTestBatch(count, a.arrays(), b.arrays(), pass.data(), use);
    passed = 0;
    for (int i = 0; i < count; ++i) {
      const bool expected = orientationTest(pairs.a[i], pairs.b[i]);
      EXPECT_EQ(pass[i], expected ? 1 : 0)
          << "pair " << i << " (" << batchInstructionsName(use) << ")";
      passed += expected;
    }
    for (std::size_t i = count; i < pass.size(); ++i) EXPECT_EQ(pass[i], 7) << "past the end";
  }
  return passed;
}

CylinderInertial randomCylinder(testing::Random& rng, const Vec3& axis) {
  return {rng.inBox(2.0), axis, rng.uniform(0.01, 2.0), rng.uniform(0.01, 1.0)};
}

// Random axes with parallel, antiparallel and nearly parallel ones (1e-14 to 1e-4 rad), as in
// the one-pair test's oracle; both verdicts common.
TEST(OrientationTestBatch, SameVerdictsAsOnePairOverRandomPairs) {
  testing::Random rng(20261218);
  Pairs pairs;
  for (int i = 0; i < 100000; ++i) {
    const Vec3 axisA = rng.unitVector();
    Vec3 axisB = rng.unitVector();
    const int kind = rng.integer(0, 3);
    if (kind == 1) axisB = rng.integer(0, 1) ? axisA : Vec3(-axisA);
    if (kind == 2) {
      Vec3 u = axisA.cross(rng.unitVector());
      u.normalize();
      const double angle = std::pow(10.0, rng.uniform(-14.0, -4.0));
      axisB = (std::cos(angle) * axisA + std::sin(angle) * u).normalized();
    }
    pairs.add(randomCylinder(rng, axisA), randomCylinder(rng, axisB));
  }
  const int passed = expectSameVerdicts(pairs, static_cast<int>(pairs.a.size()));
  EXPECT_GT(passed, 10000);
  EXPECT_LT(passed, 90000);
}

// Pairs at the edge of each condition, where one rounding differently would flip a verdict:
// touching exactly and one ulp apart, coaxial, side by side, crossing and in T, with axes
// along the coordinate axes and turned.
TEST(OrientationTestBatch, SameVerdictsAtTheEdgeOfEachCondition) {
  const auto cyl = [](const Vec3& c, const Vec3& axis, double half, double radius) {
    return CylinderInertial{c, axis.normalized(), half, radius};
  };
  const auto after = [](double x) { return std::nextafter(x, 1e300); };
  const auto before = [](double x) { return std::nextafter(x, -1e300); };
  Pairs pairs;
  const double halfA = 1.0, radiusA = 0.25, halfB = 2.0, radiusB = 0.5;
  const Vec3 x = Vec3::UnitX(), y = Vec3::UnitY(), z = Vec3::UnitZ();
  for (const Vec3& axisB : {Vec3(x), Vec3(-x)}) {
    for (double d : {halfA + halfB, radiusA + radiusB}) {
      for (double at : {before(d), d, after(d)}) {
        pairs.add(cyl(Vec3::Zero(), x, halfA, radiusA), cyl(Vec3(at, 0, 0), axisB, halfB, radiusB));
        pairs.add(cyl(Vec3::Zero(), x, halfA, radiusA), cyl(Vec3(0, at, 0), axisB, halfB, radiusB));
        pairs.add(cyl(Vec3::Zero(), x, halfA, radiusA),
                  cyl(Vec3(2.5, 0, at), axisB, halfB, radiusB));
      }
    }
  }
  for (const Vec3& axisB : {Vec3(y), Vec3(z), Vec3(y + z)}) {  // crossing and T
    for (double d : {radiusA + radiusB, radiusA + halfB, halfA + radiusB}) {
      for (double at : {before(d), d, after(d)}) {
        pairs.add(cyl(Vec3::Zero(), x, halfA, radiusA), cyl(Vec3(0, 0, at), axisB, halfB, radiusB));
        pairs.add(cyl(Vec3::Zero(), x, halfA, radiusA), cyl(Vec3(at, 0, 0), axisB, halfB, radiusB));
        pairs.add(cyl(Vec3::Zero(), x, halfA, radiusA), cyl(Vec3(0, at, 0), axisB, halfB, radiusB));
      }
    }
  }
  // Turned copies: the same configurations at a random rotation, where the sums round.
  testing::Random rng(77);
  const std::size_t straight = pairs.a.size();
  for (int turn = 0; turn < 50; ++turn) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    for (std::size_t i = 0; i < straight; ++i)
      pairs.add({r * pairs.a[i].center, r * pairs.a[i].axis, pairs.a[i].halfLength,
                 pairs.a[i].radius},
                {r * pairs.b[i].center, r * pairs.b[i].axis, pairs.b[i].halfLength,
                 pairs.b[i].radius});
  }
  // Random pairs at the radii where the one-pair verdict flips: both radii scaled by t, t
  // bisected to adjacent doubles, then those two and their neighbours. Whichever condition
  // decides there is within an ulp of its bound, with values that round (one sum or product
  // taken in another order flips some of them).
  for (int k = 0; k < 3000; ++k) {
    const CylinderInertial a = randomCylinder(rng, rng.unitVector());
    const CylinderInertial b = randomCylinder(rng, rng.unitVector());
    const auto scaled = [&](double t) {
      CylinderInertial sa = a, sb = b;
      sa.radius *= t;
      sb.radius *= t;
      return std::pair{sa, sb};
    };
    const auto passesAt = [&](double t) {
      const auto [sa, sb] = scaled(t);
      return orientationTest(sa, sb);
    };
    double lo = 0.0, hi = 1.0;
    while (!passesAt(hi)) hi *= 2.0;
    if (passesAt(lo)) continue;  // passes at any radius: nothing to bisect
    for (double mid = 0.5 * (lo + hi); lo < mid && mid < hi; mid = 0.5 * (lo + hi))
      (passesAt(mid) ? hi : lo) = mid;  // until lo and hi are adjacent doubles
    for (double t : {before(lo), lo, hi, after(hi)}) {
      const auto [sa, sb] = scaled(t);
      pairs.add(sa, sb);
    }
  }
  const int passed = expectSameVerdicts(pairs, static_cast<int>(pairs.a.size()));
  EXPECT_GT(passed, 0);
  EXPECT_LT(passed, static_cast<int>(pairs.a.size()));
}

// NaN and infinity in any field give the one-pair test's verdict too (a non-finite pose is
// the host's error, but the batch must not turn it into a different answer).
TEST(OrientationTestBatch, SameVerdictsForNonFiniteInput) {
  testing::Random rng(5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Pairs pairs;
  for (int field = 0; field < 8; ++field) {
    for (double bad : {nan, inf, -inf}) {
      CylinderInertial a = randomCylinder(rng, rng.unitVector());
      CylinderInertial b{a.center + 0.1 * rng.unitVector(), rng.unitVector(), 1.0, 0.5};
      double* fields[8] = {&a.center.x(), &a.center.y(), &a.axis.z(), &a.halfLength,
                           &a.radius,     &b.center.z(), &b.axis.x(), &b.radius};
      *fields[field] = bad;
      pairs.add(a, b);
    }
  }
  expectSameVerdicts(pairs, static_cast<int>(pairs.a.size()));
}

// Every count from 0 to 9: the full steps of four, and the last one to three pairs one at a time.
TEST(OrientationTestBatch, EveryCountUpToNineIncludingTheTail) {
  testing::Random rng(9);
  Pairs pairs;
  for (int i = 0; i < 9; ++i) {
    const CylinderInertial a = randomCylinder(rng, rng.unitVector());
    // Alternately near (passing) and far (rejected), so a shifted lane would show.
    const Vec3 offset = (i % 2 == 0 ? 0.05 : 20.0) * rng.unitVector();
    pairs.add(a, {a.center + offset, rng.unitVector(), 1.0, 0.5});
  }
  for (int count = 0; count <= 9; ++count) {
    const int passed = expectSameVerdicts(pairs, count);
    EXPECT_EQ(passed, (count + 1) / 2) << "count " << count;
  }
}

// Bounding spheres for prefilterBatch, beside the cylinders.
struct SphereColumns {
  std::vector<double> cx, cy, cz, radius;
  void push(const Vec3& c, double r) {
    cx.push_back(c.x());
    cy.push_back(c.y());
    cz.push_back(c.z());
    radius.push_back(r);
  }
  SphereArrays arrays() const { return {cx.data(), cy.data(), cz.data(), radius.data()}; }
};

struct PrefilterPairs {
  Pairs cylinders;
  std::vector<Vec3> centerA, centerB;
  std::vector<double> radiusA, radiusB;
  void add(const CylinderInertial& a, const Vec3& ca, double ra, const CylinderInertial& b,
           const Vec3& cb, double rb) {
    cylinders.add(a, b);
    centerA.push_back(ca), centerB.push_back(cb), radiusA.push_back(ra), radiusB.push_back(rb);
  }
};

// prefilterBatch over pairs [0, count) on both paths against relativeDistanceTest &&
// orientationTest; nothing written past `count`. Returns how many passed; `closeOut` counts
// those past [1]-[2] alone.
int expectSamePrefilterVerdicts(const PrefilterPairs& pairs, int count, int* closeOut = nullptr) {
  CylinderColumns a, b;
  SphereColumns sa, sb;
  for (int i = 0; i < count; ++i) {
    a.push(pairs.cylinders.a[i]);
    b.push(pairs.cylinders.b[i]);
    sa.push(pairs.centerA[i], pairs.radiusA[i]);
    sb.push(pairs.centerB[i], pairs.radiusB[i]);
  }
  int passed = 0, close = 0;
  for (BatchInstructions use : kEveryBatchPath) {
    std::vector<unsigned char> pass(static_cast<std::size_t>(count) + 8, 7);
    prefilterBatch(count, sa.arrays(), sb.arrays(), a.arrays(), b.arrays(), pass.data(), use);
    passed = close = 0;
    for (int i = 0; i < count; ++i) {
      const bool near = relativeDistanceTest(pairs.centerA[i], pairs.radiusA[i], pairs.centerB[i],
                                             pairs.radiusB[i]);
      const bool expected = near && orientationTest(pairs.cylinders.a[i], pairs.cylinders.b[i]);
      EXPECT_EQ(pass[i], expected ? 1 : 0)
          << "pair " << i << " (" << batchInstructionsName(use) << ")";
      passed += expected;
      close += near;
    }
    for (std::size_t i = count; i < pass.size(); ++i) EXPECT_EQ(pass[i], 7) << "past the end";
  }
  if (closeOut) *closeOut = close;
  return passed;
}

// Random pairs whose bounding spheres (centred off the cylinder's centre, as a mesh's are) are
// near touching, so that each of the four outcomes of the two stages is common, and every
// count from 0 to 9 of them; then pairs at the edge of [2] (reach = the rounded |R| and its
// neighbours) and non-finite input in each field: the two stages' joint verdict each time.
TEST(PrefilterBatch, SameVerdictsAsBothOnePairTests) {
  testing::Random rng(20261220);
  PrefilterPairs pairs;
  int bothOutcomes[2][2] = {{0, 0}, {0, 0}};
  for (int i = 0; i < 40000; ++i) {
    const CylinderInertial a = randomCylinder(rng, rng.unitVector());
    const CylinderInertial b{a.center + rng.inBall(3.0), rng.unitVector(), rng.uniform(0.01, 2.0),
                             rng.uniform(0.01, 1.0)};
    const Vec3 ca = a.center + rng.inBall(0.2), cb = b.center + rng.inBall(0.2);
    const double ra = rng.uniform(0.5, 2.0), rb = rng.uniform(0.5, 2.0);
    pairs.add(a, ca, ra, b, cb, rb);
    ++bothOutcomes[relativeDistanceTest(ca, ra, cb, rb)][orientationTest(a, b)];
  }
  for (const auto& row : bothOutcomes)
    for (int n : row) EXPECT_GT(n, 1000);  // every combination of the two stages is common
  const int randomCount = static_cast<int>(pairs.centerA.size());
  for (int count = 0; count <= 9; ++count) expectSamePrefilterVerdicts(pairs, count);
  int close = 0;
  const int passed = expectSamePrefilterVerdicts(pairs, randomCount, &close);
  EXPECT_GT(passed, 2000);
  EXPECT_LT(passed, close - 2000);  // the orientation stage rejects some that [2] passes

  // At the edge of [2], with cylinders that overlap (so the sphere stage decides).
  for (int k = 0; k < 2000; ++k) {
    const CylinderInertial a = randomCylinder(rng, rng.unitVector());
    const CylinderInertial b{a.center, rng.unitVector(), 1.0, 0.5};
    const Vec3 ca = rng.inBox(10.0), cb = ca + rng.inBall(3.0);
    const double distance = std::sqrt((ca - cb).squaredNorm());
    for (double reach : {std::nextafter(distance, 0.0), distance, std::nextafter(distance, 1e300)})
      pairs.add(a, ca, 0.5 * reach, b, cb, 0.5 * reach);
  }
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (int field = 0; field < 6; ++field)
    for (double x : bad) {
      CylinderInertial a = randomCylinder(rng, rng.unitVector());
      CylinderInertial b{a.center + 0.1 * rng.unitVector(), rng.unitVector(), 1.0, 0.5};
      Vec3 ca = a.center, cb = b.center;
      double ra = 2.0, rb = 2.0;
      double* fields[6] = {&ca.x(), &ra, &cb.z(), &rb, &a.axis.y(), &b.center.x()};
      *fields[field] = x;
      pairs.add(a, ca, ra, b, cb, rb);
    }
  expectSamePrefilterVerdicts(pairs, static_cast<int>(pairs.centerA.size()));
}

}  // namespace
}  // namespace scatter
