// Time-step safety (issue 4 item 5): the static interference model of model.md section 1
// checks overlap only at the end of each step, so a pair that closes by more than its
// thickness within one step can pass through unseen ("tunnelling"). This finds the pairs at
// risk from the states at the start of a step, and offers the continuous check: the time of
// impact by conservative advancement, where the impulse of [36] is then applied.
//
// Definitions (inertial frame, SI):
// - reach of a body: the radius of the sphere about its c.g. that holds all of it,
//   |c_sphere| + r_sphere of its bounding sphere.
// - thickness of a body: min(2 r, L) of its bounding cylinder (model.md section 1, stage 2),
//   the width a body passing through it must cross: a sphere's diameter, a rod's diameter, a
//   disc's thickness. For tapered bodies it is the width of the thickest section (an upper
//   bound on the thinnest width), so a pass through a thin tip is not flagged.
// - travel of a pair over dt: (|u_A - u_B| + |w_A| reach_A + |w_B| reach_B) dt, a bound on
//   how far any point of A moves relative to any point of B (a centred sphere's spin moves
//   none of its surface, so it counts 0). Uniform gravity moves both alike and adds nothing.
// - a pair is at risk when its reach spheres can meet within the step (the closest approach
//   of the c.g.s over [0, dt] on their straight paths is at most reach_A + reach_B) and its
//   travel exceeds kTunnellingFraction of the thinner body's thickness: then a step can carry
//   one body more than that fraction of the way through the other between two checks.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "core/collision_service.h"

namespace scatter {

// Half the thinner body's thickness: beyond it the end-of-step overlap can be deeper than
// half the body, where the element test's normal may already point out of the far side.
inline constexpr double kTunnellingFraction = 0.5;

// The continuous check stops advancing when the bodies are closer than this fraction of the
// thinner thickness (the contact is then taken there), and gives up after
// kMaxAdvancementIterations rounds (the end-of-step check then sees the pair as usual).
inline constexpr double kImpactDistanceFraction = 1e-3;
inline constexpr int kMaxAdvancementIterations = 100;

double bodyReach(const Shape& shape);
// kImpactDistanceFraction of the thinner body's thickness: where the continuous check takes
// the contact of the pair (a, b).
double impactDistance(const CollisionService& service, BodyId a, BodyId b);
// min over t in [0, dt] of |separation + t relativeVelocity|.
double closestApproach(const Vec3& separation, const Vec3& relativeVelocity, double dt);
double bodyThickness(const Shape& shape);

struct TunnellingRisk {
  BodyId bodyA = 0;  // bodyA < bodyB
  BodyId bodyB = 0;
  double travel = 0.0;     // bound on the relative motion over the step, m
  double thickness = 0.0;  // the thinner body's thickness, m
};

// The pairs at risk over a step of dt from `statesBefore` (the states at the step's start),
// sorted by (bodyA, bodyB). Candidate pairs come from GridBroadphase::pairs over each body's
// swept reach sphere (centre at the c.g. half way through the step, radius reach + |u| dt/2);
// a scene whose fastest body cannot close a fraction of the thinnest body's thickness is
// answered in O(N) without the grid.
std::vector<TunnellingRisk> tunnellingRisks(const CollisionService& service,
                                            std::span<const BodyState> statesBefore, double dt,
                                            double fraction = kTunnellingFraction);

// Where and when a pair first comes within kImpactDistanceFraction of its thickness.
struct TimeOfImpact {
  double time = 0.0;      // s after the start states
  double distance = 0.0;  // m, the separation then (>= 0)
  int iterations = 0;
  BodyState stateA, stateB;  // the two bodies then (the host's motion: integrateBody by time)
  Contact contact;           // at those states: point, normal (B towards A), arms [24]
};

// Conservative advancement of the pair (a, b) from their states `a0`, `b0` over [0, dt]: at
// each round the exact separation d of the two bodies (sphere chains and canals, by their
// chains: every sphere pair's |R| - rho_k - rho_l [8]-[9]; meshes and mixed pairs:
// fclDistance) is divided by the travel rate, which bounds how fast d can shrink, so the
// advanced time never passes the first contact. The rotation part of the rate uses the larger |w| of the start and of the current
// round (|w| is constant torque-free for axisymmetric bodies). Nullopt when the pair is
// already within the distance at the start (the host resolves such a pair at once: see
// core/simulation.h), does not come within it before dt, or the rounds run out.
std::optional<TimeOfImpact> timeOfImpact(const CollisionService& service, BodyId a, BodyId b,
                                         const BodyState& a0, const BodyState& b0, double dt,
                                         const Vec3& gravity);

// The exact separation of two bodies at their states (> 0 apart, <= 0 touching or
// overlapping for sphere chains; 0 in contact for FCL), with the nearest points as a contact
// (point half way between them, normal from B's nearest point towards A's).
struct Separation {
  double distance = 0.0;
  Contact contact;
};
Separation bodySeparation(const CollisionService& service, BodyId a, BodyId b,
                          const BodyState& stateA, const BodyState& stateB);

}  // namespace scatter
