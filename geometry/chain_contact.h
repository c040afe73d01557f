// Stage 3 of the decision hierarchy for two sphere chains: the paper's element test
// (model.md [8]-[11]) over every sphere pair, with the averaged contact.
//
// Contract: inertial frame. A chain is placed by its body origin (the c.g.) and its unit
// axis a = b^T e_x [3]. When one or more sphere pairs touch, the contact point is the average
// of their points [10] and the normal the average of their normals [11], renormalised; if
// those normals cancel (the average is shorter than 1e-9 per pair), the normal of the deepest
// pair is used. Depth is the largest pair overlap. Coincident sphere centres use
// chainFallbackNormal. Touching counts as contact.
#pragma once

#include <optional>

#include "geometry/sphere_chain.h"
#include "geometry/sphere_pair_contact.h"
#include "geometry/tolerances.h"
#include "geometry/types.h"

namespace scatter {

struct ChainPlacement {
  const SphereChain* chain = nullptr;
  Vec3 origin = Vec3::Zero();  // body origin (c.g.), inertial
  Vec3 axis = Vec3::UnitX();   // body x axis, inertial, unit
};

struct ElementContact {
  Vec3 point = Vec3::Zero();
  Vec3 pointFromB = Vec3::Zero();  // point - B's placement origin, formed without it
  Vec3 normal = Vec3::UnitZ();  // unit, B's outward normal, B towards A
  double depth = 0.0;
  int touchingPairs = 0;
};

// Fallback for coincident sphere centres: the direction from B's c.g. to A's c.g. when those
// differ by more than kCoincidentCenters of `lengthScale`; otherwise the bodies are concentric,
// no direction is preferred, and the inertial +z axis is taken (the impulse law [36] then acts
// only if the bodies approach along it).
Vec3 chainFallbackNormal(const Vec3& originA, const Vec3& originB, double lengthScale);

namespace chain_detail {

inline double lengthScale(const ChainPlacement& a, const ChainPlacement& b) {
  return a.chain->maxRadius + b.chain->maxRadius;
}

// chainFallbackNormal costs a square root and a division, and only coincident sphere centres
// use it: computed on first need. spherePairContact takes the fallback when |R| is at most
// kCoincidentCenters of the summed radii; asking for it from twice that (in |R|^2, which
// rounds differently from |R|) on means the value is always there when it is used.
class LazyFallback {
 public:
  LazyFallback(const Vec3& originA, const Vec3& originB, double scale)
      : originA_(originA), originB_(originB), scale_(scale) {}
  const Vec3& get(const Vec3& separation, double radiusSum) {
    const double near = 2.0 * tolerance::kCoincidentCenters * radiusSum;
    if (!ready_ && separation.squaredNorm() <= near * near) {
      normal_ = chainFallbackNormal(originA_, originB_, scale_);
      ready_ = true;
    }
    return normal_;  // +z until computed: unused then, as |R| is above the threshold
  }

 private:
  const Vec3& originA_;
  const Vec3& originB_;
  double scale_;
  Vec3 normal_ = Vec3::UnitZ();
  bool ready_ = false;
};

}  // namespace chain_detail

// One sphere each (spheres, the commonest bodies of a large scene): the one pair of [8]-[11],
// by the operations of the all-pairs loop's average of one pair (so the same bits), without
// the axial frame and the culls. chainContact takes it for two one-sphere chains; the
// collision service's pass 2 calls it for two centred spheres, inline.
inline std::optional<ElementContact> singleSpheresContact(const ChainPlacement& a,
                                                          const ChainPlacement& b) {
  const Vec3 d = a.origin - b.origin;
  const Vec3 centerA = d + a.chain->x[0] * a.axis;  // relative to B's c.g.
  const Vec3 centerB = b.chain->x[0] * b.axis;
  const double ra = a.chain->radius[0], rb = b.chain->radius[0];
  const Vec3 separation = centerA - centerB;
  const double reach = ra + rb;
  if (separation.squaredNorm() > reach * reach) return std::nullopt;  // [9]
  chain_detail::LazyFallback fallback{a.origin, b.origin, chain_detail::lengthScale(a, b)};
  const SpherePairContact pair =
      spherePairContact(centerA, ra, centerB, rb, fallback.get(separation, reach));
  // The average of one pair (ContactAverage): its sums start at +0, hence the additions.
  ElementContact contact;
  contact.pointFromB = Vec3::Zero() + pair.point;
  contact.normal = Vec3::Zero() + pair.normal;
  contact.point = b.origin + contact.pointFromB;
  contact.depth = pair.depth;
  contact.touchingPairs = 1;
  return contact;
}

// The pruned element test: B's spheres are placed in A's axial frame once, those farther from
// A's axis than they could reach are dropped, and the rest are compared only with A's spheres
// in their axial window. Same answer as chainContactAllPairs up to rounding.
std::optional<ElementContact> chainContact(const ChainPlacement& a, const ChainPlacement& b);

// The plain all-pairs loop, [8]-[11] written as in the paper: the oracle for tests and the
// baseline for bench/.
std::optional<ElementContact> chainContactAllPairs(const ChainPlacement& a,
                                                   const ChainPlacement& b);

}  // namespace scatter
