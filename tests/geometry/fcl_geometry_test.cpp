// The FCL adapter (geometry/fcl_geometry.h) against analytic answers: a one-sphere chain on a
// box mesh's face, edge and corner, the mesh as A and as B (model.md [11]: the normal is B's
// outward normal, from B to A), separated cases through fclDistance, chains through FCL against
// chainContact, and two boxes face to face.
//
// Accuracy: FCL's sphere-triangle tests are closed forms, so depth, normal, contact point and
// distance are held to 1e-12 (m, or of a unit vector) on a unit box posed up to 10 m from the
// origin; the worst errors seen are printed ("[ accuracy ]"). Mesh-mesh contacts come from
// FCL's triangle-triangle clipping: exact normal and depth only while no wall of one box
// crosses a wall of the other (see FaceToFaceBoxes and OverhangingBoxes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "geometry/chain_contact.h"
#include "geometry/fcl_geometry.h"
#include "geometry/mesh_topology.h"
#include "geometry/sphere_chain.h"
#include "tests/geometry/test_meshes.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

constexpr double kTol = 1e-12;

// Cube of half size h about the origin. Face z = +h is split by the diagonal from vertex 5
// (h, -h, h) to 6 (-h, h, h) into triangles (4, 5, 6) (x + y < 0) and (5, 7, 6).
TriangleMesh box(double h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

FclPose randomPose(testing::Random& rng, double reach) {
  return {rng.inBox(reach), rng.rotation().toRotationMatrix()};
}

Vec3 place(const FclPose& p, const Vec3& local) { return p.position + p.rotation * local; }

// Largest errors seen, -1 where not measured.
struct Worst {
  double depth = -1.0, normal = -1.0, point = -1.0, distance = -1.0;
  void print(const char* what) const {
    std::cout << "[ accuracy ] " << what << ":";
    for (auto [name, value] : {std::pair{" depth (m)", depth}, std::pair{" normal", normal},
                               std::pair{" point (m)", point}, std::pair{" distance (m)", distance}})
      if (value >= 0.0) std::cout << name << " " << value;
    std::cout << "\n";
  }
};

// The sphere (radius rho, centre `centreLocal` in the box's frame) against the box posed at
// `boxPose`, both ways round; the expected answer is the box's outward normal at the nearest
// point `nearestLocal` (unit `outwardLocal`), with depth `depth` and `pairs` triangles touched.
void expectSphereOnBox(const FclGeometry& boxMesh, const FclPose& boxPose, double rho,
                       const Vec3& centreLocal, const Vec3& nearestLocal, const Vec3& outwardLocal,
                       double depth, int pairs, Worst& worst, const std::string& what) {
  const FclGeometry sphere = FclGeometry::fromChain(makeSingleSphere(rho));
  const FclPose spherePose{place(boxPose, centreLocal), boxPose.rotation};
  const Vec3 outward = boxPose.rotation * outwardLocal;
  const Vec3 point = place(boxPose, nearestLocal);
  for (bool meshIsA : {true, false}) {
    const auto c = meshIsA ? fclContact(boxMesh, boxPose, sphere, spherePose)
                           : fclContact(sphere, spherePose, boxMesh, boxPose);
    ASSERT_TRUE(c) << what << (meshIsA ? " mesh A" : " mesh B");
    // B's outward normal, pointing from B to A: the box's outward normal when the box is B,
    // the sphere's (towards the box) when the box is A.
    const Vec3 expected = meshIsA ? Vec3(-outward) : outward;
    EXPECT_LE((c->normal - expected).norm(), kTol) << what << (meshIsA ? " mesh A" : " mesh B")
                                                   << ": " << c->normal.transpose();
    EXPECT_NEAR(c->depth, depth, kTol) << what;
    EXPECT_LE((c->point - point).norm(), kTol) << what;
    EXPECT_EQ(c->touchingPairs, pairs) << what;
    worst.normal = std::max(worst.normal, (c->normal - expected).norm());
    worst.depth = std::max(worst.depth, std::abs(c->depth - depth));
    worst.point = std::max(worst.point, (c->point - point).norm());
  }
}

TEST(FclContact, SphereOnAFaceHasTheFaceNormalBothWaysRound) {
  // The sphere's circle on the face plane (radius sqrt(2 rho delta - delta^2) < 0.2) stays
  // inside triangle (4, 5, 6), clear of the diagonal and the face's sides: one triangle.
  testing::Random rng(7501);
  const double h = 1.0;
  const FclGeometry boxMesh = FclGeometry::fromMesh(box(h));
  Worst worst;
  for (int trial = 0; trial < 200; ++trial) {
    const double rho = rng.uniform(0.05, 0.2), delta = rng.uniform(1e-6, 0.9) * rho;
    const double x = rng.uniform(-0.7, -0.25), y = rng.uniform(-0.7, -0.25);
    const Vec3 centre(x, y, h + rho - delta);
    expectSphereOnBox(boxMesh, randomPose(rng, 10.0), rho, centre, Vec3(x, y, h), Vec3::UnitZ(), delta,
                      1, worst, "face " + std::to_string(trial));
  }
  worst.print("sphere on face");
}

TEST(FclContact, SphereOnAnEdgeHasTheDirectionFromTheEdge) {
  // Edge x = z = h (vertices 5-7, triangles (5, 7, 6) and (3, 7, 5)); the centre lies in the
  // edge's normal wedge at distance rho - delta from the edge point (h, y, h): both triangles
  // see that point as nearest, with normal along the offset.
  testing::Random rng(7502);
  const double h = 1.0;
  const FclGeometry boxMesh = FclGeometry::fromMesh(box(h));
  Worst worst;
  for (int trial = 0; trial < 200; ++trial) {
    const double rho = rng.uniform(0.05, 0.2), delta = rng.uniform(1e-6, 0.9) * rho;
    const double y = rng.uniform(-0.4, 0.4), phi = rng.uniform(0.1, 1.47);
    const Vec3 u(std::cos(phi), 0.0, std::sin(phi));
    const Vec3 edge(h, y, h);
    expectSphereOnBox(boxMesh, randomPose(rng, 10.0), rho, edge + (rho - delta) * u, edge, u, delta, 2,
                      worst, "edge " + std::to_string(trial));
  }
  worst.print("sphere on edge");
}

TEST(FclContact, SphereNearACornerHasTheDirectionFromTheCorner) {
  // Corner 7 (h, h, h), in triangles (5, 7, 6), (3, 6, 7), (3, 7, 5); the centre in the
  // corner's normal cone (all components of the offset positive).
  testing::Random rng(7503);
  const double h = 1.0;
  const FclGeometry boxMesh = FclGeometry::fromMesh(box(h));
  Worst worst;
  for (int trial = 0; trial < 200; ++trial) {
    const double rho = rng.uniform(0.05, 0.2), delta = rng.uniform(1e-6, 0.9) * rho;
    const Vec3 u = Vec3(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0)).normalized();
    const Vec3 corner(h, h, h);
    expectSphereOnBox(boxMesh, randomPose(rng, 10.0), rho, corner + (rho - delta) * u, corner, u, delta, 3,
                      worst, "corner " + std::to_string(trial));
  }
  worst.print("sphere near corner");
}

