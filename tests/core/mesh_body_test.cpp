// Bodies from closed meshes (core/mesh_body.h) and their place in the collision service:
// makeMeshBody moves the c.g. to the origin with the exact mass properties; makeMeshChain
// turns the bundled submunitions into chains along x to a tolerance and refuses the finned
// one; the service finds mesh-chain and mesh-mesh contacts with the normal from B to A
// (model.md [11]) and resolves them by [36]; the prefilters [1]-[7] never reject a pair the
// element test (FCL) finds touching, even at grazing contact, and their false-positive rates
// over random poses are printed ("[ prefilter ]").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "tests/geometry/test_meshes.h"
#include "core/collision_service.h"
#include "core/mesh_body.h"
#include "geometry/mesh_profile.h"
#include "geometry/mesh_topology.h"
#include "tests/core/test_bodies.h"

namespace scatter {
namespace {

using testing::Random;

using testing::readBinaryStl;

const TriangleMesh& bundled(const std::string& name) {
  static std::map<std::string, TriangleMesh> cache;
  auto it = cache.find(name);
  if (it == cache.end())
    it = cache.emplace(name, readBinaryStl(std::string(SCATTER_SOURCE_DIR) + "/meshes/" + name)).first;
  return it->second;
}

const MeshBody& bundledBody(const std::string& name) {
  static std::map<std::string, MeshBody> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, makeMeshBody(bundled(name))).first;
  return it->second;
}

TriangleMesh box(const Vec3& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

constexpr double kDensity = 2700.0;  // aluminium, kg/m^3

MassProperties massOf(const MeshBody& body) {
  return makeMassProperties(kDensity * body.unitDensity.volume,
                            kDensity * body.unitDensity.inertiaAboutCentroid);
}

BodyState at(const Vec3& position, const Quat& orientation) {
  BodyState s;
  s.positionInertial = position;
  s.orientation = orientation;
  return s;
}

void expectHoldsEveryVertex(const Shape& shape, const std::string& what) {
  const BoundingSphere& s = shape.boundingSphere;
  const BoundingCylinder& c = shape.boundingCylinder;
  for (const Vec3& v : shape.mesh->vertices) {
    ASSERT_LE((v - s.centerBody).norm(), s.radius) << what;
    const Vec3 d = v - c.centerBody;
    const double axial = d.dot(c.axisBody);
    ASSERT_LE(std::abs(axial), 0.5 * c.length) << what;
    ASSERT_LE((d - axial * c.axisBody).norm(), c.radius) << what;
  }
}

TEST(MakeMeshBody, MovesTheCentroidToTheOriginWithExactMassProperties) {
  Random rng(7601);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const Vec3 t = rng.inBox(100.0);
    TriangleMesh mesh = box(Vec3(0.1, 0.15, 0.5));
    for (Vec3& v : mesh.vertices) v = r * v + t;
    const MeshMassProperties expected = meshMassProperties(mesh);
    const MeshBody body = makeMeshBody(mesh);
    EXPECT_EQ(body.unitDensity.volume, expected.volume);
    EXPECT_EQ(body.unitDensity.centroid, expected.centroid);
    EXPECT_EQ(body.unitDensity.inertiaAboutCentroid, expected.inertiaAboutCentroid);
    EXPECT_EQ(body.centroidMesh, expected.centroid);
    EXPECT_LE((body.centroidMesh - t).norm(), 1e-12);
    const PrincipalAxes p = principalAxes(expected.inertiaAboutCentroid);
    EXPECT_EQ(body.principal.moments, p.moments);
    EXPECT_EQ(body.principal.axes, p.axes);
    // The shape's mesh is the input moved by -centroid, triangle for triangle.
    const Shape& shape = *body.shape;
    ASSERT_EQ(shape.model, ElementModel::kMesh);
    ASSERT_EQ(shape.mesh->vertices.size(), mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      EXPECT_EQ(shape.mesh->vertices[i], mesh.vertices[i] - expected.centroid);
    EXPECT_EQ(shape.mesh->triangles, mesh.triangles);
    const MeshMassProperties moved = meshMassProperties(*shape.mesh);
    EXPECT_LE(moved.centroid.norm(), 1e-13);
    EXPECT_NEAR(moved.volume, expected.volume, 1e-13 * expected.volume);
    expectHoldsEveryVertex(shape, "box " + std::to_string(trial));
    // The cylinder runs along the long (z) side of the box, through the c.g.
    EXPECT_NEAR(std::abs(shape.boundingCylinder.axisBody.dot(r.col(2))), 1.0, 1e-12);
    EXPECT_LE(shape.boundingCylinder.centerBody.norm(), 1e-12);
    EXPECT_FALSE(shape.isCentredSphere);
  }
}

TEST(MakeMeshBody, BundledMeshesHoldEveryVertex) {
  for (const char* name : {"submunition-coarse.stl", "submunition-fine.stl", "submunition-finned.stl"}) {
    const MeshBody& body = bundledBody(name);
    EXPECT_GT(body.unitDensity.volume, 0.0) << name;
    // Base at x = 0, nose at 0.30: the c.g. lies on the axis between them.
    EXPECT_GT(body.centroidMesh.x(), 0.1) << name;
    EXPECT_LT(body.centroidMesh.x(), 0.2) << name;
    EXPECT_LE(std::hypot(body.centroidMesh.y(), body.centroidMesh.z()), 1e-9) << name;
    expectHoldsEveryVertex(*body.shape, name);
    EXPECT_NEAR(body.shape->boundingCylinder.length, 0.30, 1e-7) << name;
  }
}

TEST(MakeMeshBody, RefusesAnInwardMesh) {
  TriangleMesh mesh = box(Vec3(1.0, 1.0, 1.0));
  flipOrientation(mesh);
  EXPECT_THROW(makeMeshBody(mesh), std::invalid_argument);
}

TEST(MakeMeshBody, FclGeometryIsBuiltOnceAndShared) {
  const MeshBody body = makeMeshBody(box(Vec3(0.1, 0.2, 0.3)));
  const FclGeometry* seen[4] = {};
  std::vector<std::thread> threads;
  for (auto& s : seen) threads.emplace_back([&s, &body] { s = &body.shape->fclGeometry(); });
  for (std::thread& t : threads) t.join();
  for (const FclGeometry* s : seen) EXPECT_EQ(s, seen[0]);
  EXPECT_EQ(&body.shape->fclGeometry(), seen[0]);
}

TEST(MakeMeshChain, BundledSubmunitionsGiveChainsAlongXToTolerance) {
  // The profile is r(x) about the c.g. along the symmetry axis (the file's x); the chain is
  // the fewest equal-spaced inscribed spheres holding the side deviation to the tolerance.
  // The chain's volume is that of the spheres' union: inscribed in the profile's solid, short
  // of the mesh by the flat base rim no sphere on the axis reaches (ChainFit::sideDeviation),
  // and for the 16-gon coarse mesh above it (r(x) is the polygon's circumradius).
  for (const char* name : {"submunition-coarse.stl", "submunition-fine.stl"}) {
    const MeshBody& body = bundledBody(name);
    for (double tolerance : {2e-3, 5e-4}) {
      const MeshChainFit fit = makeMeshChain(body, tolerance);
      const std::string what = std::string(name) + " tolerance " + std::to_string(tolerance);
      EXPECT_NEAR(std::abs(fit.axisBody.x()), 1.0, 1e-9) << what;
      EXPECT_LE(fit.fit.sideDeviation, tolerance) << what;
      EXPECT_GE(fit.fit.maxDeviation, fit.fit.sideDeviation) << what;
      const Shape& shape = *fit.shape;
      ASSERT_EQ(shape.model, ElementModel::kSphereChain);
      EXPECT_LE((shape.chainFrameBody.col(0) - fit.axisBody).norm(), 1e-15) << what;
      EXPECT_NEAR(shape.chainFrameBody.determinant(), 1.0, 1e-12) << what;
      const SphereChain& chain = shape.chain;
      ASSERT_GT(chain.size(), 1) << what;
      // Along the body between base and nose (x from the c.g.), no sphere wider than the body.
      const double sign = fit.axisBody.x() > 0.0 ? 1.0 : -1.0;
      for (int k = 0; k < chain.size(); ++k) {
        const double xFile = body.centroidMesh.x() + sign * chain.x[k];
        EXPECT_GT(xFile, 0.0) << what;
        EXPECT_LT(xFile, 0.30) << what;
        EXPECT_LE(chain.radius[k], 0.03 + 1e-7) << what;
      }
      const RevolutionMassProperties chainMass = chainMassProperties(chain);
      const RevolutionMassProperties solid = revolutionMassProperties(fit.profile);
      EXPECT_LT(chainMass.volume, solid.volume) << what;
      EXPECT_NEAR(chainMass.volume / body.unitDensity.volume, 1.0, 0.035) << what;
      EXPECT_LE(std::abs(chainMass.centroidX), 0.01 * 0.30) << what;  // 1% of the length
      std::cout << "[ chain ] " << what << ": " << chain.size() << " spheres, side deviation "
                << fit.fit.sideDeviation << " m, volume chain/mesh "
                << chainMass.volume / body.unitDensity.volume << ", c.g. offset "
                << chainMass.centroidX << " m\n";
    }
  }
  // The 16-gon's solid of revolution holds 1 / k_16 of the mesh, k_n = n sin(2 pi / n) / (2 pi).
  const MeshChainFit coarse = makeMeshChain(bundledBody("submunition-coarse.stl"), 1e-3);
  const double k16 = 16.0 * std::sin(2.0 * std::numbers::pi / 16.0) / (2.0 * std::numbers::pi);
  EXPECT_NEAR(revolutionMassProperties(coarse.profile).volume * k16,
              bundledBody("submunition-coarse.stl").unitDensity.volume,
              2e-3 * bundledBody("submunition-coarse.stl").unitDensity.volume);
}

TEST(MakeMeshChain, RefusesTheFinnedMeshAndABox) {
  try {
    makeMeshChain(bundledBody("submunition-finned.stl"), 1e-3);
    ADD_FAILURE() << "the finned mesh was given a chain";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("not a body of revolution"), std::string::npos) << message;
    EXPECT_NE(message.find("out of round"), std::string::npos) << message;
  }
  try {
    makeMeshChain(makeMeshBody(box(Vec3(0.1, 0.2, 0.3))), 1e-3);
    ADD_FAILURE() << "a box was given a chain";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("not a body of revolution"), std::string::npos) << message;
    EXPECT_NE(message.find("principal moments"), std::string::npos) << message;
  }
}

