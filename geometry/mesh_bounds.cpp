#include "geometry/mesh_bounds.h"

#include <algorithm>
#include <limits>

#include "geometry/enclosing_sphere.h"
#include "geometry/tolerances.h"

namespace scatter {

BoundingSphere meshBoundingSphere(const TriangleMesh& mesh) {
  const Ball3 ball = minimalEnclosingSphere(mesh.vertices);
  return {ball.center, ball.radius * (1.0 + tolerance::kBoundingInflation)};
}

BoundingCylinder meshBoundingCylinder(const TriangleMesh& mesh, const Vec3& axisBody) {
  const Vec3 axis = axisBody.normalized();
  // Any orthonormal pair spanning the plane normal to the axis.
  const Vec3 u = axis.unitOrthogonal();
  const Vec3 v = axis.cross(u);
  std::vector<Eigen::Vector2d> projected;
  projected.reserve(mesh.vertices.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& p : mesh.vertices) {
    projected.emplace_back(p.dot(u), p.dot(v));
    lo = std::min(lo, p.dot(axis));
    hi = std::max(hi, p.dot(axis));
  }
  const Disc2 disc = minimalEnclosingCircle(std::move(projected));
  const double grow = 1.0 + tolerance::kBoundingInflation;
  BoundingCylinder c;
  c.axisBody = axis;
  c.centerBody = disc.center.x() * u + disc.center.y() * v + 0.5 * (lo + hi) * axis;
  c.length = (hi - lo) * grow;
  c.radius = disc.radius * grow;
  return c;
}

BoundingCylinder tightestPrincipalCylinder(const TriangleMesh& mesh, const Mat3& principalAxes) {
  BoundingCylinder best;
  double bestVolume = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const BoundingCylinder c = meshBoundingCylinder(mesh, principalAxes.col(i));
    const double volume = c.radius * c.radius * c.length;
    if (volume < bestVolume) {
      bestVolume = volume;
      best = c;
    }
  }
  return best;
}

}  // namespace scatter
