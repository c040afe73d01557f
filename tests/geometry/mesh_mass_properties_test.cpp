// Exact mass properties of closed triangle meshes (geometry/triangle_mesh.h, Eberly's
// divergence-theorem integrals) against the closed forms of the polyhedra themselves, not of
// the smooth bodies they approximate: a box, a regular n-gon prism, a regular n-gon pyramid, a
// UV sphere (a stack of n-gon frusta), a regular icosahedron and its subdivisions, a
// tetrahedron; far from the origin and rotated; inward meshes; principal axes.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "geometry/mesh_topology.h"
#include "geometry/triangle_mesh.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

constexpr double kPi = std::numbers::pi;

double relErr(const Mat3& got, const Mat3& want) {
  return (got - want).cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff();
}

// Axis-aligned box of half extents h about c, triangles outward.
TriangleMesh box(const Vec3& h, const Vec3& c = Vec3::Zero()) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(c + Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                                  (i & 4) ? h.z() : -h.z()));
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

// Rings of a regular n-gon (circumradius r_i, vertex j at angle 2 pi j / n) at axial stations
// x_i along +x, lofted; a ring of radius 0 is a single apex vertex, the end rings of positive
// radius are closed by a fan about their centre. Outward.
struct Ring {
  double x, r;
};
TriangleMesh loft(const std::vector<Ring>& rings, int n) {
  TriangleMesh m;
  std::vector<std::vector<int>> ids;
  for (const Ring& ring : rings) {
    std::vector<int> row;
    if (ring.r == 0.0) {
      row.assign(n, static_cast<int>(m.vertices.size()));
      m.vertices.emplace_back(ring.x, 0.0, 0.0);
    } else {
      for (int j = 0; j < n; ++j) {
        row.push_back(static_cast<int>(m.vertices.size()));
        const double t = 2.0 * kPi * j / n;
        m.vertices.emplace_back(ring.x, ring.r * std::cos(t), ring.r * std::sin(t));
      }
    }
    ids.push_back(row);
  }
  auto cap = [&](const std::vector<int>& row, double x, bool facingMinusX) {
    const int c = static_cast<int>(m.vertices.size());
    m.vertices.emplace_back(x, 0.0, 0.0);
    for (int j = 0; j < n; ++j) {
      const int a = row[j], b = row[(j + 1) % n];
      if (facingMinusX) m.triangles.emplace_back(c, b, a);
      else m.triangles.emplace_back(c, a, b);
    }
  };
  if (rings.front().r > 0.0) cap(ids.front(), rings.front().x, true);
  for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = ids[i][j], b = ids[i][(j + 1) % n];
      const int c = ids[i + 1][(j + 1) % n], d = ids[i + 1][j];
      if (a != b) m.triangles.emplace_back(a, b, c);
      if (c != d) m.triangles.emplace_back(a, c, d);
    }
  }
  if (rings.back().r > 0.0) cap(ids.back(), rings.back().x, false);
  return m;
}

