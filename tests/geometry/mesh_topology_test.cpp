// Clean-up and closedness checks of imported meshes (geometry/mesh_topology.h): a closed box
// is watertight; removing, flipping, adding or fanning triangles gives the exact counts of
// boundary, inconsistent and non-manifold edges; degenerate triangles are dropped and counted,
// slivers kept; vertices equal to the bit are joined, one ulp apart are not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <utility>

#include "geometry/mesh_topology.h"

namespace scatter {
namespace {

TriangleMesh box(double h = 1.0) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

// Every triangle with its own three vertices, as an STL file stores them.
TriangleMesh soup(const TriangleMesh& m) {
  TriangleMesh s;
  for (const Eigen::Vector3i& t : m.triangles) {
    const int base = static_cast<int>(s.vertices.size());
    for (int k = 0; k < 3; ++k) s.vertices.push_back(m.vertices[t(k)]);
    s.triangles.emplace_back(base, base + 1, base + 2);
  }
  return s;
}

TEST(MeshTopology, ClosedBoxIsWatertight) {
  const MeshTopology t = meshTopology(box());
  EXPECT_EQ(t.boundaryEdges, 0);
  EXPECT_EQ(t.nonManifoldEdges, 0);
  EXPECT_EQ(t.inconsistentEdges, 0);
  EXPECT_TRUE(t.watertight());
}

TEST(MeshTopology, OpenBoxCountsTheRimOfTheMissingFace) {
  // Removing the two triangles of the -z face: its diagonal goes with them, its 4 sides stay
  // with one triangle each.
  TriangleMesh m = box();
  m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 2);
  const MeshTopology t = meshTopology(m);
  EXPECT_EQ(t.boundaryEdges, 4);
  EXPECT_EQ(t.nonManifoldEdges, 0);
  EXPECT_EQ(t.inconsistentEdges, 0);
  EXPECT_FALSE(t.watertight());
  // One triangle only: the diagonal is a boundary edge too.
  m = box();
  m.triangles.erase(m.triangles.begin());
  EXPECT_EQ(meshTopology(m).boundaryEdges, 3);
}

TEST(MeshTopology, FlippedTriangleMakesItsThreeEdgesInconsistent) {
  TriangleMesh m = box();
  std::swap(m.triangles[5](1), m.triangles[5](2));
  const MeshTopology t = meshTopology(m);
  EXPECT_EQ(t.inconsistentEdges, 3);
  EXPECT_EQ(t.boundaryEdges, 0);
  EXPECT_EQ(t.nonManifoldEdges, 0);
  EXPECT_FALSE(t.watertight());
}

TEST(MeshTopology, FinOnAnEdgeIsNonManifold) {
  // A third triangle on the edge 0-1 of the closed box: that edge has three users, the fin's
  // two other edges one each.
  TriangleMesh m = box();
  m.vertices.emplace_back(0.0, -3.0, -3.0);
  m.triangles.emplace_back(0, 1, 8);
  MeshTopology t = meshTopology(m);
  EXPECT_EQ(t.nonManifoldEdges, 1);
  EXPECT_EQ(t.boundaryEdges, 2);
  EXPECT_FALSE(t.watertight());
  // Two closed boxes sharing one edge (vertex indices shared): four users, no boundary.
  TriangleMesh two = box();
  TriangleMesh other = box();
  // Place the second box so that its edge 6-7 (y = z = +h) lands on the first one's edge 0-1
  // (y = z = -h): shift by (0, -2, -2) and reuse vertices 0 and 1.
  const int offset = static_cast<int>(two.vertices.size());
  std::vector<int> map(8);
  for (int i = 0; i < 8; ++i) {
    const Vec3 p = other.vertices[i] + Vec3(0.0, -2.0, -2.0);
    if (i == 6) map[i] = 0;
    else if (i == 7) map[i] = 1;
    else {
      map[i] = static_cast<int>(two.vertices.size());
      two.vertices.push_back(p);
    }
  }
  ASSERT_EQ(two.vertices[map[6]], other.vertices[6] + Vec3(0.0, -2.0, -2.0));
  for (const Eigen::Vector3i& tri : other.triangles) two.triangles.emplace_back(map[tri(0)], map[tri(1)], map[tri(2)]);
  ASSERT_EQ(static_cast<int>(two.vertices.size()), offset + 6);
  t = meshTopology(two);
  EXPECT_EQ(t.nonManifoldEdges, 1);
  EXPECT_EQ(t.boundaryEdges, 0);
  EXPECT_EQ(t.inconsistentEdges, 0);
}

TEST(DropDegenerateTriangles, DropsRepeatedIndicesAndZeroAreaKeepsSlivers) {
  TriangleMesh m = box();
  const int n = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, 5.0);   // n
  m.vertices.emplace_back(1.0, 1.0, 5.0);   // n + 1
  m.vertices.emplace_back(2.0, 2.0, 5.0);   // n + 2: collinear with the two before
  m.vertices.emplace_back(1.0, 1.0 + 1e-6, 5.0);  // n + 3: a sliver of relative height 1e-6
  m.triangles.emplace_back(0, 0, 1);           // repeated index
  m.triangles.emplace_back(2, 3, 3);           // repeated index
  m.triangles.emplace_back(n, n + 1, n + 2);   // zero area, distinct indices
  m.triangles.emplace_back(n, n + 2, n + 3);   // thin but real: kept
  EXPECT_EQ(dropDegenerateTriangles(m), 3);
  ASSERT_EQ(m.triangles.size(), 13u);
  EXPECT_EQ(m.triangles.back(), Eigen::Vector3i(n, n + 2, n + 3));
  // The box's own triangles are untouched and in order.
  const TriangleMesh b = box();
  for (int i = 0; i < 12; ++i) EXPECT_EQ(m.triangles[i], b.triangles[i]);
  // Nothing to drop: zero.
  TriangleMesh clean = box();
  EXPECT_EQ(dropDegenerateTriangles(clean), 0);
  EXPECT_EQ(clean.triangles.size(), 12u);
}

