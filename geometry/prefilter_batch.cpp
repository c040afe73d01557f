#include "geometry/prefilter_batch.h"

#include <cstring>
#include <type_traits>

#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"

namespace scatter {
namespace {

// The one-pair tests on entry k of the arrays: the batches' tails, and the whole batch where
// there are no lanes.
unsigned char spherePairVerdict(const double* ax, const double* ay, const double* az,
                                const double* ar, const double* bx, const double* by,
                                const double* bz, const double* br, int k) {
  return relativeDistanceTest(Vec3(ax[k], ay[k], az[k]), ar[k], Vec3(bx[k], by[k], bz[k]), br[k])
             ? 1
             : 0;
}
CylinderInertial cylinderAt(const CylinderArrays& c, int k) {
  return {Vec3(c.centerX[k], c.centerY[k], c.centerZ[k]), Vec3(c.axisX[k], c.axisY[k], c.axisZ[k]),
          c.halfLength[k], c.radius[k]};
}
unsigned char cylinderPairVerdict(const CylinderArrays& a, const CylinderArrays& b, int k) {
  return orientationTest(cylinderAt(a, k), cylinderAt(b, k)) ? 1 : 0;
}

#if defined(__x86_64__) && defined(__GNUC__)

// Lanes of doubles: two in an SSE2 register (the baseline), four in an AVX2 one. (Four on the
// baseline, as register pairs, ran out of registers: slower than one pair at a time.)
using Lanes2 = double __attribute__((vector_size(16)));
using Lanes4 = double __attribute__((vector_size(32)));
template <class Lanes>
using MaskOf = decltype(Lanes{} < Lanes{});  // each lane all ones (true) or all zeros
using Bytes2 = signed char __attribute__((vector_size(2)));
using Bytes4 = signed char __attribute__((vector_size(4)));
template <class Lanes>
constexpr int kLaneCount = sizeof(Lanes) / sizeof(double);

#define SCATTER_LANES_INLINE __attribute__((always_inline)) inline
// Lanes pass by value only between always-inline functions, never across a call, so the
// baseline's and AVX2's different conventions for passing them never meet.
#pragma GCC diagnostic ignored "-Wpsabi"

template <class Lanes>
SCATTER_LANES_INLINE Lanes load(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// |x| as std::abs gives it: the sign bit cleared (also for -0 and NaN).
template <class Lanes>
SCATTER_LANES_INLINE Lanes magnitude(Lanes x) {
  using Mask = MaskOf<Lanes>;
  const Lanes negativeZero = Lanes{} * -1.0;
  return reinterpret_cast<Lanes>(reinterpret_cast<Mask>(x) & ~reinterpret_cast<Mask>(negativeZero));
}

template <class Lanes>
SCATTER_LANES_INLINE void storeVerdicts(MaskOf<Lanes> verdict, unsigned char* pass) {
  // Each lane's 0 or -1 narrowed to a byte and masked to 0 or 1, one store for all lanes.
  using Bytes = std::conditional_t<kLaneCount<Lanes> == 4, Bytes4, Bytes2>;
  const Bytes bytes = __builtin_convertvector(verdict, Bytes) & 1;
  std::memcpy(pass, &bytes, sizeof bytes);
}

// orientation_detail::view, lane by lane, operation for operation (see there for the why).
template <class Lanes>
SCATTER_LANES_INLINE MaskOf<Lanes> view(Lanes s, Lanes sOther, Lanes cosAB, Lanes separation2,
                                        Lanes sin2, Lanes halfLength, Lanes halfLengthOther,
                                        Lanes radiusOther, Lanes reach2) {
  using Mask = MaskOf<Lanes>;
  const Lanes axialExcess = magnitude(s) - halfLength - halfLengthOther * magnitude(cosAB);
  const Mask axial =
      (axialExcess <= 0.0) | (axialExcess * axialExcess <= radiusOther * radiusOther * sin2);
  const Lanes offset2 = separation2 - s * s;
  const Lanes offsetAlong = magnitude(cosAB * s - sOther);
  const Mask interior = offsetAlong < halfLengthOther * sin2;
  const Mask nearestInside = offset2 * sin2 - offsetAlong * offsetAlong <= reach2 * sin2;
  const Mask nearestEnd = offset2 - 2.0 * halfLengthOther * offsetAlong +
                              halfLengthOther * halfLengthOther * sin2 <=
                          reach2;
  return axial & (nearestEnd | (interior & nearestInside));
}

// Pairs i, i+1, ... (one per lane). Eigen's 3-vector dot products and squared norms add
// (x0 + x1) + x2 (one SSE2 packet, then the rest), and its cross product is written out: the
// same here.
template <class Lanes>
SCATTER_LANES_INLINE void lanesOfPairs(const CylinderArrays& a, const CylinderArrays& b, int i,
                                       unsigned char* pass) {
  const Lanes ax = load<Lanes>(a.axisX + i), ay = load<Lanes>(a.axisY + i),
              az = load<Lanes>(a.axisZ + i);
  const Lanes bx = load<Lanes>(b.axisX + i), by = load<Lanes>(b.axisY + i),
              bz = load<Lanes>(b.axisZ + i);
  const Lanes rx = load<Lanes>(a.centerX + i) - load<Lanes>(b.centerX + i);  // R [1]
  const Lanes ry = load<Lanes>(a.centerY + i) - load<Lanes>(b.centerY + i);
  const Lanes rz = load<Lanes>(a.centerZ + i) - load<Lanes>(b.centerZ + i);
  const Lanes sA = (rx * ax + ry * ay) + rz * az;
  const Lanes sB = (rx * bx + ry * by) + rz * bz;
  const Lanes cosAB = (ax * bx + ay * by) + az * bz;
  const Lanes crossX = ay * bz - az * by, crossY = az * bx - ax * bz, crossZ = ax * by - ay * bx;
  const Lanes sin2 = (crossX * crossX + crossY * crossY) + crossZ * crossZ;
  const Lanes separation2 = (rx * rx + ry * ry) + rz * rz;
  const Lanes radiusA = load<Lanes>(a.radius + i), radiusB = load<Lanes>(b.radius + i);
  const Lanes halfA = load<Lanes>(a.halfLength + i), halfB = load<Lanes>(b.halfLength + i);
  const Lanes reach = radiusA + radiusB;
  const Lanes reach2 = reach * reach;
  const MaskOf<Lanes> both =
      view(sA, sB, cosAB, separation2, sin2, halfA, halfB, radiusB, reach2) &
      view(sB, sA, cosAB, separation2, sin2, halfB, halfA, radiusA, reach2);
  storeVerdicts<Lanes>(both, pass + i);
}

// relativeDistanceTest for pairs i, i+1, ...: R.R <= (r_A + r_B)^2 [1]-[2], R.R summed as
// Eigen sums it, (x^2 + y^2) + z^2.
template <class Lanes>
SCATTER_LANES_INLINE void lanesOfSpherePairs(const double* ax, const double* ay,
                                             const double* az, const double* ar,
                                             const double* bx, const double* by,
                                             const double* bz, const double* br, int i,
                                             unsigned char* pass) {
  const Lanes dx = load<Lanes>(ax + i) - load<Lanes>(bx + i);
  const Lanes dy = load<Lanes>(ay + i) - load<Lanes>(by + i);
  const Lanes dz = load<Lanes>(az + i) - load<Lanes>(bz + i);
  const Lanes reach = load<Lanes>(ar + i) + load<Lanes>(br + i);
  storeVerdicts<Lanes>((dx * dx + dy * dy) + dz * dz <= reach * reach, pass + i);
}

template <class Lanes>
SCATTER_LANES_INLINE void sphereBatch(int count, const double* ax, const double* ay,
                                      const double* az, const double* ar, const double* bx,
                                      const double* by, const double* bz, const double* br,
                                      unsigned char* pass) {
  constexpr int kLanes = kLaneCount<Lanes>;
  int i = 0;
  for (; i + kLanes <= count; i += kLanes)
    lanesOfSpherePairs<Lanes>(ax, ay, az, ar, bx, by, bz, br, i, pass);
  for (; i < count; ++i)  // the last pairs one at a time: the same operations, so the same bits
    pass[i] = spherePairVerdict(ax, ay, az, ar, bx, by, bz, br, i);
}

void sphereBatchBaseline(int count, const double* ax, const double* ay, const double* az,
                         const double* ar, const double* bx, const double* by, const double* bz,
                         const double* br, unsigned char* pass) {
  sphereBatch<Lanes2>(count, ax, ay, az, ar, bx, by, bz, br, pass);
}

__attribute__((target("avx2"))) void sphereBatchAvx2(int count, const double* ax,
                                                     const double* ay, const double* az,
                                                     const double* ar, const double* bx,
                                                     const double* by, const double* bz,
                                                     const double* br, unsigned char* pass) {
  sphereBatch<Lanes4>(count, ax, ay, az, ar, bx, by, bz, br, pass);
}

// The whole batch; inlined into each entry below, so each is compiled for its instructions.
// The arrays are copied in: `pass` may alias anything, and the copies keep its stores from
// forcing a reload of every pointer.
template <class Lanes>
SCATTER_LANES_INLINE void batch(int count, CylinderArrays a, CylinderArrays b,
                                unsigned char* pass) {
  constexpr int kLanes = kLaneCount<Lanes>;
  int i = 0;
  for (; i + kLanes <= count; i += kLanes) lanesOfPairs<Lanes>(a, b, i, pass);
  for (; i < count; ++i)  // the last pairs one at a time: the same operations, so the same bits
    pass[i] = cylinderPairVerdict(a, b, i);
}

void orientationBatchBaseline(int count, const CylinderArrays& a, const CylinderArrays& b,
                              unsigned char* pass) {
  batch<Lanes2>(count, a, b, pass);
}

__attribute__((target("avx2"))) void orientationBatchAvx2(int count, const CylinderArrays& a,
                                                          const CylinderArrays& b,
                                                          unsigned char* pass) {
  batch<Lanes4>(count, a, b, pass);
}

#endif

}  // namespace

void relativeDistanceTestBatch(int count, const double* ax, const double* ay, const double* az,
                               const double* ar, const double* bx, const double* by,
                               const double* bz, const double* br, unsigned char* pass,
                               BatchInstructions use) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (use == BatchInstructions::kBest && __builtin_cpu_supports("avx2"))
    sphereBatchAvx2(count, ax, ay, az, ar, bx, by, bz, br, pass);
  else
    sphereBatchBaseline(count, ax, ay, az, ar, bx, by, bz, br, pass);
#else
  (void)use;
  for (int i = 0; i < count; ++i) pass[i] = spherePairVerdict(ax, ay, az, ar, bx, by, bz, br, i);
#endif
}

void orientationTestBatch(int count, const CylinderArrays& a, const CylinderArrays& b,
                          unsigned char* pass, BatchInstructions use) {
#if defined(__x86_64__) && defined(__GNUC__)
  // AVX2 without FMA: the same operations as the baseline, twice as wide.
  if (use == BatchInstructions::kBest && __builtin_cpu_supports("avx2"))
    orientationBatchAvx2(count, a, b, pass);
  else
    orientationBatchBaseline(count, a, b, pass);
#else
  (void)use;
  for (int i = 0; i < count; ++i) pass[i] = cylinderPairVerdict(a, b, i);
#endif
}

}  // namespace scatter