// The coarse mesh's top side edge: ring vertex 4 of 16 is at angle pi / 2, (x, 0, 0.03) in
// file axes, a crease between two facets; x = 0.104 is mid-way between rings.
Vec3 topEdgePointBody(const MeshBody& body) {
  return Vec3(0.104, 0.0, 0.03) - body.centroidMesh;
}

TEST(CollisionServiceMesh, SphereOnTheMeshEdgeBothOrdersAndBounce) {
  // A sphere of radius rho sunk delta onto the crease, straight above it: the normal is the
  // body's +z (the crease's bisector), from the mesh to the sphere. Both registration orders;
  // then an approaching sphere bounces with CR = 1 (the normal relative velocity at the
  // contact point reverses, model.md section 3).
  Random rng(7602);
  const MeshBody& body = bundledBody("submunition-coarse.stl");
  const double rho = 0.01, delta = 1e-4;
  const auto sphereShape = makeChainShape(makeSingleSphere(rho));
  const MassProperties sphereMass = testing::solidSphereMass(0.05, rho);
  for (int trial = 0; trial < 20; ++trial) {
    const Quat q = rng.rotation();
    const Mat3 r = q.toRotationMatrix();
    const Vec3 position = rng.inBox(50.0);
    const Vec3 edge = position + r * topEdgePointBody(body);
    const Vec3 up = r.col(2);
    const BodyState meshState = at(position, q);
    const BodyState sphereState = at(edge + (rho - delta) * up, rng.rotation());
    for (bool meshFirst : {true, false}) {
      CollisionService service({1.0, 1000, {}});
      std::vector<BodyState> states;
      if (meshFirst) {
        service.addBody(body.shape, massOf(body));
        service.addBody(sphereShape, sphereMass);
        states = {meshState, sphereState};
      } else {
        service.addBody(sphereShape, sphereMass);
        service.addBody(body.shape, massOf(body));
        states = {sphereState, meshState};
      }
      const std::vector<Contact> contacts = service.findContacts(states);
      ASSERT_EQ(contacts.size(), 1u) << trial;
      const Contact& c = contacts[0];
      // B's outward normal from B to A: the sphere's (down, -up) when the sphere is B.
      const Vec3 expected = meshFirst ? Vec3(-up) : up;
      EXPECT_LE((c.normalInertial - expected).norm(), 1e-6) << trial << (meshFirst ? " mesh A" : " mesh B");
      EXPECT_NEAR(c.depth, delta, 1e-6) << trial;
      EXPECT_LE((c.pointInertial - edge).norm(), 1e-6) << trial;

      // Approaching at 2 m/s along -up onto the resting mesh.
      const int s = meshFirst ? 1 : 0, m = 1 - s;
      states[s].velocityInertial = -2.0 * up;
      auto normalRelativeSpeed = [&] {
        // v = u + b^T w x r [33], relative A - B along the normal (> 0: separating).
        auto pointVelocity = [&](const BodyState& st) {
          return Vec3(st.velocityInertial +
                      (st.orientation * st.omegaBody).cross(c.pointInertial - st.positionInertial));
        };
        return (pointVelocity(states[0]) - pointVelocity(states[1])).dot(c.normalInertial);
      };
      const double before = normalRelativeSpeed();
      EXPECT_LT(before, 0.0) << trial;  // approaching
      const CollisionReport report = service.collide(states);
      ASSERT_EQ(report.impulses.size(), 1u) << trial;
      EXPECT_NEAR(normalRelativeSpeed(), -before, 1e-9 * std::abs(before)) << trial;
      EXPECT_GT(states[s].velocityInertial.dot(up), 0.0) << trial;  // the sphere leaves upward
      EXPECT_LT(states[m].velocityInertial.dot(up), 0.0) << trial;  // the mesh is pushed down
    }
  }
}

