#include "geometry/prefilter_batch.h"

#include <cstdint>
#include <cstring>

#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"
#include "geometry/simd_lanes.h"

namespace scatter {
namespace {

// Both prefilters' inputs, whichever stages a batch runs (a stage's unused arrays are never read).
struct PairArrays {
  SphereArrays sphereA, sphereB;
  CylinderArrays cylinderA, cylinderB;
};

// Which prefilters a batch runs: [1]-[2], [3]-[7], or both, in the hierarchy's order.
enum class Stages { kRelativeDistance, kOrientation, kBoth };

CylinderInertial cylinderAt(const CylinderArrays& c, int k) {
  return {Vec3(c.centerX[k], c.centerY[k], c.centerZ[k]), Vec3(c.axisX[k], c.axisY[k], c.axisZ[k]),
          c.halfLength[k], c.radius[k]};
}

// The one-pair tests on entry k: the batches' tails, and the whole batch where there are no
// lanes.
template <Stages kStages>
unsigned char pairVerdict(const PairArrays& p, int k) {
  const auto close = [&] {
    const SphereArrays &a = p.sphereA, &b = p.sphereB;
    return relativeDistanceTest(Vec3(a.centerX[k], a.centerY[k], a.centerZ[k]), a.radius[k],
                                Vec3(b.centerX[k], b.centerY[k], b.centerZ[k]), b.radius[k]);
  };
  const auto oriented = [&] {
    return orientationTest(cylinderAt(p.cylinderA, k), cylinderAt(p.cylinderB, k));
  };
  bool verdict;
  if constexpr (kStages == Stages::kRelativeDistance)
    verdict = close();
  else if constexpr (kStages == Stages::kOrientation)
    verdict = oriented();
  else
    verdict = close() && oriented();
  return verdict ? 1 : 0;
}

#if defined(__x86_64__) && defined(__GNUC__)

using namespace lanes;

// orientation_detail::view, lane by lane, operation for operation (see there for the why).
template <class Lanes>
SCATTER_LANES_INLINE MaskOf<Lanes> view(Lanes s, Lanes sOther, Lanes cosAB, Lanes separation2,
                                        Lanes sin2, Lanes halfLength, Lanes halfLengthOther,
                                        Lanes radiusOther, Lanes reach2) {
  using Mask = MaskOf<Lanes>;
  const Lanes axialExcess = magnitude(s) - halfLength - halfLengthOther * magnitude(cosAB);
  const Mask axial = lessEqual(axialExcess, Lanes{}) |
                     lessEqual(axialExcess * axialExcess, radiusOther * radiusOther * sin2);
  const Lanes offset2 = separation2 - s * s;
  const Lanes offsetAlong = magnitude(cosAB * s - sOther);
  const Lanes halfSin2 = halfLengthOther * sin2;
  const Mask interior = less(offsetAlong, halfSin2);
  const Mask nearestInside = lessEqual(offset2 * sin2 - offsetAlong * offsetAlong, reach2 * sin2);
  const Mask nearestEnd =
      lessEqual(offset2 + halfLengthOther * (halfSin2 - (offsetAlong + offsetAlong)), reach2);
  return axial & (nearestEnd | (interior & nearestInside));
}

// orientationTest for pairs i, i+1, ... (one per lane). Eigen's 3-vector dot products and squared norms add
// (x0 + x1) + x2 (one SSE2 packet, then the rest), and its cross product is written out: the
// same here.
template <class Lanes>
SCATTER_LANES_INLINE MaskOf<Lanes> orientationLanes(const CylinderArrays& a,
                                                    const CylinderArrays& b, int i) {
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
  return view(sA, sB, cosAB, separation2, sin2, halfA, halfB, radiusB, reach2) &
         view(sB, sA, cosAB, separation2, sin2, halfB, halfA, radiusA, reach2);
}

// relativeDistanceTest for pairs i, i+1, ...: R.R <= (r_A + r_B)^2 [1]-[2], R.R summed as
// Eigen sums it, (x^2 + y^2) + z^2.
template <class Lanes>
SCATTER_LANES_INLINE MaskOf<Lanes> sphereLanes(const SphereArrays& a, const SphereArrays& b,
                                               int i) {
  const Lanes dx = load<Lanes>(a.centerX + i) - load<Lanes>(b.centerX + i);
  const Lanes dy = load<Lanes>(a.centerY + i) - load<Lanes>(b.centerY + i);
  const Lanes dz = load<Lanes>(a.centerZ + i) - load<Lanes>(b.centerZ + i);
  const Lanes reach = load<Lanes>(a.radius + i) + load<Lanes>(b.radius + i);
  return lessEqual((dx * dx + dy * dy) + dz * dz, reach * reach);
}

// The whole batch; inlined into each entry below, so each is compiled for its instructions.
// The arrays are copied in: `pass` may alias anything, and the copies keep its stores from
// forcing a reload of every pointer. Both stages in one pass over the lanes write one verdict
// per pair, where a batch of each and then their AND took ~5% longer (docs/performance.md).
template <class Lanes, Stages kStages>
SCATTER_LANES_INLINE void batch(int count, PairArrays p, unsigned char* pass) {
  constexpr int kLanes = kLaneCount<Lanes>;
  int i = 0;
  for (; i + kLanes <= count; i += kLanes) {
    MaskOf<Lanes> verdict;
    if constexpr (kStages == Stages::kRelativeDistance)
      verdict = sphereLanes<Lanes>(p.sphereA, p.sphereB, i);
    else if constexpr (kStages == Stages::kOrientation)
      verdict = orientationLanes<Lanes>(p.cylinderA, p.cylinderB, i);
    else
      verdict = sphereLanes<Lanes>(p.sphereA, p.sphereB, i) &
                orientationLanes<Lanes>(p.cylinderA, p.cylinderB, i);
    storeVerdicts(verdict, pass + i);
  }
  for (; i < count; ++i)  // the last pairs one at a time: the same operations, so the same bits
    pass[i] = pairVerdict<kStages>(p, i);
}

template <Stages kStages>
void batchBaseline(int count, const PairArrays& p, unsigned char* pass) {
  batch<Lanes2, kStages>(count, p, pass);
}

// AVX2 without FMA: the same operations as the baseline, twice as wide.
template <Stages kStages>
__attribute__((target("avx2"))) void batchAvx2(int count, const PairArrays& p,
                                               unsigned char* pass) {
  batch<Lanes4, kStages>(count, p, pass);
}

// AVX-512F, again without FMA: eight lanes. (The multiplies bound the batch, and a core with
// 512-bit multiply pipes does twice as many a cycle.)
template <Stages kStages>
__attribute__((target("avx512f"))) void batchAvx512(int count, const PairArrays& p,
                                                   unsigned char* pass) {
  batch<Lanes8, kStages>(count, p, pass);
}

#endif

template <Stages kStages>
void runBatch(int count, const PairArrays& p, unsigned char* pass, BatchInstructions use) {
#if defined(__x86_64__) && defined(__GNUC__)
  switch (batchLanes(use)) {
    case 8:
      batchAvx512<kStages>(count, p, pass);
      return;
    case 4:
      batchAvx2<kStages>(count, p, pass);
      return;
    default:
      batchBaseline<kStages>(count, p, pass);
      return;
  }
#else
  (void)use;
  for (int i = 0; i < count; ++i) pass[i] = pairVerdict<kStages>(p, i);
#endif
}

}  // namespace

int batchLanes(BatchInstructions use) {
#if defined(__x86_64__) && defined(__GNUC__)
  // __builtin_cpu_supports answers for the CPU and the OS (libgcc checks XCR0).
  if (use == BatchInstructions::kBest && __builtin_cpu_supports("avx512f")) return 8;
  if (use != BatchInstructions::kBaseline && __builtin_cpu_supports("avx2")) return 4;
  return 2;
#else
  (void)use;
  return 1;
#endif
}

const char* batchInstructionsName(BatchInstructions use) {
  switch (batchLanes(use)) {
    case 8:
      return "avx512f";
    case 4:
      return "avx2";
    case 2:
      return "sse2";
    default:
      return "scalar";
  }
}

void relativeDistanceTestBatch(int count, const double* ax, const double* ay, const double* az,
                               const double* ar, const double* bx, const double* by,
                               const double* bz, const double* br, unsigned char* pass,
                               BatchInstructions use) {
  runBatch<Stages::kRelativeDistance>(count, {{ax, ay, az, ar}, {bx, by, bz, br}, {}, {}}, pass,
                                      use);
}

void orientationTestBatch(int count, const CylinderArrays& a, const CylinderArrays& b,
                          unsigned char* pass, BatchInstructions use) {
  runBatch<Stages::kOrientation>(count, {{}, {}, a, b}, pass, use);
}

void prefilterBatch(int count, const SphereArrays& sphereA, const SphereArrays& sphereB,
                    const CylinderArrays& cylinderA, const CylinderArrays& cylinderB,
                    unsigned char* pass, BatchInstructions use) {
  runBatch<Stages::kBoth>(count, {sphereA, sphereB, cylinderA, cylinderB}, pass, use);
}

}  // namespace scatter
