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

// The same test over a batch in structure-of-arrays form (the layout a broadphase hands
// over): pass[i] = test of (centerA_i, radiusA_i) against (centerB_i, radiusB_i).
// Written as a plain loop over arrays so the compiler vectorises it.
inline void relativeDistanceTestBatch(int count, const double* ax, const double* ay,
                                      const double* az, const double* ar, const double* bx,
                                      const double* by, const double* bz, const double* br,
                                      unsigned char* pass) {
  for (int i = 0; i < count; ++i) {
    const double dx = ax[i] - bx[i], dy = ay[i] - by[i], dz = az[i] - bz[i];
    const double reach = ar[i] + br[i];
    pass[i] = (dx * dx + dy * dy + dz * dz <= reach * reach) ? 1 : 0;
  }
}

}  // namespace scatter
