#include "core/near_pairs.h"

#include <algorithm>
#include <array>

#include "geometry/relative_distance_test.h"
#include "geometry/simd_lanes.h"

namespace scatter {
namespace {

// The other body of a pair this far ahead is fetched while this one is tested: bodyA runs in
// order, bodyB is anywhere in memory.
constexpr std::size_t kPrefetchAhead = 16;
// Pairs staged before they are appended, so that `near` holds only the near pairs (a quarter
// of the listed ones at 10^6 spheres).
constexpr std::size_t kStage = 256;

struct Flags {
  bool boxTest, distanceTest;
};

// One pair, as the lanes do it. Returns bit 0: past the box test, bit 1: past both.
unsigned onePair(const InertialSphere& a, const InertialSphere& b, Flags f) {
  const bool box = !f.boxTest || boxesOverlap(a.center, a.radius, b.center, b.radius);
  const bool close =
      !f.distanceTest || relativeDistanceTest(a.center, a.radius, b.center, b.radius);
  return static_cast<unsigned>(box) | (static_cast<unsigned>(box & close) << 1);
}

inline __attribute__((always_inline)) void prefetchAhead(std::span<const BodyPair> pairs,
                                                        std::size_t c,
                                                        const InertialSphere* spheres) {
  if (c + kPrefetchAhead < pairs.size()) __builtin_prefetch(&spheres[pairs[c + kPrefetchAhead].second]);
}

// Pairs [begin, end) one at a time into stage; returns how many were staged.
std::size_t stageOneAtATime(std::span<const BodyPair> pairs, std::size_t begin, std::size_t end,
                            const InertialSphere* spheres, Flags f, BodyPair* stage,
                            std::uint64_t& pastBox) {
  std::size_t staged = 0;
  for (std::size_t c = begin; c < end; ++c) {
    prefetchAhead(pairs, c, spheres);
    const unsigned verdict = onePair(spheres[pairs[c].first], spheres[pairs[c].second], f);
    pastBox += verdict & 1u;
    stage[staged] = pairs[c];
    staged += verdict >> 1;
  }
  return staged;
}

#if defined(__x86_64__) && defined(__GNUC__)

using namespace lanes;

// The box test on, the relative distance test on or off (kDistanceTest), four pairs a step. A
// sphere is (x, y, z, r) in one 32-byte load; per pair d = A - B gives the separation R [1],
// s = A + B the reach r_A + r_B; (R, reach) of four pairs are then turned into x, y, z and
// reach lanes.
template <bool kDistanceTest>
__attribute__((target("avx2"))) std::size_t stageAvx2(std::span<const BodyPair> pairs,
                                                      std::size_t begin, std::size_t end,
                                                      const InertialSphere* spheres,
                                                      BodyPair* stage, std::uint64_t& pastBox) {
  // (No lambdas here: a lambda does not take this function's target, and lanes passed to it
  // by value would cross between two calling conventions.)
  constexpr double kBoxScale = 1.0 + kBoxSlack;  // as boxesOverlap forms it
  std::size_t staged = 0, c = begin;
  for (; c + 4 <= end; c += 4) {
    for (std::size_t k = 0; k < 4; ++k) prefetchAhead(pairs, c + k, spheres);
    std::array<Lanes4, 4> e;
    for (std::size_t k = 0; k < 4; ++k) {
      const Lanes4 a = load<Lanes4>(reinterpret_cast<const double*>(&spheres[pairs[c + k].first]));
      const Lanes4 b = load<Lanes4>(reinterpret_cast<const double*>(&spheres[pairs[c + k].second]));
      e[k] = __builtin_shufflevector(a - b, a + b, 0, 1, 2, 7);  // (R, r_A + r_B)
    }
    const Lanes4 t0 = __builtin_shufflevector(e[0], e[1], 0, 4, 2, 6);
    const Lanes4 t1 = __builtin_shufflevector(e[0], e[1], 1, 5, 3, 7);
    const Lanes4 t2 = __builtin_shufflevector(e[2], e[3], 0, 4, 2, 6);
    const Lanes4 t3 = __builtin_shufflevector(e[2], e[3], 1, 5, 3, 7);
    const Lanes4 x = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
    const Lanes4 z = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
    const Lanes4 y = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
    const Lanes4 reach = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
    const Lanes4 boxReach = reach * kBoxScale;
    const MaskOf<Lanes4> box = lessEqual(magnitude(x), boxReach) &
                               lessEqual(magnitude(y), boxReach) &
                               lessEqual(magnitude(z), boxReach);
    const unsigned boxBits = signBits(box);
    unsigned nearBits = boxBits;
    if constexpr (kDistanceTest) {
      // R.R as Eigen's squaredNorm sums it, (x^2 + y^2) + z^2 (relativeDistanceTest).
      nearBits = signBits(box & lessEqual((x * x + y * y) + z * z, reach * reach));
    }
    pastBox += static_cast<unsigned>(__builtin_popcount(boxBits));
    for (std::size_t k = 0; k < 4; ++k) {
      stage[staged] = pairs[c + k];
      staged += (nearBits >> k) & 1u;
    }
  }
  // GCC 12 leaves the ymm registers' upper halves dirty here (no vzeroupper of its own), and
  // the baseline code after it then ran three times slower (the one-pair orientation test:
  // 10 -> 33 ns, Zen 5 VM).
  __builtin_ia32_vzeroupper();
  return staged +
         stageOneAtATime(pairs, c, end, spheres, {true, kDistanceTest}, stage + staged, pastBox);
}

#endif

}  // namespace

std::uint64_t keepNearPairs(std::span<const BodyPair> pairs, const InertialSphere* spheres,
                            bool boxTest, bool distanceTest, std::vector<BodyPair>& near,
                            BatchInstructions use) {
  const Flags flags{boxTest, distanceTest};
  // Four lanes at most: eight-lane gathers of the spheres were not tried.
  [[maybe_unused]] const bool inLanes = boxTest && batchLanes(use) >= 4;
  std::uint64_t pastBox = 0;
  std::array<BodyPair, kStage> stage;
  for (std::size_t begin = 0; begin < pairs.size(); begin += kStage) {
    const std::size_t end = std::min(pairs.size(), begin + kStage);
    std::size_t staged = 0;
#if defined(__x86_64__) && defined(__GNUC__)
    if (inLanes && distanceTest)
      staged = stageAvx2<true>(pairs, begin, end, spheres, stage.data(), pastBox);
    else if (inLanes)
      staged = stageAvx2<false>(pairs, begin, end, spheres, stage.data(), pastBox);
    else
#endif
      staged = stageOneAtATime(pairs, begin, end, spheres, flags, stage.data(), pastBox);
    near.insert(near.end(), stage.begin(), stage.begin() + static_cast<std::ptrdiff_t>(staged));
  }
  return pastBox;
}

}  // namespace scatter
