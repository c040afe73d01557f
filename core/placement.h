// One body at its current pose, as the stages of the decision hierarchy need it. The service
// forms it only for pairs that pass the relative distance test, in two steps: the rotation
// and bounding cylinder for the orientation test [3]-[7], then the element model's origin and
// axis for the element test [8]-[11] if the orientation test passes. placeBody does both.
#pragma once

#include "core/body_state.h"
#include "core/shape.h"
#include "geometry/bounding_volumes.h"

namespace scatter {

struct Placement {
  Mat3 rotation;  // b^T
  CylinderInertial cylinder;
  Vec3 elementOrigin;  // the chain's origin (chain shapes) or the c.g. (meshes), inertial
  Vec3 chainAxis;      // n_axis = b^T e_x of the chain's own frame [3]
};

// Rotation and bounding cylinder: what the orientation test reads. (The bounding sphere of
// the relative distance test is formed once per body for the broadphase, not per pair.)
inline Placement placeForPrefilters(const Shape& shape, const BodyState& state) {
  Placement p;
  p.rotation = rotationBodyToInertial(state);
  p.cylinder = placeCylinder(shape.boundingCylinder, state.positionInertial, p.rotation);
  return p;
}

// The element model's origin and axis, from the rotation placeForPrefilters formed.
inline void completePlacement(Placement& p, const Shape& shape, const BodyState& state) {
  p.elementOrigin = shape.model == ElementModel::kMesh
                        ? state.positionInertial
                        : Vec3(state.positionInertial + p.rotation * shape.chainOriginBody);
  p.chainAxis = p.rotation * shape.chainFrameBody.col(0);
}

inline Placement placeBody(const Shape& shape, const BodyState& state) {
  Placement p = placeForPrefilters(shape, state);
  completePlacement(p, shape, state);
  return p;
}

}  // namespace scatter
