// Test support for the extremes suite: sphere-chain rods, their mass properties, and
// conservation totals of a set of bodies (model.md section 3).
#pragma once

#include <vector>

#include "core/collision_service.h"
#include "core/host_integrator.h"
#include "geometry/sphere_chain.h"

namespace scatter::testing {

// A rod of `count` spheres of radius r at spacing r along x, centred on its c.g.
inline SphereChain rodChain(int count, double r) {
  std::vector<ChainSphere> spheres;
  for (int k = 0; k < count; ++k) spheres.push_back({(k - 0.5 * (count - 1)) * r, r});
  return makeSphereChain(spheres);
}

// A uniform solid rod of that length and radius (principal axes along the body axes).
inline MassProperties rodMass(double mass, double length, double r) {
  const double transverse = mass * length * length / 12 + 0.25 * mass * r * r;
  return makeMassProperties(mass, Vec3(0.5 * mass * r * r, transverse, transverse).asDiagonal());
}

struct Totals {
  Vec3 momentum = Vec3::Zero();
  Vec3 angularMomentum = Vec3::Zero();  // about `about`
  double energy = 0.0;
  double momentumScale = 0.0;  // sum of |m u|
  double angularScale = 0.0;   // sum of m |x - c| |u| + |I w|
};

inline Totals totals(const CollisionService& service, const std::vector<BodyState>& states,
                     const Vec3& about) {
  Totals t;
  for (int i = 0; i < service.bodyCount(); ++i) {
    const MassProperties& m = service.massProperties(i);
    const BodyState& s = states[i];
    t.momentum += m.mass * s.velocityInertial;
    t.momentumScale += m.mass * s.velocityInertial.norm();
    const Vec3 arm = s.positionInertial - about;
    const Vec3 spin = rotationBodyToInertial(s) * (m.inertiaBody * s.omegaBody);
    t.angularMomentum += m.mass * arm.cross(s.velocityInertial) + spin;
    t.angularScale += m.mass * arm.norm() * s.velocityInertial.norm() + spin.norm();
    t.energy += kineticEnergy(s, m);
  }
  return t;
}

// Velocity of body `s`'s material point at `point` [33]: u + (b^T w) x r.
inline Vec3 pointVelocity(const BodyState& s, const Vec3& point) {
  return s.velocityInertial + (rotationBodyToInertial(s) * s.omegaBody).cross(point - s.positionInertial);
}

}  // namespace scatter::testing

namespace scatter::testing {
// The same from the arm r = point - x (formed without the far-from-origin point).
inline Vec3 pointVelocityAtArm(const BodyState& s, const Vec3& arm) {
  return s.velocityInertial + (rotationBodyToInertial(s) * s.omegaBody).cross(arm);
}
}  // namespace scatter::testing
