// Momentum exchange of a frictionless collision with restitution, model.md section 3
// ([24], [33]-[36]). Exact: total linear momentum, angular momentum about any fixed point
// and (for CR = 1) kinetic energy are conserved to round-off.
//
// Contract: n is B's outward unit normal at the contact point, pointing from B towards A.
// The impulse on A is +G n and on B -G n, G >= 0. `dcm` is b of model.md (inertial to body).
#pragma once

#include "core/body_state.h"
#include "core/mass_properties.h"

namespace scatter {

// q = b (r x n_body) [24]: the impulse moment arm in body axes.
inline Vec3 impulseMomentArm(const Mat3& dcm, const Vec3& armInertial, const Vec3& normalOfBody) {
  return dcm * armInertial.cross(normalOfBody);
}

// S = n_A.u_A + n_B.u_B + q_A.w_A + q_B.w_B [33]; > 0 means the contact points approach.
inline double approachSpeed(const Vec3& normalA, const Vec3& velocityA, const Vec3& armA,
                            const Vec3& omegaA, const Vec3& normalB, const Vec3& velocityB,
                            const Vec3& armB, const Vec3& omegaB) {
  return normalA.dot(velocityA) + normalB.dot(velocityB) + armA.dot(omegaA) + armB.dot(omegaB);
}

// G = (1 + CR) S / (1/m_A + 1/m_B + q_A.J_A q_A + q_B.J_B q_B) [36], from J q of each body
// (formed once per contact: [35] applies the same J q).
inline double impulseMagnitudeFromJq(double restitution, double approach, double inverseMassA,
                                     double inverseMassB, const Vec3& armA, const Vec3& jqA,
                                     const Vec3& armB, const Vec3& jqB) {
  const double effectiveInverseMass = inverseMassA + inverseMassB + armA.dot(jqA) + armB.dot(jqB);
  return (1.0 + restitution) * approach / effectiveInverseMass;
}

// The same with J given as a matrix (the paper's form [36]).
inline double impulseMagnitude(double restitution, double approach, double inverseMassA,
                               double inverseMassB, const Vec3& armA, const Mat3& inverseInertiaA,
                               const Vec3& armB, const Mat3& inverseInertiaB) {
  return impulseMagnitudeFromJq(restitution, approach, inverseMassA, inverseMassB, armA,
                                inverseInertiaA * armA, armB, inverseInertiaB * armB);
}

// u+ = u - G n_body / m [34]; w+ = w - G J q [35] (H+ = H - G q in body axes), with J q
// formed by inverseInertiaTimes (refined for badly conditioned tensors: a slender rod's
// q.J q keeps its digits at cond 1e12).
inline void applyImpulse(BodyState& state, const MassProperties& mass, double impulse,
                         const Vec3& normalOfBody, const Vec3& jq) {
  state.velocityInertial -= (impulse * mass.inverseMass) * normalOfBody;
  state.omegaBody -= impulse * jq;
}

struct ContactImpulse {
  double approachSpeed = 0.0;  // S before the impulse, m/s
  double impulse = 0.0;        // G, N s (0 when not approaching)
  bool applied = false;
};

// One contact between A and B at `pointInertial` with normal `normal` (B towards A): computes
// S and, if the pair approaches (S above kApproachSpeed of the pair's velocity scale), applies
// G to both states. A pair that overlaps but separates gets nothing.
ContactImpulse resolveContact(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                              BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                              const Vec3& pointInertial, const Vec3& normal, double restitution);

// The same with the moment arms r_A = c - R_A and r_B = c - R_B (inertial) given [24]: what
// the collision service uses, as it forms the arms from positions relative to the bodies, so
// bodies far from the inertial origin keep the digits of their arms.
ContactImpulse resolveContactAtArms(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                                    BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                                    const Vec3& armInertialA, const Vec3& armInertialB,
                                    const Vec3& normal, double restitution);

}  // namespace scatter