// Closed forms of any such stack of n-gon frusta. A regular n-gon of circumradius r has area
// k r^2 and polar second moment of area q r^4, from its n isosceles triangles with apex angle
// t = 2 pi / n about the centre (a triangle (0, P, Q) has polar moment A (P.P + Q.Q + P.Q) / 6):
//   k = n sin(t) / 2,   q = n sin(t) (2 + cos t) / 12,
// and its in-plane second moment is isotropic (q r^4 / 2 about any diameter) for n >= 3. With
// r linear in x on each frustum, every integrand below is a polynomial of degree <= 4 in x,
// which 3-point Gauss-Legendre integrates exactly.
struct Expected {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};
Expected stackClosedForm(const std::vector<Ring>& rings, int n) {
  const double t = 2.0 * kPi / n;
  const double k = 0.5 * n * std::sin(t), q = n * std::sin(t) * (2.0 + std::cos(t)) / 12.0;
  const double gx[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, gw[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  double v = 0.0, sx = 0.0, sxx = 0.0, polar = 0.0;
  for (std::size_t i = 0; i + 1 < rings.size(); ++i) {
    const double x0 = rings[i].x, x1 = rings[i + 1].x, h = 0.5 * (x1 - x0);
    for (int g = 0; g < 3; ++g) {
      const double u = 0.5 * (1.0 + gx[g]);
      const double x = x0 + u * (x1 - x0);
      const double r = rings[i].r + u * (rings[i + 1].r - rings[i].r);
      const double w = gw[g] * h;
      v += w * k * r * r;
      sx += w * k * r * r * x;
      sxx += w * k * r * r * x * x;
      polar += w * q * r * r * r * r;
    }
  }
  Expected e;
  e.volume = v;
  const double cx = sx / v;
  e.centroid = Vec3(cx, 0.0, 0.0);
  const double transverse = 0.5 * polar + (sxx - v * cx * cx);
  e.inertia = Vec3(polar, transverse, transverse).asDiagonal();
  return e;
}

void expectMatches(const MeshMassProperties& got, const Expected& want, double tol,
                   const std::string& what) {
  const double size = std::cbrt(std::abs(want.volume));
  EXPECT_NEAR(got.volume, want.volume, tol * std::abs(want.volume)) << what;
  EXPECT_LE(testing::maxAbsDiff(got.centroid, want.centroid), tol * size) << what;
  EXPECT_LE(relErr(got.inertiaAboutCentroid, want.inertia), tol) << what << "\n"
      << got.inertiaAboutCentroid << "\nwant\n" << want.inertia;
}

TEST(MeshMassProperties, AxisAlignedBoxIsExact) {
  const Vec3 h(0.5, 1.25, 2.0);
  const Vec3 c(0.3, -0.7, 1.1);
  const MeshMassProperties m = meshMassProperties(box(h, c));
  const Vec3 l = 2.0 * h;
  const double v = l.prod();
  EXPECT_NEAR(m.volume, v, 1e-14 * v);
  EXPECT_LE(testing::maxAbsDiff(m.centroid, c), 1e-14);
  Expected e;
  e.inertia = (v / 12.0) *
              Vec3(l.y() * l.y() + l.z() * l.z(), l.z() * l.z() + l.x() * l.x(),
                   l.x() * l.x() + l.y() * l.y())
                  .asDiagonal();
  EXPECT_LE(relErr(m.inertiaAboutCentroid, e.inertia), 1e-14);
}

// A box 1e7 m from the origin, turned by a random rotation: the centroid lands on the rotated
// centre and the inertia is R I R^T with about 8 of 16 digits (the vertices themselves are
// rounded to 1e7 * 2^-52 = 2e-9 m, a relative 2e-9 of a metre-sized box). Integrating about
// the mesh's own origin would cancel terms of V |c|^2 = 1e14 V and keep no digit of I.
TEST(MeshMassProperties, BoxFarFromOriginAndRotatedKeepsItsDigits) {
  testing::Random rng(7101);
  const Vec3 h(0.4, 0.9, 1.6);
  const Vec3 l = 2.0 * h;
  const double v = l.prod();
  const Mat3 bodyInertia = (v / 12.0) * Vec3(l.y() * l.y() + l.z() * l.z(),
                                             l.z() * l.z() + l.x() * l.x(),
                                             l.x() * l.x() + l.y() * l.y())
                                            .asDiagonal();
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const Vec3 t = Vec3(1e7, -3e6, 5e6) + rng.inBox(10.0);
    TriangleMesh mesh = box(h);
    for (Vec3& p : mesh.vertices) p = r * p + t;
    const MeshMassProperties m = meshMassProperties(mesh);
    EXPECT_NEAR(m.volume, v, 1e-7 * v) << trial;
    EXPECT_LE(testing::maxAbsDiff(m.centroid, t), 1e-8) << trial;
    EXPECT_LE(relErr(m.inertiaAboutCentroid, r * bodyInertia * r.transpose()), 1e-7) << trial;
  }
}

TEST(MeshMassProperties, RegularPrismMatchesItsClosedForm) {
  for (int n : {3, 4, 7, 16, 64}) {
    const double radius = 0.03, length = 0.3, x0 = -0.1;
    const double t = 2.0 * kPi / n;
    const double area = 0.5 * n * radius * radius * std::sin(t);
    const double polar = n * std::pow(radius, 4) * std::sin(t) * (2.0 + std::cos(t)) / 12.0;
    Expected e;
    e.volume = area * length;
    e.centroid = Vec3(x0 + 0.5 * length, 0.0, 0.0);
    const double transverse = length * 0.5 * polar + e.volume * length * length / 12.0;
    e.inertia = Vec3(length * polar, transverse, transverse).asDiagonal();
    const TriangleMesh mesh = loft({{x0, radius}, {x0 + length, radius}}, n);
    ASSERT_TRUE(meshTopology(mesh).watertight());
    expectMatches(meshMassProperties(mesh), e, 1e-13, "prism n=" + std::to_string(n));
  }
}

TEST(MeshMassProperties, RegularPyramidMatchesItsClosedForm) {
  // Cone: volume A H / 3, centroid H / 4 above the base.
  for (int n : {3, 5, 16}) {
    const double radius = 0.5, height = 2.0;
    const TriangleMesh mesh = loft({{0.0, radius}, {height, 0.0}}, n);
    ASSERT_TRUE(meshTopology(mesh).watertight());
    const MeshMassProperties m = meshMassProperties(mesh);
    const double area = 0.5 * n * radius * radius * std::sin(2.0 * kPi / n);
    EXPECT_NEAR(m.volume, area * height / 3.0, 1e-14 * area * height);
    EXPECT_NEAR(m.centroid.x(), height / 4.0, 1e-14 * height);
    expectMatches(m, stackClosedForm({{0.0, radius}, {height, 0.0}}, n), 1e-13,
                  "pyramid n=" + std::to_string(n));
  }
}

TEST(MeshMassProperties, UvSphereMatchesItsStackOfFrusta) {
  const double radius = 1.5;
  for (auto [rings, segments] : {std::pair{4, 3}, std::pair{8, 12}, std::pair{32, 48}}) {
    std::vector<Ring> stack;
    for (int i = 0; i <= rings; ++i) {
      const double polar = kPi * i / rings;
      stack.push_back({-radius * std::cos(polar), i == 0 || i == rings ? 0.0 : radius * std::sin(polar)});
    }
    const TriangleMesh mesh = loft(stack, segments);
    ASSERT_TRUE(meshTopology(mesh).watertight());
    const MeshMassProperties m = meshMassProperties(mesh);
    expectMatches(m, stackClosedForm(stack, segments), 1e-13,
                  "uv " + std::to_string(rings) + "x" + std::to_string(segments));
    // Inscribed in the sphere: less volume than 4/3 pi R^3.
    EXPECT_LT(m.volume, 4.0 / 3.0 * kPi * std::pow(radius, 3));
  }
}

// Icosphere: the regular icosahedron (circumradius 1 times `radius`), each triangle split in
// four `levels` times with the new vertices pushed onto the sphere.
TriangleMesh icosphere(int levels, double radius) {
  const double p = 0.5 * (1.0 + std::sqrt(5.0));
  TriangleMesh m;
  for (double a : {-1.0, 1.0})
    for (double b : {-p, p}) {
      m.vertices.emplace_back(0.0, a, b);
      m.vertices.emplace_back(a, b, 0.0);
      m.vertices.emplace_back(b, 0.0, a);
    }
  // Faces: the 20 triples at mutual distance 2 (the edge), oriented outward.
  for (int i = 0; i < 12; ++i)
    for (int j = i + 1; j < 12; ++j)
      for (int k = j + 1; k < 12; ++k) {
        const Vec3 &a = m.vertices[i], &b = m.vertices[j], &c = m.vertices[k];
        auto edge = [](const Vec3& u, const Vec3& w) { return std::abs((u - w).norm() - 2.0) < 1e-9; };
        if (!edge(a, b) || !edge(b, c) || !edge(c, a)) continue;
        if ((b - a).cross(c - a).dot(a + b + c) > 0.0) m.triangles.emplace_back(i, j, k);
        else m.triangles.emplace_back(i, k, j);
      }
  for (Vec3& v : m.vertices) v *= radius / v.norm();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto [it, inserted] = midpoints.emplace(key, static_cast<int>(m.vertices.size()));
      if (inserted) {
        const Vec3 v = m.vertices[a] + m.vertices[b];
        m.vertices.push_back(v * (radius / v.norm()));
      }
      return it->second;
    };
    std::vector<Eigen::Vector3i> next;
    for (const Eigen::Vector3i& t : m.triangles) {
      const int ab = mid(t(0), t(1)), bc = mid(t(1), t(2)), ca = mid(t(2), t(0));
      next.emplace_back(t(0), ab, ca);
      next.emplace_back(t(1), bc, ab);
      next.emplace_back(t(2), ca, bc);
      next.emplace_back(ab, bc, ca);
    }
    m.triangles = std::move(next);
  }
  return m;
}

