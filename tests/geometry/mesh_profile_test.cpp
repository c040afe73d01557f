// From meshes of revolution to the paper's model (geometry/mesh_profile.h): the symmetry axis
// from the principal moments (prolate, oblate, none), the radius profile r(x) read off a
// tessellated cylinder and cone against their closed forms, and the out-of-round measure:
// 1 - cos(pi / n) for an n-gon, large for the bundled finned submunition.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include "tests/geometry/test_meshes.h"
#include "geometry/mesh_profile.h"
#include "geometry/mesh_topology.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

constexpr double kPi = std::numbers::pi;

// Regular n-gon rings (circumradius r, vertex j at angle 2 pi j / n + phase) at stations x,
// lofted and closed: a ring of radius 0 is an apex, end rings of positive radius get fan caps.
struct Ring {
  double x, r;
};
TriangleMesh loft(const std::vector<Ring>& rings, int n, double phase = 0.0) {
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
        const double t = 2.0 * kPi * j / n + phase;
        m.vertices.emplace_back(ring.x, ring.r * std::cos(t), ring.r * std::sin(t));
      }
    }
    ids.push_back(row);
  }
  auto cap = [&](const std::vector<int>& row, double x, bool minusX) {
    const int c = static_cast<int>(m.vertices.size());
    m.vertices.emplace_back(x, 0.0, 0.0);
    for (int j = 0; j < n; ++j) {
      if (minusX) m.triangles.emplace_back(c, row[(j + 1) % n], row[j]);
      else m.triangles.emplace_back(c, row[j], row[(j + 1) % n]);
    }
  };
  if (rings.front().r > 0.0) cap(ids.front(), rings.front().x, true);
  for (std::size_t i = 0; i + 1 < rings.size(); ++i)
    for (int j = 0; j < n; ++j) {
      const int a = ids[i][j], b = ids[i][(j + 1) % n], c = ids[i + 1][(j + 1) % n], d = ids[i + 1][j];
      if (a != b) m.triangles.emplace_back(a, b, c);
      if (c != d) m.triangles.emplace_back(a, c, d);
    }
  if (rings.back().r > 0.0) cap(ids.back(), rings.back().x, false);
  return m;
}

using testing::readBinaryStl;

std::string bundled(const std::string& name) { return std::string(SCATTER_SOURCE_DIR) + "/meshes/" + name; }

PrincipalAxes turned(const Vec3& moments, const Mat3& r) {
  return principalAxes(r * moments.asDiagonal() * r.transpose());
}

TEST(SymmetryAxis, ProlateGivesTheAxisOfTheSmallMoment) {
  testing::Random rng(7401);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const auto axis = symmetryAxis(turned(Vec3(1.0, 5.0, 5.0), r));
    ASSERT_TRUE(axis) << trial;
    EXPECT_NEAR(std::abs(axis->dot(r.col(0))), 1.0, 1e-12) << trial;
  }
}

TEST(SymmetryAxis, OblateGivesTheAxisOfTheLargeMoment) {
  testing::Random rng(7402);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const auto axis = symmetryAxis(turned(Vec3(3.0, 2.0, 2.0), r));
    ASSERT_TRUE(axis) << trial;
    EXPECT_NEAR(std::abs(axis->dot(r.col(0))), 1.0, 1e-12) << trial;
  }
}

TEST(SymmetryAxis, NoneForAsymmetricOrIsotropicBodies) {
  testing::Random rng(7403);
  const Mat3 r = rng.rotation().toRotationMatrix();
  EXPECT_FALSE(symmetryAxis(turned(Vec3(1.0, 2.0, 3.0), r)));
  EXPECT_FALSE(symmetryAxis(turned(Vec3(2.0, 2.0, 2.0), r)));
  EXPECT_FALSE(symmetryAxis(turned(Vec3(2.0, 2.0 + 1e-4, 2.0 + 2e-4), r)));  // all within 1e-3
}

TEST(SymmetryAxis, ToleranceIsRelativeToTheLargestMoment) {
  // Transverse moments 5 and 5 (1 + d): an axis for d below 1e-3, none above.
  const Mat3 r = Mat3::Identity();
  EXPECT_TRUE(symmetryAxis(turned(Vec3(1.0, 5.0, 5.0 * (1.0 + 0.9e-3)), r)));
  EXPECT_FALSE(symmetryAxis(turned(Vec3(1.0, 5.0, 5.0 * (1.0 + 1.1e-3)), r)));
  EXPECT_TRUE(symmetryAxis(turned(Vec3(1.0, 5.0, 5.0 * (1.0 + 1.1e-3)), r), 2e-3));
  // Scale-free: the same shape in different units.
  EXPECT_TRUE(symmetryAxis(turned(1e-9 * Vec3(1.0, 5.0, 5.0 * (1.0 + 0.9e-3)), r)));
}

TEST(SymmetryAxis, TessellatedCylinderOfAnyAttitude) {
  // A regular n-gon's in-plane second moment is isotropic (n >= 3): the two transverse
  // moments agree to round-off, long or flat.
  testing::Random rng(7404);
  for (double length : {0.3, 0.01}) {
    for (int n : {3, 5, 16}) {
      const Mat3 r = rng.rotation().toRotationMatrix();
      TriangleMesh mesh = loft({{0.0, 0.03}, {length, 0.03}}, n);
      for (Vec3& v : mesh.vertices) v = r * v;
      const auto axis = symmetryAxis(principalAxes(meshMassProperties(mesh).inertiaAboutCentroid));
      ASSERT_TRUE(axis) << n << " " << length;
      EXPECT_NEAR(std::abs(axis->dot(r.col(0))), 1.0, 1e-9) << n << " " << length;
    }
  }
}

