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
  return resolveContactWithLever(
      a, b, contactLever(massA, dcmA, armInertialA, massB, dcmB, armInertialB, normal), normal,
      restitution);
}

}  // namespace scatter
