// FCL 0.7 peers of the benchmark body, placed on the same poses: a cylinder (the bounding
// cylinder itself), a capsule of the same length and radius, and the bounding sphere.
#pragma once

#include <fcl/fcl.h>

#include <memory>
#include <vector>

#include "bench/poses.h"

namespace scatter::bench {

// FCL's cylinder and capsule lie along their local z axis; the body axis is x. The rotation
// M (M e_z = e_x) turns one into the other: the FCL pose is b^T M.
inline fcl::Transform3d fclTransform(const Pose& pose) {
  Mat3 zToX;
  zToX << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.linear() = pose.rotation * zToX;
  tf.translation() = pose.position;
  return tf;
}

struct FclPair {
  std::unique_ptr<fcl::CollisionObjectd> a, b;
};

// One pair of collision objects of `geometry` per pose pair, transforms and AABBs set.
inline std::vector<FclPair> fclPairs(const std::vector<PosePair>& poses,
                                     const std::shared_ptr<fcl::CollisionGeometryd>& geometry) {
  std::vector<FclPair> out;
  out.reserve(poses.size());
  for (const PosePair& p : poses)
    out.push_back({std::make_unique<fcl::CollisionObjectd>(geometry, fclTransform(p.a)),
                   std::make_unique<fcl::CollisionObjectd>(geometry, fclTransform(p.b))});
  return out;
}

inline std::shared_ptr<fcl::CollisionGeometryd> fclCylinder() {
  return std::make_shared<fcl::Cylinderd>(kRadius, kLength);
}
inline std::shared_ptr<fcl::CollisionGeometryd> fclCapsule() {
  return std::make_shared<fcl::Capsuled>(kRadius, kLength - 2.0 * kRadius);  // lz: the segment
}
inline std::shared_ptr<fcl::CollisionGeometryd> fclBoundingSphere() {
  return std::make_shared<fcl::Sphered>(cylinderShape().boundingSphere.radius);
}

}  // namespace scatter::bench
