// Smallest enclosing spheres and circles of point sets (Welzl's algorithm with move-to-front),
// for the bounding volumes of meshes (model.md section 1, stages 1 and 2).
//
// Contract: exact up to round-off (every point lies within radius * (1 + 1e-12) of the
// centre); deterministic (the points are visited in an order shuffled with a fixed seed).
// Empty input gives radius 0 at the origin.
#pragma once

#include <vector>

#include "geometry/types.h"

namespace scatter {

struct Ball3 {
  Vec3 center = Vec3::Zero();
  double radius = 0.0;
};
Ball3 minimalEnclosingSphere(std::vector<Vec3> points);

struct Disc2 {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
};
Disc2 minimalEnclosingCircle(std::vector<Eigen::Vector2d> points);

}  // namespace scatter