TEST(MeshRadiusProfile, TessellatedCylinderIsItsCircumradius) {
  // Every station's largest distance is on a side edge, r = R; outOfRound is largest where a
  // quad's diagonal crosses the station at the middle of a chord, R cos(pi / n): mid-length
  // for a single band of quads, a station when the count is odd.
  testing::Random rng(7405);
  const double radius = 0.03, length = 0.3;
  for (int n : {8, 16, 64}) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const Vec3 origin = rng.inBox(1.0);
    TriangleMesh mesh = loft({{-0.1, radius}, {-0.1 + length, radius}}, n, 0.3);
    for (Vec3& v : mesh.vertices) v = r * v + origin;
    const int stations = 65;
    const MeshRadiusProfile p = meshRadiusProfile(mesh, origin, r.col(0), stations);
    ASSERT_EQ(p.profile.points.size(), static_cast<std::size_t>(stations));
    for (int s = 0; s < stations; ++s) {
      EXPECT_NEAR(p.profile.points[s].x, -0.1 + length * s / (stations - 1), 1e-12) << s;
      EXPECT_NEAR(p.profile.points[s].r, radius, 1e-12) << n << " station " << s;
    }
    EXPECT_NEAR(p.outOfRound, 1.0 - std::cos(kPi / n), 1e-9) << n;
  }
}

TEST(MeshRadiusProfile, TessellatedConeIsLinear) {
  // Base radius R at x = 0, apex at x = H: the circumradius of the section is R (1 - x / H).
  const double radius = 0.05, height = 0.2;
  const int n = 12, stations = 41;
  const TriangleMesh mesh = loft({{0.0, radius}, {height, 0.0}}, n);
  const MeshRadiusProfile p = meshRadiusProfile(mesh, Vec3::Zero(), Vec3::UnitX(), stations);
  for (int s = 0; s < stations; ++s) {
    const double x = height * s / (stations - 1);
    EXPECT_NEAR(p.profile.points[s].x, x, 1e-15) << s;
    EXPECT_NEAR(p.profile.points[s].r, radius * (1.0 - x / height), 1e-15) << s;
  }
  EXPECT_LE(p.outOfRound, 1.0 - std::cos(kPi / n) + 1e-12);
  // Read from the apex side (axis reversed): the same profile, mirrored.
  const MeshRadiusProfile back = meshRadiusProfile(mesh, Vec3(height, 0.0, 0.0), -Vec3::UnitX(), stations);
  for (int s = 0; s < stations; ++s)
    EXPECT_NEAR(back.profile.points[s].r, p.profile.points[stations - 1 - s].r, 1e-15) << s;
}

TEST(MeshRadiusProfile, RejectsFewerThanTwoStations) {
  const TriangleMesh mesh = loft({{0.0, 1.0}, {1.0, 1.0}}, 6);
  EXPECT_THROW(meshRadiusProfile(mesh, Vec3::Zero(), Vec3::UnitX(), 1), std::invalid_argument);
}

struct Bundled {
  TriangleMesh mesh;
  Vec3 centroid;
  PrincipalAxes principal;
};
Bundled loadBundled(const std::string& name) {
  Bundled b;
  b.mesh = readBinaryStl(bundled(name));
  const MeshMassProperties m = meshMassProperties(b.mesh);
  b.centroid = m.centroid;
  b.principal = principalAxes(m.inertiaAboutCentroid);
  return b;
}

TEST(MeshRadiusProfile, BundledSubmunitionsRoundAndFinned) {
  // Coarse: 16-gon rings, so 1 - cos(pi / 16) = 1.9% at most; fine: 128-gon, 0.03%.
  // Finned: four fins of 15 mm over a 30 mm body, far beyond kMaxOutOfRound, though the
  // fins' fourfold symmetry keeps two equal transverse moments (a symmetry axis is found).
  struct Case {
    const char* file;
    int around;
  };
  for (const Case c : {Case{"submunition-coarse.stl", 16}, Case{"submunition-fine.stl", 128}}) {
    const Bundled b = loadBundled(c.file);
    ASSERT_TRUE(meshTopology(b.mesh).watertight()) << c.file;
    const auto axis = symmetryAxis(b.principal);
    ASSERT_TRUE(axis) << c.file;
    EXPECT_NEAR(std::abs(axis->x()), 1.0, 1e-6) << c.file;
    const MeshRadiusProfile p = meshRadiusProfile(b.mesh, b.centroid, *axis, 256);
    // Float STL coordinates: 1e-7 relative slack on the n-gon figure.
    EXPECT_LE(p.outOfRound, 1.0 - std::cos(kPi / c.around) + 1e-6) << c.file;
    EXPECT_GT(p.outOfRound, 0.0) << c.file;
    EXPECT_LE(p.outOfRound, kMaxOutOfRound) << c.file;
    double largest = 0.0;
    for (const ProfilePoint& q : p.profile.points) largest = std::max(largest, q.r);
    EXPECT_NEAR(largest, 0.03, 1e-6) << c.file;  // the cylinder's radius
    EXPECT_NEAR(p.profile.points.back().x - p.profile.points.front().x, 0.30, 1e-6) << c.file;
  }
  const Bundled finned = loadBundled("submunition-finned.stl");
  ASSERT_TRUE(meshTopology(finned.mesh).watertight());
  const auto axis = symmetryAxis(finned.principal);
  ASSERT_TRUE(axis);
  EXPECT_NEAR(std::abs(axis->x()), 1.0, 1e-6);
  const MeshRadiusProfile p = meshRadiusProfile(finned.mesh, finned.centroid, *axis, 256);
  EXPECT_GT(p.outOfRound, 0.2);
  EXPECT_GT(p.outOfRound, kMaxOutOfRound);
}

}  // namespace
}  // namespace scatter
