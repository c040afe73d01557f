// Fixed-seed pose batches shared by the benchmarks. Every batch is generated once, before any
// timing loop, so the loops measure the test and not the random numbers.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "core/shape.h"
#include "geometry/bounding_volumes.h"
#include "geometry/chain_contact.h"
#include "geometry/types.h"

namespace scatter::bench {

inline constexpr std::uint32_t kSeed = 20240602;  // every batch draws from this seed
inline constexpr int kBatch = 1024;               // pairs per batch (fits in L2)

// The benchmark body: a 0.30 m x 0.03 m radius cylinder, as 12 spheres from chainFromProfile
// (end spheres of radius 0.0125, the rest 0.03; bounding cylinder 0.30 m x 0.03 m).
inline constexpr double kLength = 0.30;
inline constexpr double kRadius = 0.03;
inline constexpr int kSpheres = 12;
const std::shared_ptr<const Shape>& cylinderShapePtr();
inline const Shape& cylinderShape() { return *cylinderShapePtr(); }

// A pose of one body: c.g. position and b^T (columns are the body axes, inertial).
struct Pose {
  Vec3 position = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 axis() const { return rotation.col(0); }
};

struct PosePair {
  Pose a, b;
};

Mat3 randomRotation(std::mt19937_64& rng);

// A at the origin, B at a uniformly random point of the ball where the two bounding spheres
// overlap, both attitudes uniform: the pairs that reach the orientation test.
std::vector<PosePair> overlappingSpherePairs(int count, std::uint32_t seed = kSeed);

// Pairs that pass both prefilters and lie near contact: along a random direction with random
// attitudes, the distance d0 at which the chains first touch is found by bisection, and B is
// placed at d0 (1 + u), u uniform in [-spread, spread]. Pairs that fail a prefilter are drawn
// again; as some near misses do, with spread 0.1 about two thirds of the pairs kept touch
// (shallow contacts), the rest are near misses. `touching` selects only touching pairs (1),
// only near misses (0) or both as they come (-1).
std::vector<PosePair> nearContactPairs(int count, double spread, int touching,
                                       std::uint32_t seed = kSeed);

// The placed forms each stage takes.
CylinderInertial placedCylinder(const Pose& pose);
ChainPlacement placedChain(const Pose& pose);

// The fraction of pairs whose chains touch (for the benchmark's label).
double touchingFraction(const std::vector<PosePair>& pairs);

}  // namespace scatter::bench