TEST(CollisionServiceMesh, TwoMeshesCrossingEdgeOnEdge) {
  // The coarse mesh U lies across the coarse mesh L: U's axis along L's y, U's bottom crease
  // (ring vertex 12, (x, 0, -0.03)) on L's top crease, sunk by delta. The normal from the
  // lower to the upper body is L's +z up to the facets' tilt (FCL's triangle-pair normals
  // are facet normals, 11.25 degrees off the crease bisector, and average out nearly).
  // FCL's clipping puts each pair's point at a far end of a facet (21 mm from the crossing)
  // with a depth of about 4 mm for the 0.2 mm overlap: held to one facet length (the rings
  // are 42.5 mm apart here), and printed.
  Random rng(7603);
  const MeshBody& body = bundledBody("submunition-coarse.stl");
  const double delta = 2e-4;
  double worstTilt = 0.0, worstPoint = 0.0, worstDepth = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const Quat qLow = rng.rotation();
    const Mat3 rLow = qLow.toRotationMatrix();
    const Vec3 pLow = rng.inBox(50.0);
    const Vec3 up = rLow.col(2);
    // U's frame: its x along L's y, its z along L's z.
    const Quat qUp = qLow * Quat(Eigen::AngleAxisd(0.5 * std::numbers::pi, Vec3::UnitZ()));
    const Vec3 crossing = pLow + rLow * topEdgePointBody(body);
    // U's bottom crease point at its own x = 0.104 sits on `crossing`, sunk by delta.
    const Vec3 bottomBody(0.104 - body.centroidMesh.x(), 0.0, -0.03);
    const Vec3 pUp = crossing - qUp.toRotationMatrix() * bottomBody - delta * up;
    for (bool upperFirst : {true, false}) {
      CollisionService service;
      service.addBody(body.shape, massOf(body));
      service.addBody(body.shape, massOf(body));  // one shared shape, one BVH
      const std::vector<BodyState> states = upperFirst
                                                ? std::vector<BodyState>{at(pUp, qUp), at(pLow, qLow)}
                                                : std::vector<BodyState>{at(pLow, qLow), at(pUp, qUp)};
      const std::vector<Contact> contacts = service.findContacts(states);
      ASSERT_EQ(contacts.size(), 1u) << trial;
      const Vec3 expected = upperFirst ? up : Vec3(-up);
      const double cosine = contacts[0].normalInertial.dot(expected);
      EXPECT_GT(cosine, std::cos(11.25 * std::numbers::pi / 180.0)) << trial;
      worstTilt = std::max(worstTilt, std::acos(std::min(1.0, cosine)));
      EXPECT_LE((contacts[0].pointInertial - crossing).norm(), 0.0425) << trial;
      EXPECT_GT(contacts[0].depth, 0.0) << trial;
      worstPoint = std::max(worstPoint, (contacts[0].pointInertial - crossing).norm());
      worstDepth = std::max(worstDepth, contacts[0].depth);
    }
  }
  std::cout << "[ accuracy ] mesh-mesh crease on crease (overlap " << delta << " m): normal within "
            << worstTilt << " rad of the bisector, point up to " << worstPoint
            << " m from the crossing, depth up to " << worstDepth << " m\n";
}