TEST(DropDegenerateTriangles, ScaleInvariant) {
  // The test is relative to the longest edge: the same shapes at 1e-9 m and 1e9 m, and at
  // 1e-150 m and 1e150 m, where |cross|^2 in metres would underflow or overflow.
  for (double scale : {1e-150, 1e-100, 1e-9, 1.0, 1e9, 1e100, 1e150}) {
    TriangleMesh m;
    m.vertices = {Vec3(0, 0, 0) * scale, Vec3(1, 0, 0) * scale, Vec3(2, 0, 0) * scale,
                  Vec3(1, 1e-6, 0) * scale};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    EXPECT_EQ(dropDegenerateTriangles(m), 1) << scale;
    EXPECT_EQ(m.triangles.size(), 1u) << scale;
  }
}

TEST(JoinIdenticalVertices, TriangleSoupBecomesTheClosedBox) {
  TriangleMesh m = soup(box());
  ASSERT_EQ(m.vertices.size(), 36u);
  EXPECT_EQ(meshTopology(m).boundaryEdges, 36);  // every edge its own before joining
  EXPECT_EQ(joinIdenticalVertices(m), 28);
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_TRUE(meshTopology(m).watertight());
  // The triangles still name the same points, in the same winding.
  const TriangleMesh b = box();
  for (std::size_t i = 0; i < b.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.vertices[m.triangles[i](k)], b.vertices[b.triangles[i](k)]);
  EXPECT_NEAR(signedVolume(m), 8.0, 1e-14);
  // Joining again changes nothing.
  EXPECT_EQ(joinIdenticalVertices(m), 0);
}

TEST(JoinIdenticalVertices, OneUlpApartStaysSplit) {
  TriangleMesh m = soup(box());
  // Nudge the first copy of the corner (-1, -1, -1) by one ulp in x: it no longer joins.
  ASSERT_EQ(m.vertices[0], Vec3(-1, -1, -1));
  m.vertices[0].x() = std::nextafter(-1.0, 0.0);
  EXPECT_EQ(joinIdenticalVertices(m), 27);
  EXPECT_EQ(m.vertices.size(), 9u);
  const MeshTopology t = meshTopology(m);
  EXPECT_EQ(t.boundaryEdges, 4);  // the nudged triangle's two edges at that corner, and their mates
  EXPECT_FALSE(t.watertight());
}

TEST(FlipOrientation, NegatesTheVolumeAndStaysWatertight) {
  TriangleMesh m = box(0.5);
  flipOrientation(m);
  EXPECT_NEAR(signedVolume(m), -1.0, 1e-15);
  EXPECT_TRUE(meshTopology(m).watertight());
  flipOrientation(m);
  EXPECT_NEAR(signedVolume(m), 1.0, 1e-15);
  EXPECT_EQ(m.triangles, box(0.5).triangles);
}

