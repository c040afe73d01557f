// The element test for two sphere chains (model.md [8]-[11]): the contact is the average of the
// touching pairs' points [10] and normals [11] (renormalised), the normal points from B to A,
// coincident centres use chainFallbackNormal, and nothing is ever NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "geometry/chain_contact.h"
#include "geometry/sphere_pair_contact.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

// Five spheres of radius 0.1 at spacing 0.1 along x, centred on the origin.
SphereChain rod() {
  std::vector<ChainSphere> s;
  for (int k = -2; k <= 2; ++k) s.push_back({0.1 * k, 0.1});
  return makeSphereChain(s);
}

// Both implementations, which must agree here.
std::optional<ElementContact> both(const ChainPlacement& a, const ChainPlacement& b) {
  const auto pruned = chainContact(a, b);
  const auto brute = chainContactAllPairs(a, b);
  EXPECT_EQ(pruned.has_value(), brute.has_value());
  if (pruned && brute) {
    EXPECT_LE((pruned->point - brute->point).norm(), 1e-15);
    EXPECT_LE((pruned->normal - brute->normal).norm(), 1e-15);
    EXPECT_EQ(pruned->touchingPairs, brute->touchingPairs);
    EXPECT_EQ(pruned->depth, brute->depth);
  }
  return pruned;
}

TEST(ChainFallbackNormal, DirectionFromBToAOrPlusZWhenConcentric) {
  EXPECT_LE((chainFallbackNormal(Vec3(0, 3, 4), Vec3::Zero(), 1.0) - Vec3(0, 0.6, 0.8)).norm(), 1e-16);
  EXPECT_LE((chainFallbackNormal(Vec3::Zero(), Vec3(0, 3, 4), 1.0) + Vec3(0, 0.6, 0.8)).norm(), 1e-16);
  EXPECT_EQ(chainFallbackNormal(Vec3(1, 2, 3), Vec3(1, 2, 3), 1.0), Vec3::UnitZ());
  EXPECT_EQ(chainFallbackNormal(Vec3(1e-14, 0, 0), Vec3::Zero(), 1.0), Vec3::UnitZ());  // below 1e-12 of the scale
  EXPECT_EQ(chainFallbackNormal(Vec3(1e-11, 0, 0), Vec3::Zero(), 1.0), Vec3::UnitX());
}

// Two parallel chains side by side, overlapping by 0.01: the five facing pairs touch, the
// average point is midway between the axes, the normal perpendicular to them, B towards A.
TEST(ChainContact, ParallelChainsSideBySideAverageMidwayAndPerpendicular) {
  const SphereChain chain = rod();
  for (const Vec3& axisB : {Vec3(Vec3::UnitX()), Vec3(-Vec3::UnitX())}) {  // parallel, antiparallel
    const ChainPlacement a{&chain, Vec3(0.3, 0.19, -0.2), Vec3::UnitX()};
    const ChainPlacement b{&chain, Vec3(0.3, 0.0, -0.2), axisB};
    const auto c = both(a, b);
    ASSERT_TRUE(c);
    EXPECT_EQ(c->touchingPairs, 5);  // diagonal neighbours are sqrt(0.01 + 0.0361) > 0.2 apart
    EXPECT_NEAR(c->depth, 0.01, 1e-15);
    EXPECT_LE((c->point - Vec3(0.3, 0.095, -0.2)).norm(), 1e-15);
    EXPECT_LE((c->normal - Vec3(0, 1, 0)).norm(), 1e-15);
    // Swapped roles: the normal flips, the point stays.
    const auto s = both(b, a);
    ASSERT_TRUE(s);
    EXPECT_LE((s->normal - Vec3(0, -1, 0)).norm(), 1e-15);
    EXPECT_LE((s->point - c->point).norm(), 1e-15);
  }
}

// Crossing chains (perpendicular, skew) overlapping at the middle: by symmetry the averaged
// point lies on the common perpendicular midway, and the normal along it.
TEST(ChainContact, PerpendicularCrossingChainsSymmetric) {
  const SphereChain chain = rod();
  const ChainPlacement a{&chain, Vec3(0, 0, 0.15), Vec3::UnitX()};
  const ChainPlacement b{&chain, Vec3::Zero(), Vec3::UnitY()};
  const auto c = both(a, b);
  ASSERT_TRUE(c);
  // Pairs (k, l) touch when 0.01 (k^2 + l^2) + 0.0225 <= 0.04: the centre pair and its four
  // neighbours (one step in k or l).
  EXPECT_EQ(c->touchingPairs, 5);
  EXPECT_LE(std::abs(c->point.x()), 1e-15);
  EXPECT_LE(std::abs(c->point.y()), 1e-15);
  EXPECT_GT(c->point.z(), 0.0);
  EXPECT_LT(c->point.z(), 0.15);
  EXPECT_LE((c->normal - Vec3::UnitZ()).norm(), 1e-15);
}