// Random poses of B about A (B's c.g. uniform in the ball of 1.05 times the summed bounding
// radii about A's, both attitudes uniform), and grazing ones found by bisection on FCL's
// answer down to 1e-15 of that reach: every pair the element test finds touching must come
// through the prefilters. The share of pairs passed by a prefilter that do not touch is its
// false-positive rate (for this distribution of poses).
struct PrefilterTally {
  int poses = 0, touching = 0, passedDistance = 0, passedOrientation = 0;
  int grazing = 0;
  void print(const char* what) const {
    std::cout << "[ prefilter ] " << what << ": " << poses << " random poses, " << touching
              << " touching; relative distance test passed " << passedDistance << " ("
              << 100.0 * (passedDistance - touching) / std::max(1, passedDistance)
              << "% false positives), orientation test passed " << passedOrientation << " ("
              << 100.0 * (passedOrientation - touching) / std::max(1, passedOrientation)
              << "% false positives); " << grazing << " grazing contacts all found\n";
  }
};

FclPose fclPoseOf(const Shape& shape, const BodyState& s) {
  const Mat3 r = rotationBodyToInertial(s);
  if (shape.model == ElementModel::kMesh) return {s.positionInertial, r};
  return {s.positionInertial + r * shape.chainOriginBody, r * shape.chainFrameBody};
}

