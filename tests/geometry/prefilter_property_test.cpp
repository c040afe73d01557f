// Property test of the decision hierarchy (model.md section 1): the two prefilters, the
// relative distance test [1]-[2] on boundingSphere and the orientation test [3]-[7] on
// boundingCylinder placed with placeCylinder, never reject a pair whose sphere chains touch by
// the brute-force all-pairs element test [8]-[9] (chainContactAllPairs). Also: the pruned
// element test chainContact gives the all-pairs answer [10]-[11] away from exact grazing.
// Reports the false-positive rate of each stage (pairs passed that do not touch / passed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "geometry/bounding_volumes.h"
#include "geometry/chain_contact.h"
#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"
#include "geometry/revolution_profile.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

// An ogive-cylinder-boattail profile like the paper's Fig. 2 submunition, 1 m long.
RevolutionProfile ogiveProfile() {
  RevolutionProfile p;
  const double noseLength = 0.3, radius = 0.1;
  // Tangent ogive of the nose: circle of radius (R^2 + L^2) / (2R) tangent to the cylinder.
  const double rho = (radius * radius + noseLength * noseLength) / (2.0 * radius);
  for (int i = 0; i <= 8; ++i) {
    const double x = noseLength * i / 8.0;
    const double dx = noseLength - x;
    p.points.push_back({x, std::sqrt(rho * rho - dx * dx) + radius - rho});
  }
  p.points.push_back({0.8, radius});
  p.points.push_back({1.0, 0.075});
  return p;
}

// Chain with its origin moved to its centroid (the c.g. of a uniform body), as a body frame.
SphereChain centred(const SphereChain& chain) {
  const double cg = chainMassProperties(chain).centroidX;
  std::vector<ChainSphere> spheres;
  for (int k = 0; k < chain.size(); ++k) spheres.push_back({chain.x[k] - cg, chain.radius[k]});
  return makeSphereChain(spheres);
}

struct TestShape {
  std::string name;
  SphereChain chain;
  BoundingSphere sphere;
  BoundingCylinder cylinder;
};

std::vector<TestShape> shapes() {
  std::vector<std::pair<std::string, SphereChain>> chains = {
      {"ogive12", centred(chainFromProfile(ogiveProfile(), 12).chain)},
      {"sphere", makeSingleSphere(0.12)},
      {"offCentreSphere", makeSphereChain({{0.07, 0.05}})},
      {"rod6", makeSphereChain({{-0.2, 0.04}, {-0.12, 0.04}, {-0.04, 0.04}, {0.04, 0.04},
                                {0.12, 0.04}, {0.2, 0.04}})},
      {"taper4", makeSphereChain({{-0.15, 0.03}, {-0.05, 0.06}, {0.08, 0.09}, {0.16, 0.05}})},
      {"dumbbell", makeSphereChain({{-0.25, 0.06}, {0.25, 0.06}})},  // spheres apart
  };
  std::vector<TestShape> out;
  for (auto& [name, chain] : chains)
    out.push_back({name, chain, boundingSphere(chain), boundingCylinder(chain)});
  return out;
}

struct Pose {
  Vec3 origin;
  Mat3 rotation;  // b^T
};

struct StageStats {
  long pairs = 0, touching = 0;
  long passedSphere = 0, passedSphereNotTouching = 0;
  long passedCylinder = 0, passedCylinderNotTouching = 0;  // stage 2 alone
  long passedBoth = 0, passedBothNotTouching = 0;          // the hierarchy: 1 then 2
  void add(bool s1, bool s2, bool touch) {
    ++pairs;
    touching += touch;
    passedSphere += s1;
    passedSphereNotTouching += s1 && !touch;
    passedCylinder += s2;
    passedCylinderNotTouching += s2 && !touch;
    passedBoth += s1 && s2;
    passedBothNotTouching += s1 && s2 && !touch;
  }
  static double rate(long bad, long all) { return all ? static_cast<double>(bad) / all : 0.0; }
  std::string line(const std::string& label) const {
    std::ostringstream s;
    s << std::fixed << std::setprecision(4) << label << ": pairs " << pairs << ", touching "
      << touching << "; FP rate relativeDistance " << rate(passedSphereNotTouching, passedSphere)
      << " (" << passedSphere << " passed), orientation alone "
      << rate(passedCylinderNotTouching, passedCylinder) << " (" << passedCylinder
      << " passed), orientation after relativeDistance "
      << rate(passedBothNotTouching, passedBoth) << " (" << passedBoth << " passed)";
    return s.str();
  }
};

