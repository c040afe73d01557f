// Bounding volumes of meshes for the prefilters (geometry/mesh_bounds.h, model.md section 1):
// the sphere and the cylinder along any axis hold every vertex (the prefilters are
// conservative only if they do); both are tight for a tessellated cylinder; the principal
// cylinder of least volume runs along the long axis, or the symmetry axis of a disc.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/mesh_bounds.h"
#include "geometry/tolerances.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

constexpr double kPi = std::numbers::pi;

TriangleMesh box(const Vec3& h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

// Regular n-gon prism along x from x0 to x0 + length, circumradius r, fan caps.
TriangleMesh prism(int n, double r, double x0, double length) {
  TriangleMesh m;
  for (double x : {x0, x0 + length})
    for (int j = 0; j < n; ++j) {
      const double t = 2.0 * kPi * j / n;
      m.vertices.emplace_back(x, r * std::cos(t), r * std::sin(t));
    }
  m.vertices.emplace_back(x0, 0.0, 0.0);
  m.vertices.emplace_back(x0 + length, 0.0, 0.0);
  for (int j = 0; j < n; ++j) {
    const int a = j, b = (j + 1) % n;
    m.triangles.emplace_back(a, b, n + b);
    m.triangles.emplace_back(a, n + b, n + a);
    m.triangles.emplace_back(2 * n, b, a);
    m.triangles.emplace_back(2 * n + 1, n + a, n + b);
  }
  return m;
}

TriangleMesh transformed(TriangleMesh m, const Mat3& r, const Vec3& t) {
  for (Vec3& v : m.vertices) v = r * v + t;
  return m;
}

// A lumpy closed-ish point set: an ellipsoid's random points (the bounds look only at vertices).
TriangleMesh randomCloud(testing::Random& rng, int n) {
  TriangleMesh m;
  const Vec3 semi(rng.uniform(0.1, 2.0), rng.uniform(0.1, 2.0), rng.uniform(0.1, 2.0));
  const Vec3 centre = rng.inBox(3.0);
  for (int i = 0; i < n; ++i) m.vertices.push_back(centre + semi.cwiseProduct(rng.inBall(1.0)));
  m.triangles.emplace_back(0, 1, 2);
  return m;
}

void expectCylinderHolds(const TriangleMesh& mesh, const BoundingCylinder& c, const std::string& what) {
  ASSERT_NEAR(c.axisBody.norm(), 1.0, 1e-15) << what;
  for (const Vec3& p : mesh.vertices) {
    const Vec3 d = p - c.centerBody;
    const double axial = d.dot(c.axisBody);
    ASSERT_LE(std::abs(axial), 0.5 * c.length) << what;
    ASSERT_LE((d - axial * c.axisBody).norm(), c.radius) << what;
  }
}

TEST(MeshBoundingCylinder, HoldsEveryVertexAlongAnyAxis) {
  testing::Random rng(7301);
  for (int trial = 0; trial < 200; ++trial) {
    const TriangleMesh mesh = randomCloud(rng, 3 + trial % 200);
    const Vec3 axis = rng.unitVector() * rng.uniform(0.5, 3.0);  // not unit: normalised inside
    const BoundingCylinder c = meshBoundingCylinder(mesh, axis);
    EXPECT_NEAR(c.axisBody.dot(axis.normalized()), 1.0, 1e-15);
    expectCylinderHolds(mesh, c, "trial " + std::to_string(trial));
  }
}

TEST(MeshBoundingSphere, HoldsEveryVertexAndIsTheMinimalBallInflated) {
  testing::Random rng(7302);
  for (int trial = 0; trial < 100; ++trial) {
    const TriangleMesh mesh = randomCloud(rng, 4 + trial);
    const BoundingSphere s = meshBoundingSphere(mesh);
    double farthest = 0.0;
    for (const Vec3& p : mesh.vertices) {
      ASSERT_LE((p - s.centerBody).norm(), s.radius) << trial;
      farthest = std::max(farthest, (p - s.centerBody).norm());
    }
    // Tight: the farthest vertex is on it, up to the named inflation.
    EXPECT_NEAR(s.radius, farthest * (1.0 + tolerance::kBoundingInflation), 1e-13 * farthest) << trial;
  }
}

TEST(MeshBounds, TightForATessellatedCylinder) {
  // The circle of a regular n-gon is its circumcircle; the axial extent is the length.
  testing::Random rng(7303);
  const double radius = 0.03, length = 0.3, x0 = -0.12;
  for (int n : {3, 4, 16, 128}) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const Vec3 t = rng.inBox(1.0);
    const TriangleMesh mesh = transformed(prism(n, radius, x0, length), r, t);
    const BoundingCylinder c = meshBoundingCylinder(mesh, r.col(0));
    expectCylinderHolds(mesh, c, "n=" + std::to_string(n));
    // Exactly the polygon's, grown by the named inflation (rounding is 1e-16 of these).
    const double grow = 1.0 + tolerance::kBoundingInflation;
    EXPECT_NEAR(c.radius, radius * grow, 1e-14 * radius) << n;
    EXPECT_NEAR(c.length, length * grow, 1e-14 * length) << n;
    EXPECT_LE((c.centerBody - (t + r * Vec3(x0 + 0.5 * length, 0.0, 0.0))).norm(), 1e-12) << n;
    EXPECT_GE(c.radius, radius);  // inflated outward, never in
    EXPECT_GE(c.length, length * (1.0 - 1e-15));
    // Its sphere: through the two end rings, centred mid-length.
    const BoundingSphere s = meshBoundingSphere(mesh);
    const double expected = std::hypot(radius, 0.5 * length);
    EXPECT_NEAR(s.radius, expected * grow, 1e-14 * expected) << n;
    EXPECT_LE((s.centerBody - c.centerBody).norm(), 1e-10) << n;
  }
}

