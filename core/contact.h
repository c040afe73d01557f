// A contact found by the collision service between two registered bodies.
#pragma once

#include <cstdint>

#include "geometry/types.h"

namespace scatter {

using BodyId = int;

struct Contact {
  BodyId bodyA = 0;               // bodyA < bodyB
  BodyId bodyB = 0;
  Vec3 pointInertial = Vec3::Zero();
  Vec3 normalInertial = Vec3::UnitZ();  // unit, B's outward normal, B towards A [11]
  double depth = 0.0;                   // largest element overlap, m
  int touchingElementPairs = 0;
  // The moment arms r_A = c - R_A, r_B = c - R_B of [24], inertial axes, formed from
  // positions relative to the bodies (not by subtracting pointInertial, which at 1e7 m from
  // the origin has lost 9 digits of a 10 cm arm).
  Vec3 armA = Vec3::Zero();
  Vec3 armB = Vec3::Zero();
};

// One impulse applied by the resolution loop (a pair may get several in one call).
struct AppliedImpulse {
  int contactIndex = 0;  // into CollisionReport::contacts
  BodyId bodyA = 0;
  BodyId bodyB = 0;
  double approachSpeed = 0.0;  // S before it, m/s
  double impulse = 0.0;        // G > 0, N s; the impulse on A is +G n
  int sweep = 0;               // 0-based sweep of the resolution loop
};

}  // namespace scatter
