// One body at its current pose, as every stage of the decision hierarchy needs it: computed
// once per body per collision call, then shared by all of the body's candidate pairs.
#pragma once

#include "core/body_state.h"
#include "core/shape.h"
#include "geometry/bounding_volumes.h"

namespace scatter {

struct Placement {
  Mat3 rotation;  // b^T
  Vec3 sphereCenter;
  double sphereRadius;
  CylinderInertial cylinder;
  Vec3 elementOrigin;  // the chain's origin (chain shapes) or the c.g. (meshes), inertial
  Vec3 chainAxis;      // n_axis = b^T e_x of the chain's own frame [3]
};

inline Placement placeBody(const Shape& shape, const BodyState& state) {
  Placement p;
  p.rotation = rotationBodyToInertial(state);
  p.sphereCenter = state.positionInertial + p.rotation * shape.boundingSphere.centerBody;
  p.sphereRadius = shape.boundingSphere.radius;
  p.cylinder = placeCylinder(shape.boundingCylinder, state.positionInertial, p.rotation);
  p.elementOrigin = shape.model == ElementModel::kMesh
                        ? state.positionInertial
                        : Vec3(state.positionInertial + p.rotation * shape.chainOriginBody);
  p.chainAxis = p.rotation * shape.chainFrameBody.col(0);
  return p;
}

}  // namespace scatter