// The join and the edge count as they were written first, with std::map: the references the
// hashed join and the bucketed count must agree with exactly.
int referenceJoin(TriangleMesh& mesh) {
  std::map<std::tuple<double, double, double>, int> index;
  std::vector<int> remap(mesh.vertices.size());
  std::vector<Vec3> unique;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& v = mesh.vertices[i];
    const auto [it, inserted] = index.emplace(std::make_tuple(v.x(), v.y(), v.z()), static_cast<int>(unique.size()));
    if (inserted) unique.push_back(v);
    remap[i] = it->second;
  }
  const int merged = static_cast<int>(mesh.vertices.size() - unique.size());
  for (Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) t(k) = remap[t(k)];
  mesh.vertices = std::move(unique);
  return merged;
}

MeshTopology referenceTopology(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, std::pair<int, int>> edges;
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int from = t(k), to = t((k + 1) % 3);
      auto& uses = edges[{std::min(from, to), std::max(from, to)}];
      (from < to ? uses.first : uses.second) += 1;
    }
  MeshTopology topology;
  for (const auto& [edge, uses] : edges) {
    const int total = uses.first + uses.second;
    if (total == 1) ++topology.boundaryEdges;
    else if (total > 2) ++topology.nonManifoldEdges;
    else if (uses.first != 1) ++topology.inconsistentEdges;
  }
  return topology;
}

TEST(JoinIdenticalVertices, AgreesWithAnOrderedMapOnRandomSoups) {
  // Coordinates drawn from a few values (many exact repeats), including -0 and +0, which
  // compare equal and must join; the survivors must be the first occurrences, in order.
  std::mt19937_64 rng(20261214);
  const double values[] = {-0.0, 0.0, 1.0, -1.0, 0.1, 1e-300, std::nextafter(1.0, 2.0), 3e8};
  std::uniform_int_distribution<int> pick(0, 7);
  for (int trial = 0; trial < 20; ++trial) {
    TriangleMesh m;
    for (int i = 0; i < 3 * 400; ++i) m.vertices.emplace_back(values[pick(rng)], values[pick(rng)], values[pick(rng)]);
    for (int i = 0; i < 400; ++i) m.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
    TriangleMesh expected = m;
    const int expectedMerged = referenceJoin(expected);
    EXPECT_EQ(joinIdenticalVertices(m), expectedMerged) << trial;
    ASSERT_EQ(m.vertices.size(), expected.vertices.size()) << trial;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      // Bitwise, so a -0 kept where the reference keeps -0.
      EXPECT_EQ(std::signbit(m.vertices[i].x()), std::signbit(expected.vertices[i].x())) << trial;
      EXPECT_EQ(m.vertices[i], expected.vertices[i]) << trial;
    }
    EXPECT_EQ(m.triangles, expected.triangles) << trial;
  }
}

TEST(MeshTopology, AgreesWithAnOrderedMapOnRandomMeshes) {
  // Random triples over a few vertices: boundary, inconsistent and non-manifold edges of every
  // multiplicity, fans included.
  std::mt19937_64 rng(4242);
  for (int trial = 0; trial < 50; ++trial) {
    const int vertexCount = 4 + trial;
    std::uniform_int_distribution<int> pick(0, vertexCount - 1);
    TriangleMesh m;
    m.vertices.assign(static_cast<std::size_t>(vertexCount), Vec3::Zero());
    for (int i = 0; i < 3 * vertexCount; ++i) {
      const int a = pick(rng), b = pick(rng), c = pick(rng);
      if (a != b && b != c && c != a) m.triangles.emplace_back(a, b, c);
    }
    const MeshTopology expected = referenceTopology(m), got = meshTopology(m);
    EXPECT_EQ(got.boundaryEdges, expected.boundaryEdges) << trial;
    EXPECT_EQ(got.nonManifoldEdges, expected.nonManifoldEdges) << trial;
    EXPECT_EQ(got.inconsistentEdges, expected.inconsistentEdges) << trial;
  }
  TriangleMesh closed = soup(box());
  joinIdenticalVertices(closed);
  EXPECT_TRUE(meshTopology(closed).watertight());
  EXPECT_TRUE(meshTopology(TriangleMesh{}).watertight());  // no edges at all
}

}  // namespace
}  // namespace scatter
