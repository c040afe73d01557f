// Stage 1 of the decision hierarchy: the relative distance test, model.md [1]-[2].
// Touching counts as "may collide". Inertial frame, metres.
#pragma once

#include "geometry/types.h"

namespace scatter {

// R = c_A - c_B [1]; the pair may touch only if R.R <= (r_A + r_B)^2 [2].
inline bool relativeDistanceTest(const Vec3& centerA, double radiusA, const Vec3& centerB,
                                 double radiusB) {
  const Vec3 separation = centerA - centerB;
  const double reach = radiusA + radiusB;
  return separation.squaredNorm() <= reach * reach;
}

// Its batch form, relativeDistanceTestBatch, is in geometry/prefilter_batch.h.

}  // namespace scatter
