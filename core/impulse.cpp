#include "core/impulse.h"

#include "geometry/tolerances.h"

namespace scatter {

ContactImpulse resolveContact(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                              BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                              const Vec3& pointInertial, const Vec3& normal, double restitution) {
  return resolveContactAtArms(a, massA, dcmA, b, massB, dcmB, pointInertial - a.positionInertial,
                              pointInertial - b.positionInertial, normal, restitution);
}

ContactImpulse resolveContactWithLever(BodyState& a, BodyState& b, const ContactLever& lever,
                                       const Vec3& normal, double restitution) {
  const Vec3 normalA = -normal;  // [18]
  const Vec3& normalB = normal;
  ContactImpulse result;
  result.approachSpeed = approachSpeed(normalA, a.velocityInertial, lever.armA, a.omegaBody,
                                       normalB, b.velocityInertial, lever.armB, b.omegaBody);
  // Separating (or NaN): nothing to do, and no need of the scale (tol x scale >= 0).
  if (!(result.approachSpeed > 0.0)) return result;
  const double velocityScale = a.velocityInertial.norm() + b.velocityInertial.norm() +
                               a.omegaBody.norm() * lever.armLengthA +
                               b.omegaBody.norm() * lever.armLengthB;
  if (!(result.approachSpeed > tolerance::kApproachSpeed * velocityScale)) return result;
  result.impulse = (1.0 + restitution) * result.approachSpeed / lever.effectiveInverseMass;
  result.applied = true;
  applyImpulse(a, lever.inverseMassA, result.impulse, normalA, lever.jqA);
  applyImpulse(b, lever.inverseMassB, result.impulse, normalB, lever.jqB);
  return result;
}

ContactImpulse resolveContactAtArms(BodyState& a, const MassProperties& massA, const Mat3& dcmA,
                                    BodyState& b, const MassProperties& massB, const Mat3& dcmB,
                                    const Vec3& armInertialA, const Vec3& armInertialB,
                                    const Vec3& normal, double restitution) {
  return resolveContactWithLever(
      a, b, contactLever(massA, dcmA, armInertialA, massB, dcmB, armInertialB, normal), normal,
      restitution);
}

}  // namespace scatter