std::string describe(const TestShape& a, const Pose& pa, const TestShape& b, const Pose& pb) {
  std::ostringstream s;
  s << std::setprecision(17) << a.name << " at " << pa.origin.transpose() << " axis "
    << pa.rotation.col(0).transpose() << " / " << b.name << " at " << pb.origin.transpose()
    << " axis " << pb.rotation.col(0).transpose();
  return s.str();
}

TEST(PrefilterProperty, PrefiltersNeverRejectTouchingChainsAndPrunedEqualsAllPairs) {
  const std::vector<TestShape> all = shapes();
  testing::Random rng(19870301);
  const int cases = 300000;
  StageStats stats, ogiveStats, sphereStats;
  long grazing = 0, compared = 0, illConditionedNormal = 0;
  for (int i = 0; i < cases; ++i) {
    const TestShape& a = all[rng.integer(0, static_cast<int>(all.size()) - 1)];
    const TestShape& b = all[rng.integer(0, static_cast<int>(all.size()) - 1)];
    Pose pa{rng.inBox(2.0), rng.rotation().toRotationMatrix()};
    Pose pb{Vec3::Zero(), rng.rotation().toRotationMatrix()};
    // Degenerate relative orientations on purpose: parallel, antiparallel, perpendicular.
    switch (rng.integer(0, 9)) {
      case 0: pb.rotation = pa.rotation; break;
      case 1: pb.rotation = pa.rotation * Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()).toRotationMatrix(); break;
      case 2: pb.rotation = pa.rotation * Eigen::AngleAxisd(std::numbers::pi / 2, rng.unitVector()).toRotationMatrix(); break;
      default: break;
    }
    const double reach = a.sphere.radius + b.sphere.radius;
    const int mode = rng.integer(0, 10);
    if (mode == 10) {  // end to end on a common axis, the end spheres exactly touching: the
                       // bounding spheres and cylinders then touch exactly too (rounding decides)
      const bool anti = rng.integer(0, 1) == 1;
      pb.rotation = anti ? Mat3(pa.rotation * Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()).toRotationMatrix())
                         : pa.rotation;
      auto end = [](const SphereChain& c, bool front) {
        int best = 0;
        for (int k = 1; k < c.size(); ++k)
          if (front ? c.x[k] + c.radius[k] > c.x[best] + c.radius[best]
                    : c.x[k] - c.radius[k] < c.x[best] - c.radius[best])
            best = k;
        return best;
      };
      const int k = end(a.chain, true), l = end(b.chain, anti);
      const Vec3 axisA = pa.rotation.col(0);
      const Vec3 centerL = pa.origin + a.chain.x[k] * axisA + (a.chain.radius[k] + b.chain.radius[l]) * axisA;
      pb.origin = centerL - b.chain.x[l] * pb.rotation.col(0);
    } else if (mode < 5) {  // bounding spheres around each other: a good fraction overlap
      const Vec3 centerB = pa.origin + pa.rotation * a.sphere.centerBody + rng.inBall(1.1 * reach);
      pb.origin = centerB - pb.rotation * b.sphere.centerBody;
    } else if (mode < 8) {  // sphere k of A exactly touches sphere l of B: grazing by rounding
      const int k = rng.integer(0, a.chain.size() - 1), l = rng.integer(0, b.chain.size() - 1);
      const Vec3 centerK = pa.origin + a.chain.x[k] * pa.rotation.col(0);
      const Vec3 centerL = centerK - (a.chain.radius[k] + b.chain.radius[l]) * rng.unitVector();
      pb.origin = centerL - b.chain.x[l] * pb.rotation.col(0);
    } else {  // wider: mostly apart
      const Vec3 centerB = pa.origin + pa.rotation * a.sphere.centerBody + rng.inBall(2.0 * reach);
      pb.origin = centerB - pb.rotation * b.sphere.centerBody;
    }

    const bool s1 = relativeDistanceTest(pa.origin + pa.rotation * a.sphere.centerBody,
                                         a.sphere.radius,
                                         pb.origin + pb.rotation * b.sphere.centerBody,
                                         b.sphere.radius);
    const bool s2 = orientationTest(placeCylinder(a.cylinder, pa.origin, pa.rotation),
                                    placeCylinder(b.cylinder, pb.origin, pb.rotation));
    const ChainPlacement ca{&a.chain, pa.origin, pa.rotation.col(0)};
    const ChainPlacement cb{&b.chain, pb.origin, pb.rotation.col(0)};
    const auto brute = chainContactAllPairs(ca, cb);
    const auto pruned = chainContact(ca, cb);
    const bool touch = brute.has_value();

    // The property: a touching pair passes both prefilters.
    if (touch || pruned) {
      ASSERT_TRUE(s1) << "relativeDistanceTest rejected a touching pair, case " << i << ": "
                      << describe(a, pa, b, pb);
      ASSERT_TRUE(s2) << "orientationTest rejected a touching pair, case " << i << ": "
                      << describe(a, pa, b, pb);
    }
    stats.add(s1, s2, touch);
    if (a.name == "ogive12" && b.name == "ogive12") ogiveStats.add(s1, s2, touch);
    if (a.name == "sphere" && b.name == "sphere") sphereStats.add(s1, s2, touch);

    // Pruned against all pairs, except where some pair is within 1e-9 of touching (rounding
    // of the two loops may then decide either way) or the averaged normal is ill-conditioned.
    const double size = a.sphere.radius + b.sphere.radius;
    double margin = 1e300;
    Vec3 normalSum = Vec3::Zero();
    for (int k = 0; k < a.chain.size(); ++k)
      for (int l = 0; l < b.chain.size(); ++l) {
        const Vec3 r = (ca.origin + a.chain.x[k] * ca.axis) - (cb.origin + b.chain.x[l] * cb.axis);
        const double gap = r.norm() - (a.chain.radius[k] + b.chain.radius[l]);
        margin = std::min(margin, std::abs(gap));
        if (gap <= 0.0) normalSum += r / r.norm();
      }
    if (margin < 1e-9 * size) {
      ++grazing;
      continue;
    }
    ++compared;
    ASSERT_EQ(pruned.has_value(), touch) << "case " << i << ": " << describe(a, pa, b, pb);
    if (!touch) continue;
    ASSERT_EQ(pruned->touchingPairs, brute->touchingPairs) << "case " << i;
    ASSERT_LE((pruned->point - brute->point).norm(), 1e-12 * size) << "case " << i;
    ASSERT_NEAR(pruned->depth, brute->depth, 1e-14 * size) << "case " << i;
    ASSERT_NEAR(pruned->normal.norm(), 1.0, 1e-14);
    if (normalSum.norm() < 1e-6 * brute->touchingPairs) {
      ++illConditionedNormal;
      continue;
    }
    ASSERT_LE((pruned->normal - brute->normal).norm(), 1e-12) << "case " << i;
  }

  // The sampling exercised what it claims to.
  EXPECT_GT(stats.touching, cases / 5);
  EXPECT_GT(stats.passedSphere - stats.touching, cases / 10);
  EXPECT_GT(grazing, cases / 20);
  EXPECT_GT(compared, cases / 2);

  const std::string overall = stats.line("all shapes"), ogive = ogiveStats.line("ogive12 x ogive12"),
                    spheres = sphereStats.line("sphere x sphere");
  std::cout << overall << "\n" << ogive << "\n" << spheres << "\n"
            << "pruned vs all-pairs: compared " << compared << ", skipped as grazing " << grazing
            << ", ill-conditioned normal " << illConditionedNormal << "\n";
  RecordProperty("fp_rate_relative_distance",
                 std::to_string(StageStats::rate(stats.passedSphereNotTouching, stats.passedSphere)));
  RecordProperty("fp_rate_orientation_alone",
                 std::to_string(StageStats::rate(stats.passedCylinderNotTouching, stats.passedCylinder)));
  RecordProperty("fp_rate_after_both",
                 std::to_string(StageStats::rate(stats.passedBothNotTouching, stats.passedBoth)));
  RecordProperty("fp_rate_after_both_ogive",
                 std::to_string(StageStats::rate(ogiveStats.passedBothNotTouching, ogiveStats.passedBoth)));
  RecordProperty("pairs", static_cast<int>(stats.pairs));
}

}  // namespace
}  // namespace scatter
