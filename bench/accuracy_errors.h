// Errors of one model's contact against the reference of a ContactCase: the contact itself,
// and the collision resolved with core/impulse.h (model.md [24], [33]-[36]) for the same
// masses and velocities. Header-only (the tests use it too).
#pragma once

#include <cmath>
#include <optional>

#include "bench/accuracy_cases.h"
#include "core/impulse.h"
#include "geometry/chain_contact.h"

namespace scatter::accuracy {

inline constexpr double kRestitution = 0.5;

// Mass properties and c.g. of the body (uniform density), shared by every model.
struct BodyMass {
  MassProperties mass;
  double centroidX = 0.0;  // c.g. on the body x axis, m
};
inline BodyMass bodyMass(const RevolutionBody& body, double density = 7800.0) {
  const RevolutionMassProperties p = revolutionMassProperties(profileOf(body));
  Mat3 inertia = Mat3::Zero();
  inertia.diagonal() << p.axialInertia, p.transverseInertia, p.transverseInertia;
  return {makeMassProperties(density * p.volume, density * inertia), p.centroidX};
}

struct Collision {
  bool found = false;
  double impulse = 0.0;  // G, N s
  BodyState a, b;        // after
};

inline BodyState stateBefore(const Placement& p, const Vec3& velocity, const Vec3& omegaBody,
                             double centroidX) {
  BodyState s;
  s.positionInertial = p.origin + centroidX * p.axis();
  s.orientation = Quat(p.rotation);
  s.velocityInertial = velocity;
  s.omegaBody = omegaBody;
  return s;
}

inline Collision resolve(const ContactCase& c, const BodyMass& m, const Vec3& point,
                         const Vec3& normal) {
  Collision out;
  out.found = true;
  out.a = stateBefore(c.a, c.velocityA, c.omegaBodyA, m.centroidX);
  out.b = stateBefore(c.b, c.velocityB, c.omegaBodyB, m.centroidX);
  out.impulse = resolveContact(out.a, m.mass, c.a.rotation.transpose(), out.b, m.mass,
                               c.b.rotation.transpose(), point, normal, kRestitution)
                    .impulse;
  return out;
}

inline Collision referenceCollision(const ContactCase& c, const BodyMass& m) {
  return resolve(c, m, c.point, c.normal);
}

struct CaseErrors {
  bool found = false;
  double point = 0.0;    // |p - p_ref|, m
  double normalDeg = 0.0;  // angle between normals, degrees
  double depth = 0.0;    // |depth - depth_ref|, m
  double impulse = 0.0;  // |G - G_ref| / G_ref (1 for a missed contact)
  // Largest over both bodies of |u+ - u+_ref|, over the larger |u+_ref - u-| (the error of
  // the velocity change), and the same for the body rates: 1 for a missed contact.
  double velocity = 0.0;
  double rate = 0.0;
};

inline double angleDeg(const Vec3& u, const Vec3& v) {
  return std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / meshgen::kPi;
}

inline CaseErrors caseErrors(const ContactCase& c, const BodyMass& m, const Collision& reference,
                             const std::optional<ElementContact>& contact) {
  CaseErrors e;
  Collision got;
  got.a = stateBefore(c.a, c.velocityA, c.omegaBodyA, m.centroidX);
  got.b = stateBefore(c.b, c.velocityB, c.omegaBodyB, m.centroidX);
  if (contact) {
    e.found = true;
    e.point = (contact->point - c.point).norm();
    e.normalDeg = angleDeg(contact->normal, c.normal);
    e.depth = std::abs(contact->depth - c.depth);
    got = resolve(c, m, contact->point, contact->normal);
  }
  e.impulse = std::abs(got.impulse - reference.impulse) / reference.impulse;
  // One scale for both bodies (the larger reference change), so a body whose rate barely
  // changes does not divide by zero.
  auto relative = [](const Vec3& afterA, const Vec3& refA, const Vec3& beforeA, const Vec3& afterB,
                     const Vec3& refB, const Vec3& beforeB) {
    const double scale = std::max((refA - beforeA).norm(), (refB - beforeB).norm());
    return std::max((afterA - refA).norm(), (afterB - refB).norm()) / scale;
  };
  e.velocity = relative(got.a.velocityInertial, reference.a.velocityInertial, c.velocityA,
                        got.b.velocityInertial, reference.b.velocityInertial, c.velocityB);
  e.rate = relative(got.a.omegaBody, reference.a.omegaBody, c.omegaBodyA, got.b.omegaBody,
                    reference.b.omegaBody, c.omegaBodyB);
  return e;
}

}  // namespace scatter::accuracy
