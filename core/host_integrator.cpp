#include "core/host_integrator.h"

#include <cmath>

namespace scatter {
namespace {

struct AttitudeRate {
  Eigen::Vector4d quaternionRate;  // (w, x, y, z)
  Vec3 momentumRate;               // dH/dt, body axes
};

// q (0, w) / 2 with q = (w, x, y, z) as a 4-vector.
Eigen::Vector4d quaternionRate(const Eigen::Vector4d& q, const Vec3& omega) {
  return 0.5 * Eigen::Vector4d(-q(1) * omega(0) - q(2) * omega(1) - q(3) * omega(2),
                               q(0) * omega(0) + q(2) * omega(2) - q(3) * omega(1),
                               q(0) * omega(1) + q(3) * omega(0) - q(1) * omega(2),
                               q(0) * omega(2) + q(1) * omega(1) - q(2) * omega(0));
}

AttitudeRate attitudeRate(const Eigen::Vector4d& q, const Vec3& momentum, const MassProperties& mass) {
  const Vec3 omega = inverseInertiaTimes(mass, momentum);  // w = J H [26]
  return {quaternionRate(q, omega), momentum.cross(omega)};
}

// One classical RK4 step of (q, H), q renormalised.
void attitudeStep(Eigen::Vector4d& q0, Vec3& h0, const MassProperties& mass, double dt) {
  const AttitudeRate k1 = attitudeRate(q0, h0, mass);
  const AttitudeRate k2 =
      attitudeRate(q0 + 0.5 * dt * k1.quaternionRate, h0 + 0.5 * dt * k1.momentumRate, mass);
  const AttitudeRate k3 =
      attitudeRate(q0 + 0.5 * dt * k2.quaternionRate, h0 + 0.5 * dt * k2.momentumRate, mass);
  const AttitudeRate k4 = attitudeRate(q0 + dt * k3.quaternionRate, h0 + dt * k3.momentumRate, mass);
  q0 += (dt / 6.0) * (k1.quaternionRate + 2.0 * k2.quaternionRate + 2.0 * k3.quaternionRate +
                      k4.quaternionRate);
  h0 += (dt / 6.0) * (k1.momentumRate + 2.0 * k2.momentumRate + 2.0 * k3.momentumRate +
                      k4.momentumRate);
  // Renormalised as a quaternion (the same rounding as before substeps existed).
  const Quat unit = Quat(q0(0), q0(1), q0(2), q0(3)).normalized();
  q0 = Eigen::Vector4d(unit.w(), unit.x(), unit.y(), unit.z());
}

}  // namespace

IntegrationStep substepsFor(double rotationPerStep) {
  IntegrationStep step;
  if (!(rotationPerStep > kMaxRotationPerSubstep)) return step;  // also NaN: one step, caught later
  const double needed = std::ceil(rotationPerStep / kMaxRotationPerSubstep);
  if (needed > kMaxSubsteps) {
    step.substeps = kMaxSubsteps;
    step.substepLimitReached = true;
  } else {
    step.substeps = static_cast<int>(needed);
  }
  return step;
}

IntegrationStep integrateBody(BodyState& state, const MassProperties& mass, const Vec3& gravity,
                              double dt) {
  state.positionInertial += dt * state.velocityInertial + (0.5 * dt * dt) * gravity;
  state.velocityInertial += dt * gravity;

  const IntegrationStep step = substepsFor(state.omegaBody.norm() * dt);
  Eigen::Vector4d q(state.orientation.w(), state.orientation.x(), state.orientation.y(),
                    state.orientation.z());
  Vec3 h = mass.inertiaBody * state.omegaBody;
  const double substep = dt / step.substeps;
  for (int k = 0; k < step.substeps; ++k) attitudeStep(q, h, mass, substep);
  state.orientation = Quat(q(0), q(1), q(2), q(3));
  state.omegaBody = inverseInertiaTimes(mass, h);
  return step;
}

double kineticEnergy(const BodyState& state, const MassProperties& mass) {
  return 0.5 * mass.mass * state.velocityInertial.squaredNorm() +
         0.5 * state.omegaBody.dot(mass.inertiaBody * state.omegaBody);
}

Vec3 angularMomentumAboutOrigin(const BodyState& state, const MassProperties& mass) {
  return mass.mass * state.positionInertial.cross(state.velocityInertial) +
         rotationBodyToInertial(state) * (mass.inertiaBody * state.omegaBody);
}

}  // namespace scatter
