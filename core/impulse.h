// Momentum exchange of a frictionless collision with restitution, model.md section 3
// ([24], [33]-[36]). Exact: total linear momentum, angular momentum about any fixed point
// and (for CR = 1) kinetic energy are conserved to round-off.
//
// Contract: n is B's outward unit normal at the contact point, pointing from B towards A.
// The impulse on A is +G n and on B -G n, G >= 0. `dcm` is b of model.md (inertial to body).
#pragma once

#include "core/body_state.h"
#include "core/mass_properties.h"
#include "geometry/tolerances.h"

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

// The denominator of [36]: 1/m_A + 1/m_B + q_A.J_A q_A + q_B.J_B q_B.
inline double effectiveInverseMass(double inverseMassA, double inverseMassB, const Vec3& armA,
                                   const Vec3& jqA, const Vec3& armB, const Vec3& jqB) {
  return inverseMassA + inverseMassB + armA.dot(jqA) + armB.dot(jqB);
}

// G = (1 + CR) S / (1/m_A + 1/m_B + q_A.J_A q_A + q_B.J_B q_B) [36], from J q of each body
// (formed once per contact: [35] applies the same J q).
inline double impulseMagnitudeFromJq(double restitution, double approach, double inverseMassA,
                                     double inverseMassB, const Vec3& armA, const Vec3& jqA,
                                     const Vec3& armB, const Vec3& jqB) {
  return (1.0 + restitution) * approach /
         effectiveInverseMass(inverseMassA, inverseMassB, armA, jqA, armB, jqB);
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
inline void applyImpulse(BodyState& state, double inverseMass, double impulse,
                         const Vec3& normalOfBody, const Vec3& jq) {
  state.velocityInertial -= (impulse * inverseMass) * normalOfBody;
  state.omegaBody -= impulse * jq;
}
inline void applyImpulse(BodyState& state, const MassProperties& mass, double impulse,
                         const Vec3& normalOfBody, const Vec3& jq) {
  applyImpulse(state, mass.inverseMass, impulse, normalOfBody, jq);
}

// What [24], [33] and [36] read of a contact that stays fixed while it is resolved: the
// positions and attitudes do not change during the impulses, so the collision service forms
// this once per contact (where the contact is found, on the pair-test threads) and each
// evaluation of the resolution loop reads only the velocities.
struct ContactLever {
  Vec3 armA = Vec3::Zero(), armB = Vec3::Zero();  // q_A, q_B [24], body axes
  Vec3 jqA = Vec3::Zero(), jqB = Vec3::Zero();    // J q of each body, body axes [35]
  double effectiveInverseMass = 0.0;              // the denominator of [36]
  double inverseMassA = 0.0, inverseMassB = 0.0;
  double armLengthA = 0.0, armLengthB = 0.0;  // |r_A|, |r_B| (for the approach threshold)
};

// `dcmA`, `dcmB`: b of each body; arms r = c - R (inertial) and the normal of B, B towards A.
inline ContactLever contactLever(const MassProperties& massA, const Mat3& dcmA,
                                 const Vec3& armInertialA, const MassProperties& massB,
                                 const Mat3& dcmB, const Vec3& armInertialB, const Vec3& normal) {
  ContactLever l;
  l.armA = impulseMomentArm(dcmA, armInertialA, -normal);  // n_A = -n [18]
  l.armB = impulseMomentArm(dcmB, armInertialB, normal);
  // J q once per body: [36] and [35] read the same (refined for ill-conditioned I, which costs).
  l.jqA = inverseInertiaTimes(massA, l.armA);
  l.jqB = inverseInertiaTimes(massB, l.armB);
  l.inverseMassA = massA.inverseMass;
  l.inverseMassB = massB.inverseMass;
  l.effectiveInverseMass =
      effectiveInverseMass(l.inverseMassA, l.inverseMassB, l.armA, l.jqA, l.armB, l.jqB);
  l.armLengthA = armInertialA.norm();
  l.armLengthB = armInertialB.norm();
  return l;
}

// Two spheres centred on their c.g.s (Shape::isCentredSphere): the contact point lies on the
// line of centres [10] and n along it [11], so r x n = 0 and q = 0 exactly [24]. The rounded
// cross product of contactLever would leave a torque of round-off, and forming it reads both
// attitudes. The arm lengths stay: the approach threshold's velocity scale reads them.
inline ContactLever centredSpheresLever(const MassProperties& massA, const Vec3& armInertialA,
                                        const MassProperties& massB, const Vec3& armInertialB) {
  ContactLever l;
  l.inverseMassA = massA.inverseMass;
  l.inverseMassB = massB.inverseMass;
  l.effectiveInverseMass = l.inverseMassA + l.inverseMassB;  // q.J q = 0 for both [36]
  l.armLengthA = armInertialA.norm();
  l.armLengthB = armInertialB.norm();
  return l;
}

// centredSpheresLever's values with the contact's normal beside them, in one cache line: all
// that an evaluation of two centred spheres' contact reads besides the velocities (the
// collision service keeps these for the clustered contacts of a scene of centred spheres; its
// island sweeps at 10^6 spheres wait on every line they read).
struct alignas(64) CentredSpheresLever {
  Vec3 normal = Vec3::UnitZ();  // B's outward normal, B towards A [11]
  double effectiveInverseMass = 0.0;
  double inverseMassA = 0.0, inverseMassB = 0.0;
  double armLengthA = 0.0, armLengthB = 0.0;
};
static_assert(sizeof(CentredSpheresLever) == 64, "one cache line");

// `lever` from centredSpheresLever (its arms and J q are zero).
inline CentredSpheresLever withNormal(const ContactLever& lever, const Vec3& normal) {
  return {normal, lever.effectiveInverseMass, lever.inverseMassA, lever.inverseMassB,
          lever.armLengthA, lever.armLengthB};
}

struct ContactImpulse {
  double approachSpeed = 0.0;  // S before the impulse, m/s
  double impulse = 0.0;        // G, N s (0 when not approaching)
  bool applied = false;
};

namespace impulse_detail {

// One evaluation, [33] then [36] and [34]-[35], from the lever's parts.
inline ContactImpulse resolveWithLever(BodyState& a, BodyState& b, const Vec3& armA,
                                       const Vec3& jqA, const Vec3& armB, const Vec3& jqB,
                                       double effectiveInverseMass, double inverseMassA,
                                       double inverseMassB, double armLengthA,
                                       double armLengthB, const Vec3& normal,
                                       double restitution) {
  const Vec3 normalA = -normal;  // [18]
  const Vec3& normalB = normal;
  ContactImpulse result;
  result.approachSpeed = approachSpeed(normalA, a.velocityInertial, armA, a.omegaBody, normalB,
                                       b.velocityInertial, armB, b.omegaBody);
  // Separating (or NaN): nothing to do, and no need of the scale (tol x scale >= 0).
  if (!(result.approachSpeed > 0.0)) return result;
  const double velocityScale = a.velocityInertial.norm() + b.velocityInertial.norm() +
                               a.omegaBody.norm() * armLengthA + b.omegaBody.norm() * armLengthB;
  if (!(result.approachSpeed > tolerance::kApproachSpeed * velocityScale)) return result;
  result.impulse = (1.0 + restitution) * result.approachSpeed / effectiveInverseMass;
  result.applied = true;
  applyImpulse(a, inverseMassA, result.impulse, normalA, jqA);
  applyImpulse(b, inverseMassB, result.impulse, normalB, jqB);
  return result;
}

}  // namespace impulse_detail

// One contact between A and B at `pointInertial` with normal `normal` (B towards A): computes
// S and, if the pair approaches (S above kApproachSpeed of the pair's velocity scale), applies
// G to both states. A pair that overlaps but separates gets nothing.
ContactImpulse resolveContact(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                              BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                              const Vec3& pointInertial, const Vec3& normal, double restitution);

// One evaluation of a contact whose lever is formed: S [33] from the current velocities and,
// if the pair approaches, G [36] applied to both [34]-[35]. Inline: the collision service
// calls it for every evaluation, in its two hottest loops.
inline ContactImpulse resolveContactWithLever(BodyState& a, BodyState& b,
                                              const ContactLever& lever, const Vec3& normal,
                                              double restitution) {
  return impulse_detail::resolveWithLever(a, b, lever.armA, lever.jqA, lever.armB, lever.jqB,
                                          lever.effectiveInverseMass, lever.inverseMassA,
                                          lever.inverseMassB, lever.armLengthA,
                                          lever.armLengthB, normal, restitution);
}

// The same for two centred spheres: the zero arms and J q of centredSpheresLever still enter
// [33] and [35] (0 x w and w - G 0 are what the general lever computes, NaN for an infinite w
// included), so the bits are the general lever's.
inline ContactImpulse resolveContactWithLever(BodyState& a, BodyState& b,
                                              const CentredSpheresLever& lever,
                                              double restitution) {
  const Vec3 zero = Vec3::Zero();
  return impulse_detail::resolveWithLever(a, b, zero, zero, zero, zero,
                                          lever.effectiveInverseMass, lever.inverseMassA,
                                          lever.inverseMassB, lever.armLengthA,
                                          lever.armLengthB, lever.normal, restitution);
}

// The same with the moment arms r_A = c - R_A and r_B = c - R_B (inertial) given [24]: the
// arms formed from positions relative to the bodies, so bodies far from the inertial origin
// keep the digits of their arms.
ContactImpulse resolveContactAtArms(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                                    BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                                    const Vec3& armInertialA, const Vec3& armInertialB,
                                    const Vec3& normal, double restitution);

}  // namespace scatter
