// Seeded random rigid bodies for the core tests: full (non-diagonal) asymmetric inertia
// tensors, spinning, arbitrarily oriented.
#pragma once

#include <algorithm>

#include "core/body_state.h"
#include "core/mass_properties.h"
#include "tests/geometry/test_random.h"

namespace scatter::testing {

// Principal moments drawn inside the triangle inequality (I1 + I2 >= I3), distinct, then
// turned by a random rotation: every entry of the tensor is non-zero.
inline Mat3 randomInertia(Random& rng, double scale) {
  double m[3];
  for (;;) {
    for (double& v : m) v = scale * rng.uniform(0.2, 1.0);
    std::sort(m, m + 3);
    if (m[0] + m[1] >= m[2] * 1.01 && m[1] - m[0] > 0.02 * scale && m[2] - m[1] > 0.02 * scale) break;
  }
  const Mat3 q = rng.rotation().toRotationMatrix();
  return q * Vec3(m[0], m[1], m[2]).asDiagonal() * q.transpose();
}

inline MassProperties randomMass(Random& rng) {
  const double mass = std::exp(rng.uniform(std::log(0.1), std::log(10.0)));
  const double size = rng.uniform(0.1, 1.0);
  return makeMassProperties(mass, randomInertia(rng, mass * size * size));
}

inline BodyState randomState(Random& rng, double box) {
  BodyState s;
  s.positionInertial = rng.inBox(box);
  s.orientation = rng.rotation();
  s.velocityInertial = rng.inBall(10.0);
  s.omegaBody = rng.inBall(20.0);
  return s;
}

inline MassProperties solidSphereMass(double mass, double radius) {
  return makeMassProperties(mass, Mat3::Identity() * (0.4 * mass * radius * radius));
}

}  // namespace scatter::testing