// Second moments of a star-shaped polyhedron from its centre, by tetrahedra (0, a, b, c):
// a tetrahedron with vertices v_i has int x x^T dV = V / 20 (sum v_i v_i^T + s s^T), s = sum v_i
// (Tonon 2004): independent of the divergence-theorem sums under test.
Expected byTetrahedraFromOrigin(const TriangleMesh& m) {
  Expected e;
  Mat3 c = Mat3::Zero();
  Vec3 first = Vec3::Zero();
  for (const Eigen::Vector3i& t : m.triangles) {
    const Vec3 &a = m.vertices[t(0)], &b = m.vertices[t(1)], &d = m.vertices[t(2)];
    const double v = a.dot(b.cross(d)) / 6.0;
    const Vec3 s = a + b + d;
    e.volume += v;
    first += v * s / 4.0;
    c += (v / 20.0) * (a * a.transpose() + b * b.transpose() + d * d.transpose() + s * s.transpose());
  }
  e.centroid = first / e.volume;
  c -= e.volume * e.centroid * e.centroid.transpose();
  e.inertia = c.trace() * Mat3::Identity() - c;
  return e;
}

TEST(MeshMassProperties, RegularIcosahedronMatchesItsClosedForm) {
  // Edge a: V = 5 (3 + sqrt 5) a^3 / 12, I = V a^2 (3 + sqrt 5) / 20 about any axis.
  const double radius = 0.7;
  const TriangleMesh mesh = icosphere(0, radius);
  ASSERT_EQ(mesh.triangles.size(), 20u);
  ASSERT_TRUE(meshTopology(mesh).watertight());
  const double a = radius * 4.0 / std::sqrt(10.0 + 2.0 * std::sqrt(5.0));
  Expected e;
  e.volume = 5.0 * (3.0 + std::sqrt(5.0)) * a * a * a / 12.0;
  e.inertia = Mat3::Identity() * (e.volume * a * a * (3.0 + std::sqrt(5.0)) / 20.0);
  expectMatches(meshMassProperties(mesh), e, 1e-14, "icosahedron");
}