// The averaged contact is exactly the mean of the touching pairs' [10] and [11].
TEST(ChainContact, AverageOfTouchingPairs) {
  testing::Random rng(1001);
  const SphereChain a = makeSphereChain({{-0.3, 0.1}, {-0.1, 0.15}, {0.15, 0.12}, {0.35, 0.06}});
  const SphereChain b = makeSphereChain({{-0.2, 0.08}, {0.0, 0.11}, {0.2, 0.09}});
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const ChainPlacement pa{&a, rng.inBox(0.5), rng.unitVector()};
    const ChainPlacement pb{&b, rng.inBox(0.5), rng.unitVector()};
    const Vec3 fallback = chainFallbackNormal(pa.origin, pb.origin, a.maxRadius + b.maxRadius);
    Vec3 pointSum = Vec3::Zero(), normalSum = Vec3::Zero();
    double deepest = -1.0, minMargin = 1e300;
    int count = 0;
    for (int k = 0; k < a.size(); ++k)
      for (int l = 0; l < b.size(); ++l) {
        const Vec3 ca = pa.origin + a.x[k] * pa.axis, cb = pb.origin + b.x[l] * pb.axis;
        minMargin = std::min(minMargin, std::abs((ca - cb).norm() - a.radius[k] - b.radius[l]));
        const SpherePairContact p = spherePairContact(ca, a.radius[k], cb, b.radius[l], fallback);
        if (!p.touching) continue;
        pointSum += p.point;
        normalSum += p.normal;
        deepest = std::max(deepest, p.depth);
        ++count;
      }
    const auto c = chainContact(pa, pb);
    ASSERT_TRUE(!c || (c->point.allFinite() && c->normal.allFinite())) << "NaN at case " << i;
    if (minMargin < 1e-12) continue;  // grazing: either answer is right
    ASSERT_EQ(c.has_value(), count > 0) << i;
    if (!c) continue;
    ++checked;
    ASSERT_EQ(c->touchingPairs, count);
    ASSERT_NEAR(c->depth, deepest, 1e-15);  // chainContact rounds centres relative to B
    ASSERT_LE((c->point - pointSum / count).norm(), 1e-14);
    ASSERT_NEAR(c->normal.norm(), 1.0, 1e-15);
    if (normalSum.norm() > 1e-6) ASSERT_LE((c->normal - normalSum.normalized()).norm(), 1e-13);
    // The normal points from B to A on the whole: A lies on its positive side.
    ASSERT_GT((normalSum / count).dot(c->normal), 0.0);
  }
  EXPECT_GT(checked, 2000);
}

// When the touching pairs' normals cancel, the deepest pair's normal is used: a sphere A
// centred between two spheres of B.
TEST(ChainContact, CancellingNormalsUseTheDeepestPair) {
  const SphereChain a = makeSingleSphere(0.05);
  const SphereChain b = makeSphereChain({{-0.1, 0.15}, {0.1, 0.15}});
  const auto c = both({&a, Vec3::Zero(), Vec3::UnitX()}, {&b, Vec3::Zero(), Vec3::UnitX()});
  ASSERT_TRUE(c);
  EXPECT_EQ(c->touchingPairs, 2);
  EXPECT_TRUE(c->normal.allFinite());
  EXPECT_NEAR(c->normal.norm(), 1.0, 1e-15);
  EXPECT_NEAR(std::abs(c->normal.x()), 1.0, 1e-15);  // one of the two pair normals, +-x
  EXPECT_NEAR(c->depth, 0.1, 1e-15);
  EXPECT_LE(c->point.norm(), 1e-15);  // the two pair points average to the middle
}

