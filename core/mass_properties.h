// Mass, inertia tensor I and its inverse J [26] of a rigid body, about the c.g. in body axes.
#pragma once

#include <optional>
#include <string>

#include "geometry/types.h"

namespace scatter {

struct MassProperties {
  double mass = 1.0;
  double inverseMass = 1.0;
  Mat3 inertiaBody = Mat3::Identity();
  Mat3 inverseInertiaBody = Mat3::Identity();  // J [26]
};

// Why `inertia` is not a physical inertia tensor, or nullopt if it is: not finite, not
// symmetric (beyond 1e-12 of its largest entry), not positive definite, or principal moments
// that break the triangle inequality I1 + I2 >= I3 (beyond 1e-9 relative: a thin disc
// sits on the bound and must pass).
std::optional<std::string> inertiaProblem(const Mat3& inertia);

// Validated construction; throws std::invalid_argument with the reason. J is formed from the
// eigen-decomposition V diag(1/lambda) V^T, which keeps every digit the principal moments
// have even for badly conditioned tensors (an explicit 3x3 cofactor inverse does not).
MassProperties makeMassProperties(double mass, const Mat3& inertiaBody);

}  // namespace scatter
