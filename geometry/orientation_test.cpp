#include "geometry/orientation_test.h"

#include <algorithm>
#include <cmath>

#include "geometry/tolerances.h"

namespace scatter {

bool orientationTestView(const CylinderInertial& a, const CylinderInertial& b) {
  const Vec3 separation = a.center - b.center;     // R [1]
  const double s = separation.dot(a.axis);         // axial separation [4]
  const Vec3 p = -(separation - s * a.axis);       // B's offset from A's axis [4]
  const double cosAB = a.axis.dot(b.axis);
  // n' [5] from the vectors, not sqrt(1 - cos^2): no cancellation near parallel axes, and
  // never the square root of a negative rounding error.
  const Vec3 nPrime = b.axis - cosAB * a.axis;
  const double nPrimeLength2 = nPrime.squaredNorm();
  const double nPrimeLength = std::sqrt(nPrimeLength2);

  // (6a) axial overlap: B's extent along A's axis is (L_B/2)|cos| + r_B L(n').
  if (std::abs(s) > a.halfLength + b.halfLength * std::abs(cosAB) + b.radius * nPrimeLength)
    return false;

  // (6b) radial overlap: the projected axis segment p + t n', |t| <= L_B/2, must come within
  // r_A + r_B of A's axis (B's cylinder projects inside that segment dilated by r_B).
  const double reach = a.radius + b.radius;
  if (nPrimeLength2 <= tolerance::kParallelAxesSin2) {
    // Parallel axes: the segment is a point at p, give or take its (negligible) half-length.
    const double slack = b.halfLength * nPrimeLength;
    return p.norm() <= reach + slack;
  }
  const double t = std::clamp(-p.dot(nPrime) / nPrimeLength2, -b.halfLength, b.halfLength);
  return (p + t * nPrime).squaredNorm() <= reach * reach;
}

}  // namespace scatter