std::optional<ElementContact> direct(const Shape& a, const BodyState& sa, const Shape& b, const BodyState& sb) {
  return fclContact(a.fclGeometry(), fclPoseOf(a, sa), b.fclGeometry(), fclPoseOf(b, sb));
}

void checkPrefiltersNeverReject(const std::shared_ptr<const Shape>& shapeA, const MassProperties& massA,
                                const std::shared_ptr<const Shape>& shapeB, const MassProperties& massB,
                                int randomPoses, int grazingPoses, std::uint64_t seed, const char* what) {
  Random rng(seed);
  CollisionService service;
  service.addBody(shapeA, massA);
  service.addBody(shapeB, massB);
  const double reach = shapeA->boundingSphere.radius + shapeB->boundingSphere.radius;
  PrefilterTally tally;
  for (int trial = 0; trial < randomPoses; ++trial) {
    std::vector<BodyState> posed = {at(rng.inBox(1.0), rng.rotation()), BodyState{}};
    posed[1] = at(posed[0].positionInertial + rng.inBall(1.05 * reach), rng.rotation());
    HierarchyCounters counters;
    const std::vector<Contact> found = service.findContacts(posed, &counters);
    const auto truth = direct(*shapeA, posed[0], *shapeB, posed[1]);
    ASSERT_EQ(found.size(), truth ? 1u : 0u) << what << " random pose " << trial;
    if (truth) {
      EXPECT_EQ(found[0].normalInertial, truth->normal) << trial;  // the same element test
      ++tally.touching;
    }
    ++tally.poses;
    tally.passedDistance += static_cast<int>(counters.relativeDistance.pairsPassed);
    tally.passedOrientation += static_cast<int>(counters.orientation.pairsPassed);
  }
  for (int trial = 0; trial < grazingPoses; ++trial) {
    std::vector<BodyState> posed = {at(rng.inBox(1.0), rng.rotation()), BodyState{}};
    const Quat qb = rng.rotation();
    const Vec3 u = rng.unitVector();
    auto placeB = [&](double s) { posed[1] = at(posed[0].positionInertial + s * u, qb); };
    placeB(0.0);
    if (!direct(*shapeA, posed[0], *shapeB, posed[1])) continue;  // one inside the other
    double lo = 0.0, hi = 1.01 * reach;  // touching at lo, apart at hi
    placeB(hi);
    ASSERT_FALSE(direct(*shapeA, posed[0], *shapeB, posed[1]));
    for (int step = 0; step < 60 && hi - lo > 1e-15 * reach; ++step) {
      const double mid = 0.5 * (lo + hi);
      placeB(mid);
      (direct(*shapeA, posed[0], *shapeB, posed[1]) ? lo : hi) = mid;
    }
    placeB(lo);
    ASSERT_TRUE(direct(*shapeA, posed[0], *shapeB, posed[1]));
    HierarchyCounters counters;
    const std::vector<Contact> found = service.findContacts(posed, &counters);
    ASSERT_EQ(found.size(), 1u) << what << " grazing pose " << trial << ": relative distance passed "
                                << counters.relativeDistance.pairsPassed << ", orientation passed "
                                << counters.orientation.pairsPassed;
    ++tally.grazing;
  }
  EXPECT_GT(tally.touching, randomPoses / 20) << what;  // slender bodies: about 8% touch
  EXPECT_GT(tally.grazing, grazingPoses / 2) << what;
  tally.print(what);
}

TEST(CollisionServiceMesh, PrefiltersNeverRejectATouchingMeshPair) {
  const MeshBody& body = bundledBody("submunition-coarse.stl");
  checkPrefiltersNeverReject(body.shape, massOf(body), body.shape, massOf(body), 3000, 300, 7604,
                             "coarse mesh vs coarse mesh");
  const MeshBody& finned = bundledBody("submunition-finned.stl");
  checkPrefiltersNeverReject(finned.shape, massOf(finned), body.shape, massOf(body), 500, 50, 7605,
                             "finned mesh vs coarse mesh");
}

TEST(CollisionServiceMesh, PrefiltersNeverRejectATouchingMeshChainPair) {
  const MeshBody& body = bundledBody("submunition-coarse.stl");
  const MeshChainFit fit = makeMeshChain(body, 2e-3);
  checkPrefiltersNeverReject(body.shape, massOf(body), fit.shape, massOf(body), 1000, 100, 7606,
                             "coarse mesh vs its chain");
}

}  // namespace
}  // namespace scatter
