#include "core/impulse.h"

#include "geometry/tolerances.h"

namespace scatter {

ContactImpulse resolveContact(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                              BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                              const Vec3& pointInertial, const Vec3& normal, double restitution) {
  return resolveContactAtArms(a, massA, dcmA, b, massB, dcmB, pointInertial - a.positionInertial,
                              pointInertial - b.positionInertial, normal, restitution);
}

ContactImpulse resolveContactAtArms(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                                    BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                                    const Vec3& armInertialA, const Vec3& armInertialB,
                                    const Vec3& normal, double restitution) {
  const Vec3 normalA = -normal;  // [18]
  const Vec3& normalB = normal;
  const Vec3 armA = impulseMomentArm(dcmA, armInertialA, normalA);
  const Vec3 armB = impulseMomentArm(dcmB, armInertialB, normalB);

  ContactImpulse result;
  result.approachSpeed = approachSpeed(normalA, a.velocityInertial, armA, a.omegaBody, normalB,
                                       b.velocityInertial, armB, b.omegaBody);
  const double velocityScale = a.velocityInertial.norm() + b.velocityInertial.norm() +
                               a.omegaBody.norm() * armInertialA.norm() +
                               b.omegaBody.norm() * armInertialB.norm();
  if (!(result.approachSpeed > tolerance::kApproachSpeed * velocityScale)) return result;

  // J q once per body: [36] and [35] read the same (refined for ill-conditioned I, which costs).
  const Vec3 jqA = inverseInertiaTimes(massA, armA);
  const Vec3 jqB = inverseInertiaTimes(massB, armB);
  result.impulse = impulseMagnitudeFromJq(restitution, result.approachSpeed, massA.inverseMass,
                                          massB.inverseMass, armA, jqA, armB, jqB);
  result.applied = true;
  applyImpulse(a, massA, result.impulse, normalA, jqA);
  applyImpulse(b, massB, result.impulse, normalB, jqB);
  return result;
}

}  // namespace scatter
