// Stage 2 of the decision hierarchy: the body orientation test, model.md [3]-[7].
//
// Contract: inertial frame; each body is a finite cylinder (CylinderInertial). Returns false
// only if the cylinders cannot share a point: every condition is necessary for intersection,
// so a touching pair is never rejected ("end effects are not exact": false positives remain).
// Touching counts as passing. Exactly parallel, antiparallel and perpendicular axes, and an
// axis along the separation vector, are all regular cases here (no division by a vanishing
// length: see kParallelAxesSin2).
#pragma once

#include "geometry/bounding_volumes.h"

namespace scatter {

// One view: looking along A's axis (6a axial overlap, 6b radial overlap).
bool orientationTestView(const CylinderInertial& a, const CylinderInertial& b);

// Both views, A's and B's (model.md: "then the same is done with A and B swapped").
inline bool orientationTest(const CylinderInertial& a, const CylinderInertial& b) {
  return orientationTestView(a, b) && orientationTestView(b, a);
}

}  // namespace scatter