TEST(TightestPrincipalCylinder, PicksTheLongAxis) {
  testing::Random rng(7304);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const TriangleMesh mesh = transformed(box(Vec3(2.0, 0.5, 0.25)), r, rng.inBox(1.0));
    // Principal axes in any order and sign: the function must choose, not inherit.
    Mat3 axes = r;
    axes.col(0).swap(axes.col(trial % 3));
    if (trial % 2) axes.col(1) = -axes.col(1);
    const BoundingCylinder c = tightestPrincipalCylinder(mesh, axes);
    EXPECT_NEAR(std::abs(c.axisBody.dot(r.col(0))), 1.0, 1e-12) << trial;
    EXPECT_NEAR(c.length, 4.0, 1e-11) << trial;
    EXPECT_NEAR(c.radius, std::hypot(0.5, 0.25), 1e-11) << trial;
    expectCylinderHolds(mesh, c, "box");
  }
}

TEST(TightestPrincipalCylinder, PicksTheSymmetryAxisOfLongAndFlatCylinders) {
  // Long (L = 10 r) and flat (L = r / 5): either way the cylinder along the axis holds the
  // body exactly (pi r^2 L), the others are larger.
  testing::Random rng(7305);
  for (double length : {0.3, 0.006}) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const TriangleMesh mesh = transformed(prism(32, 0.03, 0.0, length), r, Vec3::Zero());
    Mat3 axes = r;
    axes.col(0).swap(axes.col(2));
    axes.col(0) = -axes.col(0);  // stays a rotation
    const BoundingCylinder c = tightestPrincipalCylinder(mesh, axes);
    EXPECT_NEAR(std::abs(c.axisBody.dot(r.col(0))), 1.0, 1e-12) << length;
    EXPECT_NEAR(c.radius, 0.03, 1e-12) << length;
    EXPECT_NEAR(c.length, length, 1e-12) << length;
  }
}

}  // namespace
}  // namespace scatter