TEST(FclContact, SphereAcrossAFaceDiagonalAveragesTwoTriangleNormals) {
  // The documented reduction where a face's triangulation shows: with the circle of contact
  // across the diagonal x + y = 0, triangle (4, 5, 6) reports the face normal at the foot f of
  // the centre, triangle (5, 7, 6) the direction from its nearest diagonal point q. The contact
  // is their average: the normal is the bisector of the two, tilted from the true face normal
  // by half of atan(d / (rho - delta)), d the foot's distance from the diagonal.
  testing::Random rng(7504);
  const double h = 1.0, rho = 0.2;
  const FclGeometry boxMesh = FclGeometry::fromMesh(box(h));
  const FclGeometry sphere = FclGeometry::fromChain(makeSingleSphere(rho));
  const Vec3 along = Vec3(1.0, -1.0, 0.0).normalized(), across = Vec3(1.0, 1.0, 0.0).normalized();
  double worstTilt = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const double delta = rng.uniform(0.01, 0.1);
    const double reach = std::sqrt(2.0 * rho * delta - delta * delta);  // circle on the plane
    const double d = rng.uniform(0.05, 0.95) * reach;
    const Vec3 q = rng.uniform(-0.3, 0.3) * along + Vec3(0.0, 0.0, h);
    const Vec3 foot = q - d * across;
    const Vec3 centre = foot + (rho - delta) * Vec3::UnitZ();
    const Vec3 n2 = (centre - q).normalized();
    const FclPose boxPose = randomPose(rng, 10.0);
    const FclPose spherePose{place(boxPose, centre), Mat3::Identity()};
    const Vec3 normal = boxPose.rotation * (Vec3::UnitZ() + n2).normalized();
    const Vec3 point = place(boxPose, 0.5 * (foot + q));
    for (bool meshIsA : {true, false}) {
      const auto c = meshIsA ? fclContact(boxMesh, boxPose, sphere, spherePose)
                             : fclContact(sphere, spherePose, boxMesh, boxPose);
      ASSERT_TRUE(c) << trial;
      EXPECT_EQ(c->touchingPairs, 2) << trial;
      EXPECT_LE((c->normal - (meshIsA ? Vec3(-normal) : normal)).norm(), kTol) << trial;
      EXPECT_NEAR(c->depth, delta, kTol) << trial;  // the deeper of delta and rho - |c - q|
      EXPECT_LE((c->point - point).norm(), kTol) << trial;
    }
    const double tilt = 0.5 * std::atan(d / (rho - delta));
    EXPECT_NEAR(std::acos(std::clamp(normal.dot(boxPose.rotation.col(2)), -1.0, 1.0)), tilt, 1e-7);
    worstTilt = std::max(worstTilt, tilt);
  }
  std::cout << "[ accuracy ] sphere across a face diagonal: normal tilted up to " << worstTilt
            << " rad from the face normal (FCL reports one contact per triangle)\n";
}

