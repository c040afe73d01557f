#include "geometry/bounding_volumes.h"

#include <algorithm>
#include <limits>

#include "geometry/tolerances.h"

namespace scatter {
namespace {

struct AxialExtent {
  double lo, hi;
};

AxialExtent axialExtent(const SphereChain& chain) {
  AxialExtent e{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int k = 0; k < chain.size(); ++k) {
    e.lo = std::min(e.lo, chain.x[k] - chain.radius[k]);
    e.hi = std::max(e.hi, chain.x[k] + chain.radius[k]);
  }
  return e;
}

}  // namespace

BoundingSphere boundingSphere(const SphereChain& chain) {
  const AxialExtent e = axialExtent(chain);
  const double radius = 0.5 * (e.hi - e.lo);
  return {Vec3(0.5 * (e.lo + e.hi), 0.0, 0.0), radius * (1.0 + tolerance::kBoundingInflation)};
}

BoundingCylinder boundingCylinder(const SphereChain& chain) {
  const AxialExtent e = axialExtent(chain);
  const double grow = 1.0 + tolerance::kBoundingInflation;
  return {Vec3(0.5 * (e.lo + e.hi), 0.0, 0.0), Vec3::UnitX(), (e.hi - e.lo) * grow,
          chain.maxRadius * grow};
}

}  // namespace scatter
