#include "core/host_integrator.h"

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

AttitudeRate attitudeRate(const Eigen::Vector4d& q, const Vec3& momentum, const Mat3& inverseInertia) {
  const Vec3 omega = inverseInertia * momentum;
  return {quaternionRate(q, omega), momentum.cross(omega)};
}

}  // namespace

void integrateBody(BodyState& state, const MassProperties& mass, const Vec3& gravity, double dt) {
  state.positionInertial += dt * state.velocityInertial + (0.5 * dt * dt) * gravity;
  state.velocityInertial += dt * gravity;

  const Mat3& J = mass.inverseInertiaBody;
  const Eigen::Vector4d q0(state.orientation.w(), state.orientation.x(), state.orientation.y(),
                           state.orientation.z());
  const Vec3 h0 = mass.inertiaBody * state.omegaBody;
  const AttitudeRate k1 = attitudeRate(q0, h0, J);
  const AttitudeRate k2 =
      attitudeRate(q0 + 0.5 * dt * k1.quaternionRate, h0 + 0.5 * dt * k1.momentumRate, J);
  const AttitudeRate k3 =
      attitudeRate(q0 + 0.5 * dt * k2.quaternionRate, h0 + 0.5 * dt * k2.momentumRate, J);
  const AttitudeRate k4 = attitudeRate(q0 + dt * k3.quaternionRate, h0 + dt * k3.momentumRate, J);
  const Eigen::Vector4d q1 = q0 + (dt / 6.0) * (k1.quaternionRate + 2.0 * k2.quaternionRate +
                                                2.0 * k3.quaternionRate + k4.quaternionRate);
  const Vec3 h1 = h0 + (dt / 6.0) * (k1.momentumRate + 2.0 * k2.momentumRate +
                                     2.0 * k3.momentumRate + k4.momentumRate);
  state.orientation = Quat(q1(0), q1(1), q1(2), q1(3)).normalized();
  state.omegaBody = J * h1;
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
