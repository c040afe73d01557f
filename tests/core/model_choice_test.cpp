// Issue 4 item 3, "a scene pays only for what it uses", and the canal as an element model in
// the collision service: chain-only scenes build no FCL object, a mesh's BVH is built only
// when one of its pairs passes both prefilters, and canal bodies collide through the
// service with the invariants of model.md section 3.
#include <gtest/gtest.h>

#include <cmath>

#include "core/collision_service.h"
#include "core/element_test.h"
#include "core/mass_properties.h"
#include "core/shape.h"
#include "geometry/canal_surface.h"
#include "geometry/revolution_profile.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;

const RevolutionProfile& submunition() {
  static const RevolutionProfile p{{{-0.15, 0.022}, {-0.11, 0.03}, {0.06, 0.03}, {0.15, 0.0}}};
  return p;
}

// A closed 16-gon prism of the 0.3 m x 0.03 m cylinder along body x, centred on its origin.
TriangleMesh prism() {
  TriangleMesh m;
  const int n = 16;
  for (int end = 0; end < 2; ++end)
    for (int j = 0; j < n; ++j) {
      const double a = 2 * M_PI * j / n;
      m.vertices.push_back(Vec3(end == 0 ? -0.15 : 0.15, 0.03 * std::cos(a), 0.03 * std::sin(a)));
    }
  m.vertices.push_back(Vec3(-0.15, 0, 0));
  m.vertices.push_back(Vec3(0.15, 0, 0));
  for (int j = 0; j < n; ++j) {
    const int k = (j + 1) % n;
    m.triangles.push_back({j, n + k, k});
    m.triangles.push_back({j, n + j, n + k});
    m.triangles.push_back({2 * n, j, k});
    m.triangles.push_back({2 * n + 1, n + k, n + j});
  }
  return m;
}

BodyState at(const Vec3& position, const Vec3& velocity = Vec3::Zero()) {
  BodyState s;
  s.positionInertial = position;
  s.velocityInertial = velocity;
  return s;
}

const MassProperties& mass() {
  static const MassProperties m = makeMassProperties(0.5, Vec3(2e-4, 4e-3, 4e-3).asDiagonal());
  return m;
}

TEST(ModelChoice, AChainOnlySceneBuildsNoFclObject) {
  CollisionService service;
  const auto chain = makeChainShape(chainFromProfile(submunition(), 12).chain);
  const auto sphere = makeChainShape(makeSingleSphere(0.03));
  std::vector<BodyState> states;
  for (int i = 0; i < 6; ++i) {
    service.addBody(i % 2 ? chain : sphere, mass());
    states.push_back(at(Vec3(0.05 * i, 0.04 * (i % 3), 0), Vec3(i % 2 ? 1 : -1, 0, 0)));
  }
  const CollisionReport report = service.collide(states);
  ASSERT_GT(report.contacts.size(), 0u);  // the scene did reach the element test
  EXPECT_FALSE(chain->fclGeometryBuilt());
  EXPECT_FALSE(sphere->fclGeometryBuilt());
}

TEST(ModelChoice, ACanalSceneBuildsNoFclObject) {
  CollisionService service;
  const auto canal = makeCanalShape(canalFromProfile(submunition(), 1e-3));
  const auto chain = makeChainShape(chainFromProfile(submunition(), 12).chain);
  service.addBody(canal, mass());
  service.addBody(canal, mass());
  service.addBody(chain, mass());
  std::vector<BodyState> states{at(Vec3(0, 0, 0.055), Vec3(0, 0, -1)), at(Vec3::Zero()),
                                at(Vec3(0, 0, -0.055), Vec3(0, 0, 1))};
  const CollisionReport report = service.collide(states);
  EXPECT_EQ(report.contacts.size(), 2u);  // canal-canal, canal-chain
  EXPECT_FALSE(canal->fclGeometryBuilt());
  EXPECT_FALSE(chain->fclGeometryBuilt());
}

TEST(ModelChoice, AMeshBvhIsBuiltOnlyForPairsThatPassThePrefilters) {
  // Three shapes of one mesh; the pair (near, other) touches; `far` passes nothing, and
  // `crossed` passes the bounding spheres but not the orientation test.
  const TriangleMesh mesh = prism();
  const auto near = makeMeshShape(mesh, Mat3::Identity());
  const auto other = makeMeshShape(mesh, Mat3::Identity());
  const auto far = makeMeshShape(mesh, Mat3::Identity());
  const auto crossed = makeMeshShape(mesh, Mat3::Identity());
  CollisionService service;
  service.addBody(near, mass());
  service.addBody(other, mass());
  service.addBody(far, mass());
  service.addBody(crossed, mass());
  std::vector<BodyState> states{at(Vec3::Zero()), at(Vec3(0, 0, 0.059)), at(Vec3(10, 0, 0)),
                                at(Vec3(0, 0.2, 0.12))};
  // `crossed` is turned to point along z: its bounding sphere (radius 0.15, centre 0.23 m
  // away) overlaps near's and other's, but seen along their x axis its axis runs 0.2 m from
  // theirs, beyond the 0.06 m of two radii: the orientation test [6b] rejects both pairs.
  states[3].orientation = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));
  const CollisionReport report = service.collide(states);
  ASSERT_EQ(report.contacts.size(), 1u);
  EXPECT_GE(report.counters.relativeDistance.pairsPassed,
            report.counters.orientation.pairsPassed + 1);  // `crossed` stopped at stage 2
  EXPECT_TRUE(near->fclGeometryBuilt());
  EXPECT_TRUE(other->fclGeometryBuilt());
  EXPECT_FALSE(far->fclGeometryBuilt());
  EXPECT_FALSE(crossed->fclGeometryBuilt());
}

