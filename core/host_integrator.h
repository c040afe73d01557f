// The 6DOF host integrator used by the CLI and the tests (the collision service does not
// depend on it). Translation under constant gravity is integrated exactly; attitude is a unit
// quaternion and the body-axis angular momentum H = I w follows Euler's equations for a full
// (asymmetric, non-principal) inertia tensor, torque free:
//   dH/dt = H x w,  w = J H,  dq/dt = q (0, w) / 2,
// by classical RK4 on (q, H) with the quaternion renormalised after each step (so |q| = 1 to
// round-off however long the run: 1e6 steps hold it to 4e-16, docs/stability.md).
//
// RK4's error grows as (|w| dt)^5: measured on a tumbling asymmetric body (docs/stability.md),
// the relative energy error per step is 1e-16 at |w| dt = 0.01, 1e-12 at 0.05 and 1e-6 at 0.5
// (where the attitude is off by 5e-5 rad a step). A step that turns the body by more than
// kMaxRotationPerSubstep is therefore split into equal substeps that each turn it by at most
// that (from |w| at the step's start), keeping the energy error per step near 3e-15 at any
// |w| dt. A step at or under the bound is one RK4 step, exactly as before.
#pragma once

#include "core/body_state.h"
#include "core/mass_properties.h"

namespace scatter {

// Largest |w| dt of one RK4 substep, rad.
inline constexpr double kMaxRotationPerSubstep = 0.02;

// Substeps beyond this (|w| dt above 81.92 rad a step) are not taken: the step is then done in
// kMaxSubsteps substeps, less accurately, and integrateBody says so (the host should warn:
// core/simulation.h counts such steps).
inline constexpr int kMaxSubsteps = 4096;

struct IntegrationStep {
  int substeps = 1;
  bool substepLimitReached = false;  // |w| dt needed more than kMaxSubsteps
};

// The number of RK4 substeps integrateBody takes for this rotation |w| dt.
IntegrationStep substepsFor(double rotationPerStep);

IntegrationStep integrateBody(BodyState& state, const MassProperties& mass, const Vec3& gravity,
                              double dt);

// Kinetic energy (1/2) m u.u + (1/2) w.I w.
double kineticEnergy(const BodyState& state, const MassProperties& mass);

// Angular momentum about the inertial origin: m x cross u + b^T I w.
Vec3 angularMomentumAboutOrigin(const BodyState& state, const MassProperties& mass);

}  // namespace scatter
