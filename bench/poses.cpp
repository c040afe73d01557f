#include "bench/poses.h"

#include <cmath>

#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"
#include "geometry/revolution_profile.h"

namespace scatter::bench {

const std::shared_ptr<const Shape>& cylinderShapePtr() {
  static const std::shared_ptr<const Shape> shape = [] {
    RevolutionProfile profile{{{-0.5 * kLength, kRadius}, {0.5 * kLength, kRadius}}};
    return makeChainShape(chainFromProfile(profile, kSpheres).chain);
  }();
  return shape;
}

Mat3 randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  Quat q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));  // uniform on SO(3) once normalised
  q.normalize();
  return q.toRotationMatrix();
}

namespace {

Vec3 randomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  Vec3 d(gauss(rng), gauss(rng), gauss(rng));
  return d / d.norm();
}

bool passesPrefilters(const PosePair& p) {
  const Shape& s = cylinderShape();
  const Vec3 ca = p.a.position + p.a.rotation * s.boundingSphere.centerBody;
  const Vec3 cb = p.b.position + p.b.rotation * s.boundingSphere.centerBody;
  return relativeDistanceTest(ca, s.boundingSphere.radius, cb, s.boundingSphere.radius) &&
         orientationTest(placedCylinder(p.a), placedCylinder(p.b));
}

bool touches(const PosePair& p) {
  return chainContactAllPairs(placedChain(p.a), placedChain(p.b)).has_value();
}

}  // namespace

std::vector<PosePair> overlappingSpherePairs(int count, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double reach = 2.0 * cylinderShape().boundingSphere.radius;
  std::vector<PosePair> pairs(count);
  for (PosePair& p : pairs) {
    p.a.rotation = randomRotation(rng);
    p.b.rotation = randomRotation(rng);
    p.b.position = reach * std::cbrt(unit(rng)) * randomDirection(rng);
  }
  return pairs;
}

std::vector<PosePair> nearContactPairs(int count, double spread, int touching,
                                       std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset(-spread, spread);
  const double reach = 2.0 * cylinderShape().boundingSphere.radius;
  std::vector<PosePair> pairs;
  pairs.reserve(count);
  while (static_cast<int>(pairs.size()) < count) {
    PosePair p;
    p.a.rotation = randomRotation(rng);
    p.b.rotation = randomRotation(rng);
    const Vec3 direction = randomDirection(rng);
    double lo = 0.0, hi = reach;  // touching at lo (coincident c.g.s), apart at hi
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      p.b.position = mid * direction;
      (touches(p) ? lo : hi) = mid;
    }
    p.b.position = hi * (1.0 + offset(rng)) * direction;
    if (!passesPrefilters(p)) continue;
    if (touching >= 0 && touches(p) != (touching == 1)) continue;
    pairs.push_back(p);
  }
  return pairs;
}

CylinderInertial placedCylinder(const Pose& pose) {
  return placeCylinder(cylinderShape().boundingCylinder, pose.position, pose.rotation);
}

ChainPlacement placedChain(const Pose& pose) {
  return {&cylinderShape().chain, pose.position, pose.axis()};
}

double touchingFraction(const std::vector<PosePair>& pairs) {
  int n = 0;
  for (const PosePair& p : pairs) n += touches(p) ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(pairs.size());
}

}  // namespace scatter::bench
