// The README's "Five minutes with the C++ API", as a program that builds and runs (CTest runs
// it as examples_embed_host_loop): a host 6DOF loop that owns its states and hands them to
// the collision service at the end of each step.
#include <cstdio>
#include <vector>

#include "core/collision_service.h"
#include "core/host_integrator.h"
#include "geometry/revolution_profile.h"

using namespace scatter;

int main() {
  // Two submunitions side by side, closing at 2 m/s.
  const RevolutionProfile profile{{{-0.15, 0.022}, {-0.11, 0.03}, {0.06, 0.03}, {0.15, 0.0}}};

  CollisionService service({.restitution = 0.8});
  auto shape = makeChainShape(chainFromProfile(profile, 12).chain);  // shared by identical bodies
  const Mat3 inertia = Vec3(2e-5, 4e-4, 4e-4).asDiagonal();
  const int n = 2;
  for (int i = 0; i < n; ++i) service.addBody(shape, makeMassProperties(0.5, inertia));

  std::vector<BodyState> states(n);  // the host's own: position, attitude, velocity, omegaBody
  states[0].positionInertial = {0, 0, 0.07};
  states[0].velocityInertial = {0, 0, -1};
  states[1].velocityInertial = {0, 0, 1};

  const double dt = 1e-5;
  int impulses = 0;
  CollisionReport report;  // handed back every step: its arrays are allocated once
  for (double t = 0; t < 0.01; t += dt) {
    for (int i = 0; i < n; ++i)  // the host's 6DOF step (here the CLI's own integrator)
      integrateBody(states[i], service.massProperties(i), Vec3::Zero(), dt);
    service.collide(states, report);  // velocities updated in place
    for (const AppliedImpulse& j : report.impulses) {
      const Contact& c = report.contacts[j.contactIndex];
      std::printf("t = %.5f s: bodies %d and %d, G = %.6f N s at z = %.5f m\n", t, c.bodyA,
                  c.bodyB, j.impulse, c.pointInertial.z());
      ++impulses;
    }
  }
  // The contact lies off the c.g.s (the noses make the profile asymmetric), so the first
  // impulse also pitches the bodies and the far end may touch in the next steps: a few
  // impulses, each exact. Momentum is conserved to round-off, and the bodies separate.
  const double separating = states[0].velocityInertial.z() - states[1].velocityInertial.z();
  const Vec3 momentum = 0.5 * (states[0].velocityInertial + states[1].velocityInertial);
  std::printf("%d impulses; separating at %.6f m/s; total momentum %.3g N s\n", impulses,
              separating, momentum.norm());
  return impulses >= 1 && separating > 0.0 && momentum.norm() < 1e-12 ? 0 : 1;
}
