// The two prefilters of the decision hierarchy over batches of pairs: the relative distance
// test of model.md [1]-[2] and the body orientation test of [3]-[7], eight pairs at a time
// where the CPU has AVX-512F, four where it has AVX2, two (SSE2, the x86-64 baseline) where
// it has neither (issue 3: the
// prefilters must cost little next to the FCL query they save; one pair at a time the
// orientation test's ~90 scalar operations are most of that cost).
//
// Contract: the same verdicts as relativeDistanceTest and orientationTest, pair by pair, for
// any input, finite or not: each lane does the one-pair test's IEEE operations in the same
// order (no FMA contraction in this build), so every intermediate is the same bits. Inputs in
// structure-of-arrays form (the layout a broadphase or a host's own pair loop can hand over).
// The collision service's pass 2 runs orientationTestBatch over blocks of pairs in scenes
// with meshes, and the one-pair test otherwise (core/collision_service.h, OrientationTestForm).
#pragma once

#include "geometry/bounding_volumes.h"

namespace scatter {

// Which instructions a batch may use, checked at run time (the build has no -march): kBest
// the widest the CPU has, AVX-512F (eight lanes), else AVX2 (four), else the baseline SSE2
// (two); kAvx2 at most AVX2; kBaseline always SSE2. Tests run every one (kEveryBatchPath).
enum class BatchInstructions { kBest, kAvx2, kBaseline };
inline constexpr BatchInstructions kEveryBatchPath[] = {
    BatchInstructions::kBest, BatchInstructions::kAvx2, BatchInstructions::kBaseline};
// The lanes `use` gets on this CPU: 8 (AVX-512F), 4 (AVX2), 2 (SSE2), or 1 off x86-64. The
// one place that decides it, for these batches and for the collision service's pass 1.
int batchLanes(BatchInstructions use);
// The same as a name: "avx512f", "avx2", "sse2" or "scalar".
const char* batchInstructionsName(BatchInstructions use);

// pass[i] = relativeDistanceTest((a_i, ra_i), (b_i, rb_i)) as 1 or 0, for i < count.
void relativeDistanceTestBatch(int count, const double* ax, const double* ay, const double* az,
                               const double* ar, const double* bx, const double* by,
                               const double* bz, const double* br, unsigned char* pass,
                               BatchInstructions use = BatchInstructions::kBest);

// Bounding spheres in structure-of-arrays form, inertial centres and radii.
struct SphereArrays {
  const double* centerX;
  const double* centerY;
  const double* centerZ;
  const double* radius;
};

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

// The cylinders of up to kCapacity bodies in structure-of-arrays form, set slot by slot as a
// pair loop places its bodies: one block for the A sides of a block of pairs, one for the B
// sides.
template <int kCapacity>
struct CylinderBlock {
  alignas(32) double field[8][kCapacity];  // CylinderArrays' fields, in its order
  void set(int slot, const CylinderInertial& c) {
    field[0][slot] = c.center.x();
    field[1][slot] = c.center.y();
    field[2][slot] = c.center.z();
    field[3][slot] = c.axis.x();
    field[4][slot] = c.axis.y();
    field[5][slot] = c.axis.z();
    field[6][slot] = c.halfLength;
    field[7][slot] = c.radius;
  }
  CylinderInertial at(int slot) const {
    return {Vec3(field[0][slot], field[1][slot], field[2][slot]),
            Vec3(field[3][slot], field[4][slot], field[5][slot]), field[6][slot], field[7][slot]};
  }
  CylinderArrays arrays() const {
    return {field[0], field[1], field[2], field[3], field[4], field[5], field[6], field[7]};
  }
};

// pass[i] = orientationTest(A_i, B_i) as 1 or 0, for i < count.
void orientationTestBatch(int count, const CylinderArrays& a, const CylinderArrays& b,
                          unsigned char* pass, BatchInstructions use = BatchInstructions::kBest);

// Both prefilters of the hierarchy, as a pair list meets them: pass[i] =
// relativeDistanceTest(sphere A_i, sphere B_i) && orientationTest(A_i, B_i) as 1 or 0, for
// i < count. One pass over the pairs, one verdict each.
void prefilterBatch(int count, const SphereArrays& sphereA, const SphereArrays& sphereB,
                    const CylinderArrays& cylinderA, const CylinderArrays& cylinderB,
                    unsigned char* pass, BatchInstructions use = BatchInstructions::kBest);

}  // namespace scatter
