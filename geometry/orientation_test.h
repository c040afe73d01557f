// Stage 2 of the decision hierarchy: the body orientation test, model.md [3]-[7].
//
// Contract: inertial frame; each body is a finite cylinder (CylinderInertial). Returns false
// only if the cylinders cannot share a point: every condition is necessary for intersection,
// so a touching pair is never rejected ("end effects are not exact": false positives remain).
// Touching counts as passing. Exactly parallel, antiparallel and perpendicular axes, and an
// axis along the separation vector, are all regular cases here: the test has no division
// and no square root, so nothing is singular at L(n') = 0.
//
// Both views are formed from five scalars of the pair (R.R, s_A = R.a_A, s_B = R.a_B,
// cos = a_A.a_B, sin^2 = |a_A x a_B|^2), and each condition is compared in squared form, so
// the whole test is a few dozen multiplies with no branch: the stage costs little next to the
// FCL query it saves (docs/performance.md, "Prefilters for elongated meshes").
#pragma once

#include <cmath>

#include "geometry/bounding_volumes.h"

namespace scatter {

namespace orientation_detail {

// One view, looking along the own axis a (model.md [4]-[6]), from the pair's scalars:
// s = R.a, sOther = R.a_other, cosAB = a.a_other, separation2 = R.R, sin2 = L(n')^2.
// The signs of R, s and sOther do not matter: only |s|, s^2 and |p.n'| enter.
inline bool view(double s, double sOther, double cosAB, double separation2, double sin2,
                 double halfLength, double halfLengthOther, double radiusOther, double reach2) {
  // (6a) |s| <= L/2 + (L_other/2)|cos| + r_other L(n'), squared on the side that needs it.
  const double axialExcess = std::abs(s) - halfLength - halfLengthOther * std::abs(cosAB);
  const bool axial = (axialExcess <= 0.0) |
                     (axialExcess * axialExcess <= radiusOther * radiusOther * sin2);

  // (6b) The projected segment p + t n', |t| <= L_other/2, against the disc of radius reach.
  // |p|^2 = R.R - s^2 and p.n' = cos s - sOther follow from p = s a - R [4] and
  // n' = a_other - cos a [5]. |p + t n'|^2 = |p|^2 + 2 t p.n' + t^2 sin2 is least at
  // t* = -p.n' / sin2: inside the segment the least value times sin2 is
  // |p|^2 sin2 - (p.n')^2 (Lagrange's identity, |p x n'|^2), otherwise it is taken at the end
  // t = -sign(p.n') L_other/2. At sin2 = 0 (parallel axes) t* is not inside and the end value
  // is |p|^2 exactly, the paper's parallel case, with no threshold.
  // The end value |p|^2 - 2 (L_other/2)|p.n'| + (L_other/2)^2 sin2 is formed as
  // |p|^2 + (L_other/2)((L_other/2) sin2 - 2|p.n'|), reusing (L_other/2) sin2: one multiply
  // where the expanded form took four (the batch form is multiply-bound).
  const double offset2 = separation2 - s * s;
  const double offsetAlong = std::abs(cosAB * s - sOther);  // |p.n'|
  const double halfSin2 = halfLengthOther * sin2;
  const bool interior = offsetAlong < halfSin2;
  const bool nearestInside = offset2 * sin2 - offsetAlong * offsetAlong <= reach2 * sin2;
  const bool nearestEnd =
      offset2 + halfLengthOther * (halfSin2 - (offsetAlong + offsetAlong)) <= reach2;
  // The end is a point of the segment, so passing there is always right; the inner minimum
  // only counts when it lies on the segment.
  const bool radial = nearestEnd | (interior & nearestInside);
  return axial & radial;
}

}  // namespace orientation_detail

// Both views, A's and B's (model.md: "then the same is done with A and B swapped").
inline bool orientationTest(const CylinderInertial& a, const CylinderInertial& b) {
  const Vec3 separation = a.center - b.center;  // R [1]
  const double sA = separation.dot(a.axis), sB = separation.dot(b.axis);
  const double cosAB = a.axis.dot(b.axis);
  // L(n')^2 from the cross product, not 1 - cos^2: no cancellation near parallel axes, never
  // negative, and the same bits in both views and both orders.
  const double sin2 = a.axis.cross(b.axis).squaredNorm();
  const double separation2 = separation.squaredNorm();
  const double reach = a.radius + b.radius;
  const double reach2 = reach * reach;
  return orientation_detail::view(sA, sB, cosAB, separation2, sin2, a.halfLength, b.halfLength,
                                  b.radius, reach2) &
         orientation_detail::view(sB, sA, cosAB, separation2, sin2, b.halfLength, a.halfLength,
                                  a.radius, reach2);
}

// One view alone: looking along A's axis (6a axial overlap, 6b radial overlap).
inline bool orientationTestView(const CylinderInertial& a, const CylinderInertial& b) {
  const Vec3 separation = a.center - b.center;
  const double reach = a.radius + b.radius;
  return orientation_detail::view(separation.dot(a.axis), separation.dot(b.axis),
                                  a.axis.dot(b.axis), separation.squaredNorm(),
                                  a.axis.cross(b.axis).squaredNorm(), a.halfLength, b.halfLength,
                                  b.radius, reach * reach);
}

}  // namespace scatter