TEST(FclDistance, SeparatedSphereAndBoxBothWaysRound) {
  // Face, edge and corner: the gap g along the outward direction u from the nearest box point
  // p; nearest points p and centre - rho u, each on its own object whichever comes first.
  testing::Random rng(7505);
  const double h = 1.0;
  const FclGeometry boxMesh = FclGeometry::fromMesh(box(h));
  Worst worst;
  for (int trial = 0; trial < 300; ++trial) {
    const double rho = rng.uniform(0.05, 0.2), gap = rng.uniform(1e-4, 0.5);
    Vec3 p, u;
    switch (trial % 3) {
      case 0:
        p = Vec3(rng.uniform(-0.9, 0.9), rng.uniform(-0.9, 0.9), h);
        u = Vec3::UnitZ();
        break;
      case 1: {
        const double phi = rng.uniform(0.1, 1.47);
        p = Vec3(h, rng.uniform(-0.9, 0.9), h);
        u = Vec3(std::cos(phi), 0.0, std::sin(phi));
        break;
      }
      default:
        p = Vec3(h, h, h);
        u = Vec3(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0)).normalized();
    }
    const FclGeometry sphere = FclGeometry::fromChain(makeSingleSphere(rho));
    const FclPose boxPose = randomPose(rng, 10.0);
    const FclPose spherePose{place(boxPose, p + (rho + gap) * u), randomPose(rng, 1.0).rotation};
    const Vec3 onBox = place(boxPose, p);
    const Vec3 onSphere = place(boxPose, p + gap * u);
    const FclSeparation ab = fclDistance(boxMesh, boxPose, sphere, spherePose);
    const FclSeparation ba = fclDistance(sphere, spherePose, boxMesh, boxPose);
    for (const auto& [sep, onA, onB] : {std::tuple{ab, onBox, onSphere}, std::tuple{ba, onSphere, onBox}}) {
      EXPECT_NEAR(sep.distance, gap, kTol) << trial;
      EXPECT_LE((sep.nearestOnA - onA).norm(), kTol) << trial;
      EXPECT_LE((sep.nearestOnB - onB).norm(), kTol) << trial;
      worst.distance = std::max(worst.distance, std::abs(sep.distance - gap));
      worst.point = std::max({worst.point, (sep.nearestOnA - onA).norm(), (sep.nearestOnB - onB).norm()});
    }
  }
  worst.print("separated sphere and box");
}