TEST(MeshMassProperties, IcosphereIsIsotropicAndMatchesItsTetrahedra) {
  // Icosahedral symmetry leaves only multiples of the identity: I = k 1, centroid 0.
  const double radius = 2.0;
  double previous = meshMassProperties(icosphere(0, radius)).volume;
  for (int levels : {1, 2, 3}) {
    TriangleMesh mesh = icosphere(levels, radius);
    ASSERT_TRUE(meshTopology(mesh).watertight());
    const MeshMassProperties m = meshMassProperties(mesh);
    const double k = m.inertiaAboutCentroid.trace() / 3.0;
    EXPECT_LE(relErr(m.inertiaAboutCentroid, Mat3::Identity() * k), 1e-13) << levels;
    EXPECT_LE(m.centroid.norm(), 1e-14 * radius) << levels;
    expectMatches(m, byTetrahedraFromOrigin(mesh), 1e-13, "icosphere " + std::to_string(levels));
    // Inscribed, and each subdivision adds the caps over the old faces.
    EXPECT_LT(m.volume, 4.0 / 3.0 * kPi * std::pow(radius, 3));
    EXPECT_GT(m.volume, previous);
    previous = m.volume;
  }
}

TEST(MeshMassProperties, TetrahedronMatchesItsKnownFormulas) {
  // An irregular tetrahedron away from the origin: V = |det| / 6, centroid = vertex mean,
  // covariance about the centroid V / 20 sum d_i d_i^T (d_i = v_i - centroid), I = tr(C) 1 - C.
  const std::array<Vec3, 4> v = {Vec3(1.0, 2.0, 3.0), Vec3(2.5, 2.2, 3.1), Vec3(1.3, 3.9, 2.8),
                                 Vec3(1.1, 2.4, 4.6)};
  TriangleMesh mesh;
  mesh.vertices.assign(v.begin(), v.end());
  const double det = (v[1] - v[0]).dot((v[2] - v[0]).cross(v[3] - v[0]));
  ASSERT_GT(det, 0.0);  // v1, v2, v3 counter-clockwise about v0: faces below are outward
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  ASSERT_TRUE(meshTopology(mesh).watertight());
  Expected e;
  e.volume = det / 6.0;
  e.centroid = (v[0] + v[1] + v[2] + v[3]) / 4.0;
  Mat3 c = Mat3::Zero();
  for (const Vec3& p : v) c += (p - e.centroid) * (p - e.centroid).transpose();
  c *= e.volume / 20.0;
  e.inertia = c.trace() * Mat3::Identity() - c;
  ASSERT_GT(std::abs(e.inertia(0, 1)), 1e-3 * e.inertia(0, 0));  // products of inertia present
  const MeshMassProperties m = meshMassProperties(mesh);
  expectMatches(m, e, 1e-13, "tetrahedron");
  EXPECT_NEAR(signedVolume(mesh), e.volume, 1e-14);
}

