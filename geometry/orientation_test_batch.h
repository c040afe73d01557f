// Stage 2 of the decision hierarchy over a batch of pairs: the body orientation test of
// model.md [3]-[7], four pairs at a time (issue 3: the prefilters must cost little next to the
// FCL query they save; one pair at a time the test's ~90 scalar operations are most of it).
//
// Contract: the same verdicts as orientationTest (geometry/orientation_test.h), pair by pair,
// for any input, finite or not: each lane does the scalar test's IEEE operations in the same
// order (no FMA contraction in this build), so every intermediate is the same bits.
#pragma once

#include <array>

#include "geometry/bounding_volumes.h"

namespace scatter {

// Cylinders in structure-of-arrays form, `count` of them (the layout the batch reads).
struct CylinderArrays {
  const double* centerX;
  const double* centerY;
  const double* centerZ;
  const double* axisX;
  const double* axisY;
  const double* axisZ;
  const double* halfLength;
  const double* radius;
};

// Which instructions the batch may use: kBest takes AVX2 where the CPU has it (checked at run
// time), else the x86-64 baseline (SSE2); kBaseline always the baseline (tests run both).
enum class BatchInstructions { kBest, kBaseline };

// pass[i] = orientationTest(A_i, B_i) as 1 or 0, for i < count. A step is four pairs: one
// 256-bit register per quantity with AVX2, two SSE2 registers without. Elsewhere than x86-64,
// one pair at a time.
void orientationTestBatch(int count, const CylinderArrays& a, const CylinderArrays& b,
                          unsigned char* pass, BatchInstructions use = BatchInstructions::kBest);

// A fixed number of cylinders laid out for orientationTestBatch, filled one at a time (the
// collision service's pass 2 fills a block of pairs, then tests them together).
template <int kCapacity>
struct CylinderBlock {
  std::array<double, kCapacity> centerX, centerY, centerZ, axisX, axisY, axisZ, halfLength, radius;

  void set(int i, const CylinderInertial& c) {
    centerX[i] = c.center.x();
    centerY[i] = c.center.y();
    centerZ[i] = c.center.z();
    axisX[i] = c.axis.x();
    axisY[i] = c.axis.y();
    axisZ[i] = c.axis.z();
    halfLength[i] = c.halfLength;
    radius[i] = c.radius;
  }
  CylinderArrays arrays() const {
    return {centerX.data(), centerY.data(), centerZ.data(),    axisX.data(),
            axisY.data(),   axisZ.data(),   halfLength.data(), radius.data()};
  }
};

}  // namespace scatter