TEST(FclDistance, InContactIsZeroAtAContactPoint) {
  // FCL 0.7 leaves a sphere-mesh distance unset when they touch (it read as 7e-310, "apart");
  // the adapter asks fcl::collide first. Sphere-mesh both ways, mesh-mesh, sphere-sphere.
  testing::Random rng(7511);
  const FclGeometry boxMesh = FclGeometry::fromMesh(box(1.0));
  const FclGeometry sphere = FclGeometry::fromChain(makeSingleSphere(0.2));
  for (int trial = 0; trial < 50; ++trial) {
    const FclPose pb = randomPose(rng, 10.0);
    const Vec3 foot(rng.uniform(-0.6, -0.3), rng.uniform(-0.6, -0.3), 1.0);
    const FclPose ps{place(pb, foot + rng.uniform(-0.19, 0.19) * Vec3::UnitZ()), Mat3::Identity()};
    const FclPose pa{place(pb, Vec3(0.1, 0.2, 1.3)), pb.rotation};
    for (const FclSeparation& sep : {fclDistance(sphere, ps, boxMesh, pb), fclDistance(boxMesh, pb, sphere, ps),
                                     fclDistance(boxMesh, pa, boxMesh, pb),
                                     fclDistance(sphere, ps, sphere, {ps.position + Vec3(0.1, 0.0, 0.0), pb.rotation})}) {
      EXPECT_EQ(sep.distance, 0.0) << trial;
      EXPECT_TRUE(sep.nearestOnA.allFinite()) << trial;
      EXPECT_EQ(sep.nearestOnA, sep.nearestOnB) << trial;
    }
    EXPECT_LE((fclDistance(sphere, ps, boxMesh, pb).nearestOnA - place(pb, foot)).norm(), kTol) << trial;
  }
}

// Two chains placed by a pose: FCL's spheres and the paper's element test [8]-[11].
SphereChain randomChain(testing::Random& rng) {
  std::vector<ChainSphere> spheres;
  const int n = rng.integer(1, 6);
  for (int k = 0; k < n; ++k) spheres.push_back({0.15 * k - 0.3, rng.uniform(0.05, 0.15)});
  return makeSphereChain(spheres);
}

TEST(FclContact, ChainsThroughFclMatchTheElementTest) {
  // Same pairs, same per-pair normals R / |R| [11], same average and deepest overlap. (The
  // points differ by definition: FCL's sphere-sphere point is not the middle of the overlap.)
  testing::Random rng(7506);
  int compared = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const SphereChain a = randomChain(rng), b = randomChain(rng);
    const FclPose pa = randomPose(rng, 0.25), pb = randomPose(rng, 0.25);
    const auto viaFcl = fclContact(FclGeometry::fromChain(a), pa, FclGeometry::fromChain(b), pb);
    const auto paper = chainContact({&a, pa.position, pa.rotation.col(0)}, {&b, pb.position, pb.rotation.col(0)});
    ASSERT_EQ(viaFcl.has_value(), paper.has_value()) << trial;
    if (!paper) continue;
    ++compared;
    EXPECT_EQ(viaFcl->touchingPairs, paper->touchingPairs) << trial;
    EXPECT_LE((viaFcl->normal - paper->normal).norm(), 1e-12) << trial;
    EXPECT_NEAR(viaFcl->depth, paper->depth, 1e-12) << trial;
  }
  EXPECT_GT(compared, 500);
}

TEST(FclContact, TwoSpheresNormalFromBToA) {
  const SphereChain s = makeSingleSphere(0.5);
  const FclGeometry g = FclGeometry::fromChain(s);
  const FclPose a{Vec3(0.3, 0.4, 0.0), Mat3::Identity()}, b{Vec3::Zero(), Mat3::Identity()};
  const auto c = fclContact(g, a, g, b);  // the same geometry twice, as identical bodies share it
  ASSERT_TRUE(c);
  EXPECT_LE((c->normal - Vec3(0.6, 0.8, 0.0)).norm(), 1e-15);
  EXPECT_NEAR(c->depth, 0.5, 1e-15);
}

