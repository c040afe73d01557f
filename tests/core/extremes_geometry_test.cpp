// Numerical extremes, geometry (issue 4 item 4), through the collision service: exactly
// parallel, antiparallel and perpendicular axes and an axis along the separation vector (the
// orientation test's singular cases [5]-[6]); coincident sphere centres (the fallback normal
// of model.md section 2); slender rods (L/r = 1000) and flat discs (L/r = 1e-3, meshes).
// Each family is run over many seeded cases; each must find the contact the geometry has
// (the prefilters never reject it: all switches off gives the same contacts, bit for bit),
// give a unit, finite normal, and resolve it with the invariants of section 3 held:
// momentum 1e-13, angular momentum about a fixed point 1e-13, energy 1e-13 (CR = 1), the
// normal law 1e-12 (stated relative tolerances, as in extremes_mass_scale_test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/collision_service.h"
#include "core/mesh_body.h"
#include "tests/core/test_bodies.h"
#include "tests/core/test_chains.h"
#include "tests/core/test_prism_mesh.h"

namespace scatter {
namespace {

using testing::Random;

struct Scene {
  CollisionService service;
  std::vector<BodyState> states;
};

BodyState at(const Vec3& position, Random& rng, double speed = 3.0, double spin = 5.0) {
  BodyState s;
  s.positionInertial = position;
  s.velocityInertial = rng.inBall(speed);
  s.omegaBody = rng.inBall(spin);
  return s;
}

bool sameContacts(const std::vector<Contact>& x, const std::vector<Contact>& y) {
  if (x.size() != y.size()) return false;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (x[k].bodyA != y[k].bodyA || x[k].bodyB != y[k].bodyB || x[k].pointInertial != y[k].pointInertial ||
        x[k].normalInertial != y[k].normalInertial)
      return false;
  return true;
}

// The checks every case gets: the contacts with and without the prefilters, one contact
// expected; then, made approaching, the resolved invariants.
void checkCase(Scene& s, double restitution, int expectedContacts = 1) {
  CollisionService& service = s.service;
  const std::vector<Contact> on = service.findContacts(s.states);
  const HierarchySwitches saved = service.settings().switches;
  service.setSwitches({false, false, false});
  const std::vector<Contact> off = service.findContacts(s.states);
  service.setSwitches(saved);
  ASSERT_TRUE(sameContacts(on, off));
  ASSERT_EQ(static_cast<int>(on.size()), expectedContacts);
  for (const Contact& c : on) {
    ASSERT_TRUE(c.normalInertial.allFinite());
    ASSERT_NEAR(c.normalInertial.norm(), 1.0, 1e-15);
    ASSERT_TRUE(c.pointInertial.allFinite());
  }
  const Contact& c = on[0];
  auto closing = [&](const std::vector<BodyState>& st) {
    return c.normalInertial.dot(testing::pointVelocityAtArm(st[c.bodyA], c.armA) -
                                testing::pointVelocityAtArm(st[c.bodyB], c.armB));
  };
  if (closing(s.states) > 0)
    for (BodyState& st : s.states) {
      st.velocityInertial = -st.velocityInertial;
      st.omegaBody = -st.omegaBody;
    }
  const std::vector<BodyState> before = s.states;
  const CollisionReport r = service.collide(s.states);
  ASSERT_FALSE(r.impulses.empty());
  ASSERT_FALSE(r.sweepLimitReached);
  double impulse = 0.0;
  for (const AppliedImpulse& i : r.impulses) impulse += i.impulse;
  for (const BodyState& st : s.states) ASSERT_TRUE(st.velocityInertial.allFinite() && st.omegaBody.allFinite());
  const Vec3 about = before[0].positionInertial + Vec3(0.3, -0.2, 0.7);
  const testing::Totals t0 = testing::totals(service, before, about);
  const testing::Totals t1 = testing::totals(service, s.states, about);
  EXPECT_LE((t1.momentum - t0.momentum).norm(), 1e-13 * (t0.momentumScale + impulse));
  EXPECT_LE((t1.angularMomentum - t0.angularMomentum).norm(), 1e-13 * (t0.angularScale + t1.angularScale));
  if (restitution == 1.0) EXPECT_NEAR(t1.energy, t0.energy, 1e-13 * t0.energy);
  if (expectedContacts == 1) {
    const double speeds = testing::pointVelocityAtArm(before[c.bodyA], c.armA).norm() +
                          testing::pointVelocityAtArm(before[c.bodyB], c.armB).norm();
    EXPECT_NEAR(closing(s.states), -restitution * closing(before), 1e-12 * speeds);
  }
}

// Rods of 9 spheres of radius 0.1 at spacing 0.1 (0.9 m of axis), with their chain axis along
// an exact body direction given by `frame` (a signed permutation: the axes are exact).
Scene rodPair(const Mat3& frameB, double restitution) {
  Scene s{CollisionService(CollisionSettings{restitution, 1000, {}}), {}};
  const SphereChain chain = testing::rodChain(9, 0.1);
  s.service.addBody(makeChainShape(chain), testing::rodMass(1.0, 0.9, 0.1));
  s.service.addBody(makeChainShape(chain, frameB, Vec3::Zero()), testing::rodMass(2.0, 0.9, 0.1));
  return s;
}

const Mat3 kParallel = Mat3::Identity();
const Mat3 kAntiparallel = Vec3(-1, -1, 1).asDiagonal();
Mat3 perpendicularFrame() {  // the chain's x along body y, exactly
  Mat3 m;
  m << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  return m;
}

TEST(ExtremesGeometry, ParallelAndAntiparallelAxesSideBySide) {
  Random rng(41);
  for (const Mat3& frame : {kParallel, kAntiparallel}) {
    for (int i = 0; i < 200; ++i) {
      const double cr = i % 2 ? 1.0 : 0.0;
      Scene s = rodPair(frame, cr);
      // B beside A, 0.2 - depth apart across the axes, shifted along them by whole sphere
      // spacings (so sphere pairs face each other exactly) or at random.
      // A random shift needs the depth to beat the chain's bump between spheres (6.3 mm at
      // half a spacing, model.md section 2).
      const bool facing = i % 4 < 2;
      const double depth = facing ? rng.uniform(1e-6, 1e-2) : rng.uniform(7e-3, 2e-2);
      const double shift = facing ? 0.1 * rng.integer(-3, 3) : rng.uniform(-0.3, 0.3);
      const Vec3 across = i % 3 == 0 ? Vec3(0, 1, 0) : Vec3(0, std::cos(0.1 * i), std::sin(0.1 * i));
      s.states = {at(Vec3::Zero(), rng), at(Vec3(shift, 0, 0) + (0.2 - depth) * across, rng)};
      SCOPED_TRACE(i);
      const std::vector<Contact> found = s.service.findContacts(s.states);
      ASSERT_EQ(found.size(), 1u);
      // Facing sphere pairs side by side: the normal is across the axes, perpendicular to them
      // (at a random shift the chain's bumps tilt it, as the model has it).
      if (facing) EXPECT_LE(std::abs(found[0].normalInertial.x()), 1e-12);
      checkCase(s, cr);
    }
  }
}

TEST(ExtremesGeometry, PerpendicularAxesCrossing) {
  Random rng(42);
  for (int i = 0; i < 200; ++i) {
    const double cr = i % 2 ? 1.0 : 0.0;
    Scene s = rodPair(perpendicularFrame(), cr);
    const double depth = rng.uniform(1e-6, 1e-2);
    const Vec3 crossing(0.1 * rng.integer(-4, 4), 0.1 * rng.integer(-4, 4), 0.2 - depth);
    s.states = {at(Vec3::Zero(), rng), at(i % 2 ? crossing : Vec3(crossing.x(), crossing.y(), -crossing.z()), rng)};
    SCOPED_TRACE(i);
    checkCase(s, cr);
  }
}

// One body's axis along the separation vector: end to end (both axes along it, parallel and
// antiparallel) and T-bone (A's along it, B's perpendicular).
TEST(ExtremesGeometry, AxisAlongTheSeparationVector) {
  Random rng(43);
  for (int family = 0; family < 3; ++family) {
    const Mat3 frame = family == 0 ? kParallel : family == 1 ? kAntiparallel : perpendicularFrame();
    for (int i = 0; i < 150; ++i) {
      const double cr = i % 2 ? 1.0 : 0.0;
      Scene s = rodPair(frame, cr);
      const double depth = rng.uniform(1e-6, 1e-2);
      // End to end: the end spheres at 0.4 from each c.g.; T-bone: A's end sphere on B's side.
      const double reach = family < 2 ? 0.8 + 0.2 - depth : 0.4 + 0.2 - depth;
      const double sign = i % 4 < 2 ? 1.0 : -1.0;
      Vec3 position(sign * reach, 0, 0);
      if (family == 2) position.y() = 0.1 * rng.integer(-4, 4);  // which of B's spheres is hit
      s.states = {at(Vec3::Zero(), rng), at(position, rng)};
      SCOPED_TRACE(::testing::Message() << "family " << family << " case " << i);
      const std::vector<Contact> found = s.service.findContacts(s.states);
      ASSERT_EQ(found.size(), 1u);
      if (family < 2) EXPECT_LE((found[0].normalInertial - Vec3(-sign, 0, 0)).norm(), 1e-12);
      checkCase(s, cr);
    }
  }
}

// Coincident sphere centres: concentric identical rods, concentric centred spheres, and
// chains whose touching sphere centres coincide while the c.g.s differ. The normal is the
// documented fallback (B's c.g. towards A's, or +z when concentric), never a NaN, and the
// impulse along it obeys every invariant.
TEST(ExtremesGeometry, CoincidentSphereCentres) {
  Random rng(44);
  for (int i = 0; i < 300; ++i) {
    const double cr = i % 2 ? 1.0 : 0.0;
    SCOPED_TRACE(i);
    const int family = i % 3;
    Scene s{CollisionService(CollisionSettings{cr, 1000, {}}), {}};
    if (family == 0) {  // concentric rods, any attitudes
      const auto rod = makeChainShape(testing::rodChain(9, 0.1));
      s.service.addBody(rod, testing::rodMass(1.0, 0.9, 0.1));
      s.service.addBody(rod, testing::rodMass(3.0, 0.9, 0.1));
      const Vec3 p = rng.inBox(5.0);
      s.states = {at(p, rng), at(p, rng)};
    } else if (family == 1) {  // concentric centred spheres
      const auto ball = makeChainShape(makeSingleSphere(0.2));
      s.service.addBody(ball, testing::solidSphereMass(1.0, 0.2));
      s.service.addBody(makeChainShape(makeSingleSphere(0.05)), testing::solidSphereMass(0.1, 0.05));
      const Vec3 p = rng.inBox(5.0);
      s.states = {at(p, rng), at(p, rng)};
    } else {  // A's end sphere centre on B's third sphere centre, c.g.s apart
      const auto rod = makeChainShape(testing::rodChain(9, 0.1));
      s.service.addBody(rod, testing::rodMass(1.0, 0.9, 0.1));
      s.service.addBody(rod, testing::rodMass(1.0, 0.9, 0.1));
      const Vec3 p = rng.inBox(5.0);
      BodyState b = at(p, rng);
      b.orientation = rng.rotation();
      BodyState a = at(Vec3::Zero(), rng);
      a.orientation = rng.rotation();
      const Vec3 shared = p + b.orientation * Vec3(-0.2, 0, 0);
      a.positionInertial = shared - a.orientation * Vec3(0.4, 0, 0);
      s.states = {a, b};
    }
    for (BodyState& st : s.states)
      if (family != 2) st.orientation = rng.rotation();
    const std::vector<Contact> found = s.service.findContacts(s.states);
    ASSERT_EQ(found.size(), 1u);
    if (family < 2) {
      // +z: the coincident pair's fallback, the other pairs' normals cancelling around it.
      EXPECT_LE((found[0].normalInertial - Vec3::UnitZ()).norm(), 1e-12);
      // Make them approach along +z (the fallback), else nothing is due.
      s.states[0].velocityInertial.z() = -std::abs(s.states[0].velocityInertial.z()) - 1.0;
      s.states[1].velocityInertial.z() = std::abs(s.states[1].velocityInertial.z()) + 1.0;
    }
    checkCase(s, cr);
  }
}

// Slender rods: 1001 spheres of radius 1 mm at 1 mm spacing, L/r = 1000 (I3/I1 = 1.7e5, so J
// is refined). Crossing at random angles and side by side: one contact, the invariants held.
TEST(ExtremesGeometry, SlenderRodsLengthOverRadius1000) {
  Random rng(45);
  const double r = 1e-3;
  const auto rod = makeChainShape(testing::rodChain(1001, r));
  for (int i = 0; i < 60; ++i) {
    const double cr = i % 2 ? 1.0 : 0.0;
    Scene s{CollisionService(CollisionSettings{cr, 1000, {}}), {}};
    s.service.addBody(rod, testing::rodMass(0.01, 1.0, r));
    s.service.addBody(rod, testing::rodMass(0.02, 1.0, r));
    ASSERT_GT(s.service.massProperties(0).inertiaCondition, kRefineInertiaCondition);
    const double depth = rng.uniform(1e-9, 1e-4);
    BodyState a = at(Vec3::Zero(), rng), b = at(Vec3::Zero(), rng);
    const double angle = i % 3 == 0 ? 0.0 : rng.uniform(0.05, 3.1);  // 0: side by side
    b.orientation = Quat(Eigen::AngleAxisd(angle, Vec3::UnitZ()));
    // B's c.g. above A's axis point x0 by 2r - depth, its own axis through there.
    // (x0 on one of A's sphere centres: between them the chain dips 0.13 mm, model.md 2.)
    const double x0 = 1e-3 * rng.integer(-300, 300);
    b.positionInertial = Vec3(x0, 0, 2 * r - depth);
    s.states = {a, b};
    SCOPED_TRACE(::testing::Message() << "case " << i << " angle " << angle);
    checkCase(s, cr);
  }
}

// Flat discs (FCL meshes, 32-gon prisms of radius 0.1 m and thickness 0.1 mm, L/r = 1e-3, on
// the triangle inequality's bound): stacked face to face and edge to face. One contact, a
// unit normal (face to face: within 0.1 rad of the axis, see below), and the invariants held.
TEST(ExtremesGeometry, FlatDiscsLengthOverRadius1e3) {
  Random rng(46);
  const double radius = 0.1, thickness = 1e-4;
  const MeshBody disc = makeMeshBody(testing::prismMesh(radius, thickness, 32));
  const double mass = 0.05;
  const MassProperties m = makeMassProperties(
      mass, mass / disc.unitDensity.volume * disc.unitDensity.inertiaAboutCentroid);
  EXPECT_NEAR(m.inertiaBody(0, 0), m.inertiaBody(1, 1) + m.inertiaBody(2, 2), 1e-6 * m.inertiaBody(0, 0));
  double worstFaceAngle = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double cr = i % 2 ? 1.0 : 0.0;
    Scene s{CollisionService(CollisionSettings{cr, 1000, {}}), {}};
    s.service.addBody(disc.shape, m);
    s.service.addBody(disc.shape, m);
    BodyState a = at(Vec3::Zero(), rng, 1.0, 1.0), b = at(Vec3::Zero(), rng, 1.0, 1.0);
    const bool faceToFace = i % 2 == 0;
    const double depth = thickness * rng.uniform(0.05, 0.5);
    if (faceToFace) {  // B on top of A along x, shifted sideways
      b.positionInertial = Vec3(thickness - depth, rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
    } else {  // B standing on its rim on A's face
      b.orientation = Quat(Eigen::AngleAxisd(0.5 * 3.141592653589793, Vec3::UnitZ()));
      b.positionInertial = Vec3(0.5 * thickness + 0.9999 * radius - depth, rng.uniform(-0.02, 0.02), 0);
    }
    s.states = {a, b};
    SCOPED_TRACE(::testing::Message() << "case " << i << (faceToFace ? " face" : " edge"));
    const std::vector<Contact> found = s.service.findContacts(s.states);
    ASSERT_EQ(found.size(), 1u);
    if (faceToFace) {
      const double angle = std::acos(std::min(1.0, std::abs(found[0].normalInertial.x())));
      worstFaceAngle = std::max(worstFaceAngle, angle);
      EXPECT_LE(angle, 0.1);
    }
    checkCase(s, cr);
  }
  // Found, left to the FCL adapter's owner (docs/stability.md): FCL's mesh-mesh contacts of
  // two face-to-face discs include rim triangle pairs, and their average tilts the normal.
  std::printf("face-to-face discs: worst normal angle from the axis %.3g rad\n", worstFaceAngle);
}

}  // namespace
}  // namespace scatter
