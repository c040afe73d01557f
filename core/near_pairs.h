// Pass 1 of the collision service (core/collision_service.cpp) over one chunk of the pair
// list: the grid's box test (boxesOverlap, core/broadphase.h) and the relative distance test
// of model.md [1]-[2] on the bodies' inertial bounding spheres, without branches (their
// outcomes are unpredictable), keeping the pairs past both in order. Four pairs at a time
// where the CPU has AVX2 (a pair's two spheres are one 32-byte load each, turned into lanes
// by eight shuffles), else one at a time: the same verdicts, bit for bit, since each lane
// does the scalar tests' IEEE operations in their order (tests/core/near_pairs_test.cpp).
// Issue 3: the relative distance test is a prefilter, and its share of the FCL query it saves
// counts; issue 5: pass 1 runs over every listed pair of every step.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/broadphase.h"
#include "geometry/prefilter_batch.h"  // BatchInstructions

namespace scatter {

// Appends to `near`, in their order, the pairs of `pairs` that pass boxesOverlap (when
// boxTest) and relativeDistanceTest (when distanceTest), A being each pair's first body;
// returns how many passed the box test (every pair, without it). `spheres` is indexed by body
// id. With the box test on, kBest and kAvx2 take AVX2 where the CPU has it; kBaseline, or the
// box test off (the all-pairs loop of a switched-off broadphase), one pair at a time.
std::uint64_t keepNearPairs(std::span<const BodyPair> pairs, const InertialSphere* spheres,
                            bool boxTest, bool distanceTest, std::vector<BodyPair>& near,
                            BatchInstructions use = BatchInstructions::kBest);

}  // namespace scatter
