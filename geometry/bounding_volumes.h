// Bounding sphere and bounding cylinder of a body (model.md section 1, stages 1 and 2), in
// body axes, and their inertial placement for a pose.
#pragma once

#include "geometry/sphere_chain.h"
#include "geometry/types.h"

namespace scatter {

struct BoundingSphere {
  Vec3 centerBody = Vec3::Zero();
  double radius = 0.0;
};

struct BoundingCylinder {
  Vec3 centerBody = Vec3::Zero();
  Vec3 axisBody = Vec3::UnitX();  // unit
  double length = 0.0;            // full length L, m
  double radius = 0.0;
};

// The smallest sphere enclosing a chain. The chain is symmetric about its axis, so that
// sphere is centred on the axis, and f(c) = max_k |x_k - c| + rho_k is least at the middle
// of the chain's axial extent: the radius is half that extent. Exact, then inflated by
// tolerance::kBoundingInflation.
BoundingSphere boundingSphere(const SphereChain& chain);

// The cylinder along the chain's axis from its first to its last sphere surface, with the
// largest sphere radius: the tightest coaxial cylinder. Inflated as above.
BoundingCylinder boundingCylinder(const SphereChain& chain);

// A bounding cylinder placed in the inertial frame, the form orientationTest works on.
struct CylinderInertial {
  Vec3 center = Vec3::Zero();
  Vec3 axis = Vec3::UnitX();  // unit
  double halfLength = 0.0;
  double radius = 0.0;
};

// rotationBodyToInertial is b^T of model.md (columns are body axes in inertial coordinates).
inline CylinderInertial placeCylinder(const BoundingCylinder& cylinder,
                                      const Vec3& positionInertial,
                                      const Mat3& rotationBodyToInertial) {
  return {positionInertial + rotationBodyToInertial * cylinder.centerBody,
          rotationBodyToInertial * cylinder.axisBody, 0.5 * cylinder.length, cylinder.radius};
}

}  // namespace scatter