TEST(FclContact, FaceToFaceBoxesHaveTheFaceNormal) {
  // A (half size 0.4) sits on B's face z = +h (h = 1), sunk by a shallow delta (up to 5% of
  // A's half size, as the static interference model wants overlaps), turned about B's z and
  // shifted so its footprint stays inside B's face: only A's walls cross B's surface, and
  // FCL's clipping reports B's face normal with depth delta for every triangle pair.
  testing::Random rng(7507);
  const double h = 1.0, small = 0.4;
  const FclGeometry big = FclGeometry::fromMesh(box(h)), little = FclGeometry::fromMesh(box(small));
  Worst worst;
  for (int trial = 0; trial < 500; ++trial) {
    const double delta = rng.uniform(1e-6, 0.02);
    const FclPose pb = randomPose(rng, 10.0);
    const Mat3 turn = Eigen::AngleAxisd(rng.uniform(0.0, 6.28), Vec3::UnitZ()).toRotationMatrix();
    const Vec3 local(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), h + small - delta);
    const FclPose pa{place(pb, local), pb.rotation * turn};
    const Vec3 up = pb.rotation.col(2);
    for (bool aFirst : {true, false}) {
      const auto c = aFirst ? fclContact(little, pa, big, pb) : fclContact(big, pb, little, pa);
      ASSERT_TRUE(c) << trial;
      const Vec3 expected = aFirst ? up : Vec3(-up);  // B's outward normal, towards A
      EXPECT_LE((c->normal - expected).norm(), kTol) << trial << " " << c->normal.transpose();
      EXPECT_NEAR(c->depth, delta, kTol) << trial;
      const double height = (c->point - pb.position).dot(up);
      EXPECT_GE(height, h - delta - kTol) << trial;
      EXPECT_LE(height, h + kTol) << trial;
      worst.normal = std::max(worst.normal, (c->normal - expected).norm());
      worst.depth = std::max(worst.depth, std::abs(c->depth - delta));
    }
    // Lifted clear by a gap: the distance is the gap, along the face normal.
    const double gap = rng.uniform(1e-3, 0.3);
    const FclPose lifted{pa.position + (delta + gap) * up, pa.rotation};
    ASSERT_FALSE(fclContact(little, lifted, big, pb)) << trial;
    const FclSeparation sep = fclDistance(little, lifted, big, pb);
    EXPECT_NEAR(sep.distance, gap, kTol) << trial;
    EXPECT_NEAR((sep.nearestOnA - sep.nearestOnB).dot(up), gap, kTol) << trial;
    EXPECT_NEAR((sep.nearestOnB - pb.position).dot(up), h, kTol) << trial;
    worst.distance = std::max(worst.distance, std::abs(sep.distance - gap));
  }
  worst.print("box face to face");
}

TEST(FclContact, DeepFaceToFaceBoxesSometimesTiltTheNormal) {
  // The same with delta from 25% to 50% of A's half size: now and then FCL clips one of B's
  // face triangles against one of A's walls into a contact at a far corner of B with the
  // wall's normal, and the average tilts. Held: the normal still points from B to A; the share
  // of tilted contacts is printed.
  testing::Random rng(7510);
  const double h = 1.0, small = 0.4;
  const FclGeometry big = FclGeometry::fromMesh(box(h)), little = FclGeometry::fromMesh(box(small));
  int tilted = 0;
  double worstTilt = 0.0;
  const int trials = 1000;
  for (int trial = 0; trial < trials; ++trial) {
    const double delta = rng.uniform(0.1, 0.2);
    const FclPose pb = randomPose(rng, 10.0);
    const Mat3 turn = Eigen::AngleAxisd(rng.uniform(0.0, 6.28), Vec3::UnitZ()).toRotationMatrix();
    const Vec3 local(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), h + small - delta);
    const auto c = fclContact(little, {place(pb, local), pb.rotation * turn}, big, pb);
    ASSERT_TRUE(c) << trial;
    const Vec3 up = pb.rotation.col(2);
    EXPECT_GT(c->normal.dot(up), 0.5) << trial;
    const double tilt = std::acos(std::clamp(c->normal.dot(up), -1.0, 1.0));
    if (tilt > 1e-9) ++tilted;
    worstTilt = std::max(worstTilt, tilt);
  }
  std::cout << "[ accuracy ] deep face-to-face boxes: " << tilted << " of " << trials
            << " normals tilted, up to " << worstTilt << " rad\n";
}

