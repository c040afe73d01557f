// The 6DOF host integrator used by the CLI and the tests (the collision service does not
// depend on it). Translation under constant gravity is integrated exactly; attitude is a unit
// quaternion and the body-axis angular momentum H = I w follows Euler's equations for a full
// (asymmetric, non-principal) inertia tensor, torque free:
//   dH/dt = H x w,  w = J H,  dq/dt = q (0, w) / 2,
// by classical RK4 on (q, H) with the quaternion renormalised after each step. RK4's local
// error is O((|w| dt)^5): at |w| dt = 1e-3 energy and |H| hold to round-off over 1e5 steps.
#pragma once

#include "core/body_state.h"
#include "core/mass_properties.h"

namespace scatter {

void integrateBody(BodyState& state, const MassProperties& mass, const Vec3& gravity, double dt);

// Kinetic energy (1/2) m u.u + (1/2) w.I w.
double kineticEnergy(const BodyState& state, const MassProperties& mass);

// Angular momentum about the inertial origin: m x cross u + b^T I w.
Vec3 angularMomentumAboutOrigin(const BodyState& state, const MassProperties& mass);

}  // namespace scatter