TEST(MeshMassProperties, InwardMeshHasNegativeSignedVolume) {
  for (TriangleMesh mesh : {box(Vec3(1.0, 2.0, 3.0), Vec3(5.0, 0.0, -1.0)), icosphere(2, 1.0),
                            loft({{0.0, 0.5}, {1.0, 0.25}, {1.5, 0.0}}, 9)}) {
    const MeshMassProperties out = meshMassProperties(mesh);
    ASSERT_GT(out.volume, 0.0);
    flipOrientation(mesh);
    EXPECT_NEAR(signedVolume(mesh), -out.volume, 1e-14 * out.volume);
    const MeshMassProperties in = meshMassProperties(mesh);
    EXPECT_NEAR(in.volume, -out.volume, 1e-14 * out.volume);
    // The centroid is a ratio of two sign-flipped integrals; the inertia flips sign with them.
    EXPECT_LE(testing::maxAbsDiff(in.centroid, out.centroid), 1e-14 * (1.0 + out.centroid.norm()));
    EXPECT_LE(relErr(in.inertiaAboutCentroid, -out.inertiaAboutCentroid), 1e-14);
  }
}

TEST(PrincipalAxes, RecoverTheBoxAxesRightHanded) {
  testing::Random rng(7102);
  const Vec3 h(0.3, 0.7, 1.9);  // distinct moments
  const MeshMassProperties local = meshMassProperties(box(h));
  const Vec3 moments(local.inertiaAboutCentroid(2, 2), local.inertiaAboutCentroid(1, 1),
                     local.inertiaAboutCentroid(0, 0));  // ascending: z, y, x
  for (int trial = 0; trial < 200; ++trial) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    TriangleMesh mesh = box(h);
    for (Vec3& p : mesh.vertices) p = r * p;
    const Mat3 inertia = meshMassProperties(mesh).inertiaAboutCentroid;
    const PrincipalAxes p = principalAxes(inertia);
    EXPECT_LE((p.moments - moments).cwiseAbs().maxCoeff(), 1e-13 * moments(2)) << trial;
    EXPECT_NEAR(p.axes.determinant(), 1.0, 1e-13) << trial;
    EXPECT_LE((p.axes.transpose() * p.axes - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LE(relErr(p.axes * p.moments.asDiagonal() * p.axes.transpose(), inertia), 1e-13);
    // Smallest moment about the longest (z) axis, largest about the shortest (x), up to sign.
    EXPECT_NEAR(std::abs(p.axes.col(0).dot(r.col(2))), 1.0, 1e-12) << trial;
    EXPECT_NEAR(std::abs(p.axes.col(2).dot(r.col(0))), 1.0, 1e-12) << trial;
  }
}

TEST(PrincipalAxes, RightHandedForEveryInput) {
  // Including a diagonal input that is left-handed in Eigen's column order, and repeated roots.
  testing::Random rng(7103);
  std::vector<Mat3> inputs = {Vec3(3.0, 1.0, 2.0).asDiagonal(), Mat3::Identity(),
                              Vec3(1.0, 2.0, 2.0).asDiagonal()};
  for (int i = 0; i < 100; ++i) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    inputs.push_back(r * Vec3(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0)).asDiagonal() *
                     r.transpose());
  }
  for (const Mat3& inertia : inputs) {
    const PrincipalAxes p = principalAxes(inertia);
    EXPECT_NEAR(p.axes.determinant(), 1.0, 1e-12);
    EXPECT_LE(p.moments(0), p.moments(1));
    EXPECT_LE(p.moments(1), p.moments(2));
    EXPECT_LE(relErr(p.axes * p.moments.asDiagonal() * p.axes.transpose(), inertia), 1e-13);
  }
}

}  // namespace
}  // namespace scatter