TEST(FclContact, OverhangingBoxesKeepTheNormalsSign) {
  // Where A hangs over B's edge, FCL's triangle pairs include wall against wall, each with a
  // plane normal of one of its triangles and that triangle's clipped depth: the averaged
  // normal tilts and the depth is not the overlap. Held here: the normal still points from B
  // to A (positive along B's face normal); the tilt and depth are printed.
  testing::Random rng(7508);
  const double h = 1.0, small = 0.4;
  const FclGeometry big = FclGeometry::fromMesh(box(h)), little = FclGeometry::fromMesh(box(small));
  double worstTilt = 0.0, worstDepthRatio = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const double delta = rng.uniform(1e-3, 0.05);
    const FclPose pb = randomPose(rng, 10.0);
    const Mat3 turn = Eigen::AngleAxisd(rng.uniform(0.0, 6.28), Vec3::UnitZ()).toRotationMatrix();
    const Vec3 local(rng.uniform(0.8, 1.2), rng.uniform(-0.5, 0.5), h + small - delta);
    const FclPose pa{place(pb, local), pb.rotation * turn};
    const auto c = fclContact(little, pa, big, pb);
    ASSERT_TRUE(c) << trial;
    const Vec3 up = pb.rotation.col(2);
    EXPECT_GT(c->normal.dot(up), 0.0) << trial;
    worstTilt = std::max(worstTilt, std::acos(std::clamp(c->normal.dot(up), -1.0, 1.0)));
    worstDepthRatio = std::max(worstDepthRatio, c->depth / delta);
  }
  std::cout << "[ accuracy ] overhanging boxes: normal tilted up to " << worstTilt
            << " rad, depth up to " << worstDepthRatio << " times the overlap\n";
}

TEST(FclGeometry, RejectsAMeshWithoutTriangles) {
  TriangleMesh empty;
  empty.vertices = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()};
  EXPECT_THROW(FclGeometry::fromMesh(empty), std::invalid_argument);
}

TEST(FclGeometry, EveryBvhKindGivesTheSameContact) {
  testing::Random rng(7509);
  const TriangleMesh mesh = box(1.0);
  const FclGeometry sphere = FclGeometry::fromChain(makeSingleSphere(0.2));
  for (int trial = 0; trial < 50; ++trial) {
    const FclPose pb = randomPose(rng, 5.0);
    const FclPose ps{place(pb, Vec3(rng.uniform(-0.6, -0.3), rng.uniform(-0.6, -0.3), 1.15)), Mat3::Identity()};
    std::optional<ElementContact> first;
    for (BvhKind kind : {BvhKind::kObbRss, BvhKind::kRss, BvhKind::kIos}) {
      const auto c = fclContact(sphere, ps, FclGeometry::fromMesh(mesh, kind), pb);
      ASSERT_TRUE(c) << trial;
      if (!first) first = c;
      EXPECT_LE((c->normal - first->normal).norm(), 1e-14) << trial;
      EXPECT_NEAR(c->depth, 0.05, 1e-12) << trial;
    }
    EXPECT_LE((first->normal - pb.rotation.col(2)).norm(), 1e-12) << trial;
  }
}

// ----------------------------------------------------------------------------------------
// The fused OBBRSS fitter (BvhFit::kFused) against FCL's own (BvhFit::kFcl).

TriangleMesh bundledMesh(const std::string& name) {
  TriangleMesh m = testing::readBinaryStl(std::string(SCATTER_SOURCE_DIR) + "/meshes/" + name);
  joinIdenticalVertices(m);
  return m;
}

double meshSize(const TriangleMesh& m) {
  Vec3 lo = m.vertices.front(), hi = lo;
  for (const Vec3& v : m.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return (hi - lo).norm();
}

// The same tree node for node, every vertex inside every node's OBB and RSS (to round-off of
// the size, a few ulps of the coordinates), and every collision the same to the bit.
void expectFusedIsFcl(const TriangleMesh& mesh, const std::string& what) {
  const FclGeometry fused = FclGeometry::fromMesh(mesh, BvhKind::kObbRss, BvhFit::kFused);
  const FclGeometry reference = FclGeometry::fromMesh(mesh, BvhKind::kObbRss, BvhFit::kFcl);
  EXPECT_TRUE(sameBvh(fused, reference)) << what;
  const BvhAudit audit = auditBvh(fused);
  EXPECT_EQ(audit.nodes, 2 * static_cast<int>(mesh.triangles.size()) - 1) << what;
  EXPECT_EQ(audit.leaves, static_cast<int>(mesh.triangles.size())) << what;
  const double tol = 1e-12 * meshSize(mesh);
  EXPECT_LE(audit.worstObbExcess, tol) << what;
  EXPECT_LE(audit.worstRssExcess, tol) << what;
  std::cout << "[ bvh ] " << what << ": " << audit.nodes << " nodes, vertices outside by at most "
            << audit.worstObbExcess << " m (OBB), " << audit.worstRssExcess << " m (RSS)\n";

  testing::Random rng(4021);
  const double reach = 0.5 * meshSize(mesh);
  int touching = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const FclPose pa{rng.inBox(0.1 * reach), rng.rotation().toRotationMatrix()};
    const FclPose pb{pa.position + rng.inBall(0.4 * reach), rng.rotation().toRotationMatrix()};
    const auto c1 = fclContact(fused, pa, fused, pb);
    const auto c2 = fclContact(reference, pa, reference, pb);
    ASSERT_EQ(c1.has_value(), c2.has_value()) << what << " " << trial;
    if (!c1) continue;
    ++touching;
    EXPECT_EQ(c1->touchingPairs, c2->touchingPairs) << what << " " << trial;
    EXPECT_EQ(c1->point, c2->point) << what << " " << trial;
    EXPECT_EQ(c1->normal, c2->normal) << what << " " << trial;
    EXPECT_EQ(c1->depth, c2->depth) << what << " " << trial;
  }
  EXPECT_GE(touching, 10) << what;  // the poses do test contacts
}

