// Pass 2's orientation test [3]-[7] in batch form (OrientationTestForm::kBatch, issue 3): the
// near pairs of a block are placed one by one, their bounding cylinders tested in one
// orientationTestBatch, and the pairs that pass then take the rest of their stages with the
// placements kept here. The verdicts are orientationTest's, bit for bit.
#pragma once

#include <array>

#include "core/placement.h"
#include "geometry/prefilter_batch.h"

namespace scatter {

template <int kPairs>
struct OrientationBlock {
  // Uninitialised storage (Eigen's matrices, plain doubles): a 2-body service fills one block
  // per call, and zeroing 17 kB would cost it more than the test.
  std::array<Mat3, kPairs> rotationA, rotationB;
  CylinderBlock<kPairs> cylinderA, cylinderB;
  std::array<unsigned char, kPairs> oriented;
  int count = 0;

  // Places both bodies of the next pair (placeForPrefilters); count < kPairs.
  void add(const Shape& shapeA, const BodyState& stateA, const Shape& shapeB,
           const BodyState& stateB) {
    const Placement a = placeForPrefilters(shapeA, stateA);
    const Placement b = placeForPrefilters(shapeB, stateB);
    rotationA[count] = a.rotation;
    rotationB[count] = b.rotation;
    cylinderA.set(count, a.cylinder);
    cylinderB.set(count, b.cylinder);
    ++count;
  }
  // oriented[m] = orientationTest of pair m, as 1 or 0, for m < count.
  void test() { orientationTestBatch(count, cylinderA.arrays(), cylinderB.arrays(), oriented.data()); }
  // Pair m's placements as placeForPrefilters made them (completePlacement adds the rest).
  Placement placementA(int m) const { return {rotationA[m], cylinderA.at(m), Vec3(), Vec3()}; }
  Placement placementB(int m) const { return {rotationB[m], cylinderB.at(m), Vec3(), Vec3()}; }
};

}  // namespace scatter
