// The kinematic state of one rigid body (model.md conventions).
#pragma once

#include "geometry/types.h"

namespace scatter {

struct BodyState {
  Vec3 positionInertial = Vec3::Zero();  // c.g., m
  Quat orientation = Quat::Identity();   // unit, body to inertial
  Vec3 velocityInertial = Vec3::Zero();  // c.g., m/s
  Vec3 omegaBody = Vec3::Zero();         // angular velocity w in body axes, rad/s
};

// b^T of model.md: columns are the body axes in inertial coordinates (b v maps an inertial
// vector to body components, so b = rotationBodyToInertial().transpose()).
inline Mat3 rotationBodyToInertial(const BodyState& s) { return s.orientation.toRotationMatrix(); }

}  // namespace scatter