TEST(FusedBvhFit, BundledMeshesGiveFclsTreeToTheBit) {
  for (const char* name : {"submunition-fine.stl", "submunition-coarse.stl", "submunition-finned.stl"})
    expectFusedIsFcl(bundledMesh(name), name);
}

TEST(FusedBvhFit, BoxAndRandomSoupGiveFclsTreeToTheBit) {
  expectFusedIsFcl(box(1.0), "box");
  // Degenerate and unstructured on purpose: random triangles in a ball, some repeated exactly
  // (equal centroids: FCL's split puts them all on one side and halves the range instead).
  testing::Random rng(77);
  TriangleMesh soup;
  for (int i = 0; i < 300; ++i) {
    const int base = static_cast<int>(soup.vertices.size());
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(rng.inBall(1.0));
    soup.triangles.emplace_back(base, base + 1, base + 2);
    if (i % 10 == 0) soup.triangles.emplace_back(base, base + 1, base + 2);
  }
  expectFusedIsFcl(soup, "random soup");
}

TEST(FusedBvhFit, FlatAndSingleTriangleMeshes) {
  // Coplanar triangles (a zero eigenvalue, two equal ones for the square grid) and one
  // triangle: the tree and its bounding volumes are still FCL's and still enclose.
  TriangleMesh grid;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) grid.vertices.emplace_back(0.1 * i, 0.1 * j, 0.0);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      const int v = 9 * i + j;
      grid.triangles.emplace_back(v, v + 9, v + 1);
      grid.triangles.emplace_back(v + 1, v + 9, v + 10);
    }
  const FclGeometry fused = FclGeometry::fromMesh(grid);
  EXPECT_TRUE(sameBvh(fused, FclGeometry::fromMesh(grid, BvhKind::kObbRss, BvhFit::kFcl)));
  const BvhAudit flat = auditBvh(fused);
  EXPECT_LE(flat.worstObbExcess, 1e-15);
  EXPECT_LE(flat.worstRssExcess, 1e-15);

  TriangleMesh one;
  one.vertices = {Vec3(0.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0), Vec3(0.0, 2.0, 0.5)};
  one.triangles.emplace_back(0, 1, 2);
  const FclGeometry single = FclGeometry::fromMesh(one);
  EXPECT_TRUE(sameBvh(single, FclGeometry::fromMesh(one, BvhKind::kObbRss, BvhFit::kFcl)));
  const BvhAudit audit = auditBvh(single);
  EXPECT_EQ(audit.nodes, 1);
  EXPECT_LE(audit.worstObbExcess, 1e-15);
  EXPECT_LE(audit.worstRssExcess, 1e-15);
}

TEST(FusedBvhFit, SameBvhTellsTreesApart) {
  // The check itself must be able to fail: a moved vertex changes the bounding volumes.
  TriangleMesh moved = box(1.0);
  moved.vertices[7].x() += 1e-9;
  EXPECT_FALSE(sameBvh(FclGeometry::fromMesh(box(1.0)), FclGeometry::fromMesh(moved)));
  EXPECT_THROW(auditBvh(FclGeometry::fromMesh(box(1.0), BvhKind::kIos)), std::invalid_argument);
  EXPECT_THROW(auditBvh(FclGeometry::fromChain(makeSingleSphere(0.2))), std::invalid_argument);
}

}  // namespace
}  // namespace scatter
