// Mass, inertia tensor I and its inverse J [26] of a rigid body, about the c.g. in body axes.
#pragma once

#include <optional>
#include <string>

#include "geometry/types.h"

namespace scatter {

// Above this condition number of I, J v is refined (inverseInertiaTimes): J alone is then
// good to about 4e-16 x cond relative (measured, docs/stability.md), i.e. 4e-13 here. A
// uniform rod (I3/I1 = L^2 / 6 r^2 + 1/2) stays under it up to L/r = 77 and pays nothing.
inline constexpr double kRefineInertiaCondition = 1e3;

struct MassProperties {
  double mass = 1.0;
  double inverseMass = 1.0;
  Mat3 inertiaBody = Mat3::Identity();
  Mat3 inverseInertiaBody = Mat3::Identity();  // J [26]
  double inertiaCondition = 1.0;               // largest / smallest principal moment
};

// Why `inertia` is not a physical inertia tensor, or nullopt if it is: not finite, not
// symmetric (beyond 1e-12 of its largest entry), not positive definite, or principal moments
// that break the triangle inequality I1 + I2 >= I3 (beyond 1e-9 relative: a thin disc
// sits on the bound and must pass).
std::optional<std::string> inertiaProblem(const Mat3& inertia);

// Validated construction; throws std::invalid_argument with the reason. J is formed from the
// eigen-decomposition V diag(1/lambda) V^T.
MassProperties makeMassProperties(double mass, const Mat3& inertiaBody);

// J v = I^-1 v [26] (w = J H, and J q in [35]-[36]) to the digits of the given I. A turned,
// badly conditioned tensor (a slender rod, cond = I3/I1 up to 1e12) keeps its small moment
// only in the cancellation of its entries, and any factorisation of I in double, J from the
// eigen-decomposition or LDLT alike, loses cond x eps of it (1e-4 relative at cond 1e12,
// measured against a __float128 solve). Above kRefineInertiaCondition, J v is therefore
// refined: x += J (v - I x) with the residual formed exactly (Dekker products, compensated
// sums), until the correction is below an ulp of x (at most 8 rounds; 3 at cond 1e12).
Vec3 refinedInverseInertiaTimes(const MassProperties& mass, const Vec3& v);

inline Vec3 inverseInertiaTimes(const MassProperties& mass, const Vec3& v) {
  if (mass.inertiaCondition <= kRefineInertiaCondition) return mass.inverseInertiaBody * v;
  return refinedInverseInertiaTimes(mass, v);
}

}  // namespace scatter
