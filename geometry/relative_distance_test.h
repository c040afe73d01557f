// Stage 1 of the decision hierarchy: the relative distance test, model.md [1]-[2].
// Touching counts as "may collide". Inertial frame, metres.
#pragma once

#include <cstdint>
#include <cstring>

#include "geometry/types.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
// Four pairs a step with SSE2 (the x86-64 baseline), as -O2's very-cheap vectoriser leaves a
// loop with a run-time trip count scalar; the rest one at a time. Each lane does the scalar test's IEEE operations in
// the same order (no FMA contraction in this build), so the answers are the same bits.
inline void relativeDistanceTestBatch(int count, const double* ax, const double* ay,
                                      const double* az, const double* ar, const double* bx,
                                      const double* by, const double* bz, const double* br,
                                      unsigned char* pass) {
  int i = 0;
#if defined(__SSE2__)
  // Lanes i, i+1 of each SSE2 register: the test of (A_i, B_i) as a 2-bit mask.
  const auto twoPairs = [&](int j) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(ax + j), _mm_loadu_pd(bx + j));
    const __m128d dy = _mm_sub_pd(_mm_loadu_pd(ay + j), _mm_loadu_pd(by + j));
    const __m128d dz = _mm_sub_pd(_mm_loadu_pd(az + j), _mm_loadu_pd(bz + j));
    const __m128d reach = _mm_add_pd(_mm_loadu_pd(ar + j), _mm_loadu_pd(br + j));
    const __m128d d2 =
        _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
    return static_cast<unsigned>(_mm_movemask_pd(_mm_cmple_pd(d2, _mm_mul_pd(reach, reach))));
  };
  // Four pairs, four result bytes, one store: mask bit b goes to byte b.
  for (; i + 4 <= count; i += 4) {
    const unsigned mask = twoPairs(i) | (twoPairs(i + 2) << 2);
    const std::uint32_t bytes = (mask & 1u) | ((mask & 2u) << 7) | ((mask & 4u) << 14) |
                                ((mask & 8u) << 21);
    std::memcpy(pass + i, &bytes, sizeof bytes);  // little-endian: byte b at pass[i + b]
  }
#endif
  for (; i < count; ++i) {
    const double dx = ax[i] - bx[i], dy = ay[i] - by[i], dz = az[i] - bz[i];
    const double reach = ar[i] + br[i];
    pass[i] = (dx * dx + dy * dy + dz * dz <= reach * reach) ? 1 : 0;
  }
}

}  // namespace scatter