TEST(ModelChoice, CanalAgainstAMeshGoesThroughFclOnTheCanalsChain) {
  const auto canal = makeCanalShape(canalFromProfile(submunition(), 1e-3));
  const auto mesh = makeMeshShape(prism(), Mat3::Identity());
  CollisionService service;
  service.addBody(canal, mass());
  service.addBody(mesh, mass());
  std::vector<BodyState> states{at(Vec3(0, 0, 0.058), Vec3(0, 0, -1)), at(Vec3::Zero())};
  const CollisionReport report = service.collide(states);
  ASSERT_EQ(report.contacts.size(), 1u);
  EXPECT_TRUE(canal->fclGeometryBuilt());
  EXPECT_EQ(canal->chain.size(), kCanalFclSpheres);
  EXPECT_LT((report.contacts[0].normalInertial - Vec3::UnitZ()).norm(), 0.05);
}

TEST(ModelChoice, CanalCollisionsConserveMomentumAndEnergy) {
  // Random canal pairs near contact, CR = 1: total linear and angular momentum about the
  // origin are kept to round-off, and so is kinetic energy.
  const auto canal = makeCanalShape(canalFromProfile(submunition(), 1e-3));
  Random random(404);
  int collided = 0;
  for (int trial = 0; trial < 200; ++trial) {
    CollisionService service({.restitution = 1.0});
    const MassProperties ma = testing::randomMass(random), mb = testing::randomMass(random);
    service.addBody(canal, ma);
    service.addBody(canal, mb);
    std::vector<BodyState> s{testing::randomState(random, 0.0), testing::randomState(random, 0.0)};
    s[1].positionInertial = random.inBall(0.12);
    auto momentum = [&](const std::vector<BodyState>& v) {
      Vec3 p = ma.mass * v[0].velocityInertial + mb.mass * v[1].velocityInertial;
      return p;
    };
    auto angular = [&](const std::vector<BodyState>& v) {
      Vec3 h = Vec3::Zero();
      const MassProperties* m[2] = {&ma, &mb};
      for (int i = 0; i < 2; ++i) {
        const Mat3 R = v[i].orientation.toRotationMatrix();
        h += m[i]->mass * v[i].positionInertial.cross(v[i].velocityInertial) +
             R * (m[i]->inertiaBody * v[i].omegaBody);
      }
      return h;
    };
    auto energy = [&](const std::vector<BodyState>& v) {
      double e = 0;
      const MassProperties* m[2] = {&ma, &mb};
      for (int i = 0; i < 2; ++i)
        e += 0.5 * m[i]->mass * v[i].velocityInertial.squaredNorm() +
             0.5 * v[i].omegaBody.dot(m[i]->inertiaBody * v[i].omegaBody);
      return e;
    };
    const Vec3 p0 = momentum(s), h0 = angular(s);
    const double e0 = energy(s);
    const CollisionReport report = service.collide(s);
    for (const Contact& c : report.contacts) {
      EXPECT_TRUE(c.pointInertial.allFinite() && c.normalInertial.allFinite());
    }
    if (report.impulses.empty()) continue;
    ++collided;
    EXPECT_LT((momentum(s) - p0).norm(), 1e-12 * (1 + p0.norm()));
    EXPECT_LT((angular(s) - h0).norm(), 1e-12 * (1 + h0.norm()));
    EXPECT_NEAR(energy(s), e0, 1e-11 * e0);
  }
  EXPECT_GT(collided, 20);
}

TEST(ModelChoice, CanalChainAndChainCanalAreTheSamePairSeenFromEachSide) {
  const auto canal = makeCanalShape(canalFromProfile(submunition(), 1e-3));
  const auto chain = makeChainShape(chainFromProfile(submunition(), 24).chain);
  Random random(9);
  int contacts = 0;
  for (int trial = 0; trial < 300; ++trial) {
    BodyState a = testing::randomState(random, 0.0), b = testing::randomState(random, 0.1);
    const Placement pa = placeBody(*canal, a), pb = placeBody(*chain, b);
    const Placement qa = placeBody(*chain, b), qb = placeBody(*canal, a);
    const auto ab = elementTest(*canal, pa, a, *chain, pb, b);
    const auto ba = elementTest(*chain, qa, b, *canal, qb, a);
    ASSERT_EQ(ab.has_value(), ba.has_value());
    if (!ab) continue;
    ++contacts;
    EXPECT_LT((ab->normal + ba->normal).norm(), 1e-9);
    EXPECT_LT((ab->point - ba->point).norm(), 1e-9);
  }
  EXPECT_GT(contacts, 20);
}

}  // namespace
}  // namespace scatter