// Identical chains at the same pose: every pair k = k has coincident centres. The bodies are
// concentric, the fallback is +z, and the contact is finite.
TEST(ChainContact, ConcentricIdenticalChainsAreFinite) {
  const SphereChain chain = rod();
  const auto c = both({&chain, Vec3(1, 2, 3), Vec3::UnitY()}, {&chain, Vec3(1, 2, 3), Vec3::UnitY()});
  ASSERT_TRUE(c);
  EXPECT_TRUE(c->point.allFinite());
  EXPECT_TRUE(c->normal.allFinite());
  // The off-diagonal pairs' normals (+-y) cancel; the five coincident pairs give +z.
  EXPECT_LE((c->normal - Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR(c->depth, 0.2, 1e-15);
  // Offset c.g.s: the fallback is the direction from B's c.g. to A's.
  const SphereChain single = makeSingleSphere(0.1);
  const SphereChain shifted = makeSphereChain({{0.5, 0.1}});  // sphere 0.5 m down A's axis
  const auto d = both({&shifted, Vec3(-0.5, 0, 0), Vec3::UnitX()}, {&single, Vec3::Zero(), Vec3::UnitX()});
  ASSERT_TRUE(d);
  EXPECT_LE((d->normal - Vec3(-1, 0, 0)).norm(), 1e-15);
}

TEST(ChainContact, ApartGivesNothingTouchingExactlyCounts) {
  // Binary-exact rod: radius 0.125, centres at -0.25 .. 0.25 step 0.125.
  std::vector<ChainSphere> s;
  for (int k = -2; k <= 2; ++k) s.push_back({0.125 * k, 0.125});
  const SphereChain chain = makeSphereChain(s);
  EXPECT_FALSE(both({&chain, Vec3(0, std::nextafter(0.25, 1.0), 0), Vec3::UnitX()}, {&chain, Vec3::Zero(), Vec3::UnitX()}));
  EXPECT_FALSE(both({&chain, Vec3(std::nextafter(0.75, 1.0), 0, 0), Vec3::UnitX()}, {&chain, Vec3::Zero(), Vec3::UnitX()}));
  // End to end, touching exactly: A's first sphere at 0.5, B's last at 0.25.
  const auto t = both({&chain, Vec3(0.75, 0, 0), Vec3::UnitX()}, {&chain, Vec3::Zero(), Vec3::UnitX()});
  ASSERT_TRUE(t);
  EXPECT_EQ(t->touchingPairs, 1);
  EXPECT_EQ(t->depth, 0.0);
  EXPECT_EQ(t->normal, Vec3::UnitX());
  EXPECT_EQ(t->point, Vec3(0.375, 0, 0));
  // Side by side, touching exactly: the five facing pairs.
  const auto side = both({&chain, Vec3(0, 0, 0.25), Vec3::UnitX()}, {&chain, Vec3::Zero(), -Vec3::UnitX()});
  ASSERT_TRUE(side);
  EXPECT_EQ(side->touchingPairs, 5);
  EXPECT_EQ(side->depth, 0.0);
  EXPECT_EQ(side->normal, Vec3::UnitZ());
}

// Two single spheres take chainContact's shortcut: the same bits as the all-pairs loop, over
// random sizes, offsets (off-centre spheres on tilted axes included), touching at the last bit
// and coincident centres (the fallback normal).
TEST(ChainContact, SingleSpheresShortcutIsTheAllPairsLoopBitForBit) {
  testing::Random random(515);
  int touching = 0, coincident = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const double ra = random.uniform(1e-3, 1.0), rb = random.uniform(1e-3, 1.0);
    const SphereChain a = makeSphereChain({{trial % 3 == 0 ? random.uniform(-1, 1) : 0.0, ra}});
    const SphereChain b = makeSphereChain({{trial % 5 == 0 ? random.uniform(-1, 1) : 0.0, rb}});
    const Vec3 originB = random.inBox(1e3);
    Vec3 offset = random.inBall(1.2 * (ra + rb));
    if (trial % 7 == 0) offset = offset.normalized() * (ra + rb);  // touching, to rounding
    if (trial % 11 == 0) offset = Vec3::Zero();                     // concentric bodies
    const ChainPlacement pa{&a, originB + offset, trial % 2 ? random.unitVector() : Vec3::UnitX()};
    const ChainPlacement pb{&b, originB, trial % 3 ? random.unitVector() : Vec3::UnitX()};
    const auto fast = chainContact(pa, pb);
    const auto brute = chainContactAllPairs(pa, pb);
    ASSERT_EQ(fast.has_value(), brute.has_value()) << trial;
    if (!fast) continue;
    ++touching;
    coincident += offset.isZero(0.0) && a.x[0] == 0.0 && b.x[0] == 0.0;
    EXPECT_EQ(fast->point, brute->point) << trial;
    EXPECT_EQ(fast->pointFromB, brute->pointFromB) << trial;
    EXPECT_EQ(fast->normal, brute->normal) << trial;
    EXPECT_EQ(fast->depth, brute->depth) << trial;
    EXPECT_EQ(fast->touchingPairs, 1) << trial;
    EXPECT_TRUE(fast->normal.allFinite()) << trial;
  }
  EXPECT_GT(touching, 1000);
  EXPECT_GT(coincident, 10);
}

}  // namespace
}  // namespace scatter
