// The element test for one sphere pair, model.md [8]-[11].
//
// Contract: inertial frame. Sphere k of A at centerA, sphere l of B at centerB. Touching
// (|R| == rho_A + rho_B) counts as contact with depth 0. The normal is B's outward normal,
// pointing from B towards A [11]. Where the centres coincide (|R| below kCoincidentCenters of
// the summed radii) R/|R| is undefined and `fallbackNormal` (unit, chosen by the caller from
// the bodies, see chain_contact.h) is used instead: never a NaN.
#pragma once

#include <cmath>

#include "geometry/tolerances.h"
#include "geometry/types.h"

namespace scatter {

struct SpherePairContact {
  bool touching = false;
  Vec3 point = Vec3::Zero();   // middle of the overlap on the line of centres [10]
  Vec3 normal = Vec3::Zero();  // unit, B towards A [11]
  double depth = 0.0;          // delta = rho_A + rho_B - |R|
};

inline SpherePairContact spherePairContact(const Vec3& centerA, double radiusA,
                                           const Vec3& centerB, double radiusB,
                                           const Vec3& fallbackNormal) {
  SpherePairContact c;
  const Vec3 separation = centerA - centerB;  // R [8]
  const double reach = radiusA + radiusB;
  const double distance2 = separation.squaredNorm();
  if (distance2 > reach * reach) return c;  // [9]
  c.touching = true;
  const double distance = std::sqrt(distance2);
  c.depth = reach - distance;
  c.normal = distance > tolerance::kCoincidentCenters * reach ? Vec3(separation / distance)
                                                              : fallbackNormal;
  c.point = centerB + (radiusB - 0.5 * c.depth) * c.normal;  // [10]
  return c;
}

}  // namespace scatter
