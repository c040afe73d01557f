#include "geometry/mesh_topology.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace scatter {

int dropDegenerateTriangles(TriangleMesh& mesh) {
  const auto before = mesh.triangles.size();
  std::erase_if(mesh.triangles, [&](const Eigen::Vector3i& t) {
    if (t(0) == t(1) || t(1) == t(2) || t(2) == t(0)) return true;
    const Vec3& a = mesh.vertices[t(0)];
    const Vec3& b = mesh.vertices[t(1)];
    const Vec3& c = mesh.vertices[t(2)];
    // In units of the triangle's largest coordinate difference: the test is the same ratio in
    // any unit, and its squares then neither underflow nor overflow. (In metres, a mesh scaled
    // by 1e-100 had every |cross|^2 underflow to zero, and every triangle was dropped.)
    const Vec3 ab = b - a, ac = c - a, bc = c - b;
    const double unit =
        std::max({ab.cwiseAbs().maxCoeff(), ac.cwiseAbs().maxCoeff(), bc.cwiseAbs().maxCoeff()});
    if (!(unit > 0.0)) return true;  // three equal vertices
    const Vec3 u = ab / unit, v = ac / unit, w = bc / unit;
    const double longest2 = std::max({u.squaredNorm(), w.squaredNorm(), v.squaredNorm()});
    return !(u.cross(v).norm() > 1e-14 * longest2);
  });
  return static_cast<int>(before - mesh.triangles.size());
}

namespace {

// The bits of a coordinate, -0 taken as +0 (they compare equal, and join, as they did when the
// join was a std::map ordered by value; non-finite coordinates never get here, importMesh
// refuses them first).
std::uint64_t bitsOf(double x) {
  const double normalized = x == 0.0 ? 0.0 : x;
  std::uint64_t bits;
  std::memcpy(&bits, &normalized, sizeof bits);
  return bits;
}

// A 64-bit mix (the finaliser of SplitMix64): every input bit moves every output bit, so the
// low bits that pick a slot do not just repeat the low bits of the mantissas.
std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  return h ^ (h >> 31);
}

std::size_t hashOf(const Vec3& v) {
  return static_cast<std::size_t>(mix(bitsOf(v.x()) ^ mix(bitsOf(v.y()) ^ mix(bitsOf(v.z())))));
}

}  // namespace

// Open addressing, linear probing, load at most 1/2 (short probe runs), doubled when full.
// The table is only looked up, never iterated, so the result (first occurrences, in input
// order) does not depend on the hash; equality is exact (==), so only equal coordinates join.
VertexJoiner::VertexJoiner(std::size_t expectedDistinct) {
  std::size_t size = 16;
  while (size < 2 * expectedDistinct) size *= 2;
  table_.assign(size, -1);
  mask_ = size - 1;
  unique_.reserve(expectedDistinct);
}

void VertexJoiner::grow() {
  table_.assign(2 * table_.size(), -1);
  mask_ = table_.size() - 1;
  for (std::size_t i = 0; i < unique_.size(); ++i) {
    std::size_t slot = hashOf(unique_[i]) & mask_;
    while (table_[slot] >= 0) slot = (slot + 1) & mask_;
    table_[slot] = static_cast<int>(i);
  }
}

int VertexJoiner::add(const Vec3& v) {
  for (std::size_t slot = hashOf(v) & mask_;; slot = (slot + 1) & mask_) {
    const int found = table_[slot];
    if (found >= 0) {
      if (unique_[static_cast<std::size_t>(found)] == v) return found;
      continue;
    }
    const int index = static_cast<int>(unique_.size());
    table_[slot] = index;
    unique_.push_back(v);
    if (2 * unique_.size() > table_.size()) grow();
    return index;
  }
}

std::vector<Vec3> VertexJoiner::takeVertices() {
  unique_.shrink_to_fit();
  return std::move(unique_);
}

int joinIdenticalVertices(TriangleMesh& mesh) {
  // Sized for a triangle soup as STL stores it (each vertex about six times over); the
  // table grows if there are more.
  VertexJoiner joiner(mesh.vertices.size() / 4);
  std::vector<int> remap(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) remap[i] = joiner.add(mesh.vertices[i]);
  const int merged = static_cast<int>(mesh.vertices.size() - joiner.vertices().size());
  for (Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) t(k) = remap[t(k)];
  mesh.vertices = joiner.takeVertices();
  return merged;
}

MeshTopology meshTopology(const TriangleMesh& mesh) {
  // Each triangle side is filed under its lower vertex (a counting sort: offsets by vertex,
  // then the sides), as its higher vertex times two plus its direction (0: runs low to high).
  // Within one vertex's few sides a sort brings the copies of an undirected edge together.
  // Everything is counted, nothing depends on an order but the input's.
  const std::size_t vertexCount = mesh.vertices.size();
  std::vector<int> first(vertexCount + 1, 0);
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++first[static_cast<std::size_t>(std::min(t(k), t((k + 1) % 3))) + 1];
  for (std::size_t v = 0; v < vertexCount; ++v) first[v + 1] += first[v];
  std::vector<std::int64_t> sides(static_cast<std::size_t>(first[vertexCount]));
  std::vector<int> fill(first.begin(), first.end() - 1);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int from = t(k), to = t((k + 1) % 3);
      const int low = std::min(from, to), high = std::max(from, to);
      sides[static_cast<std::size_t>(fill[static_cast<std::size_t>(low)]++)] =
          2 * static_cast<std::int64_t>(high) + (from < to ? 0 : 1);
    }
  }
  MeshTopology topology;
  for (std::size_t v = 0; v < vertexCount; ++v) {
    const auto begin = sides.begin() + first[v], end = sides.begin() + first[v + 1];
    std::sort(begin, end);
    for (auto run = begin; run != end;) {
      const std::int64_t edge = *run / 2;
      int forward = 0, backward = 0;
      for (; run != end && *run / 2 == edge; ++run) (*run % 2 == 0 ? forward : backward) += 1;
      const int total = forward + backward;
      if (total == 1) ++topology.boundaryEdges;
      else if (total > 2) ++topology.nonManifoldEdges;
      else if (forward != 1) ++topology.inconsistentEdges;
    }
  }
  return topology;
}

void flipOrientation(TriangleMesh& mesh) {
  for (Eigen::Vector3i& t : mesh.triangles) std::swap(t(1), t(2));
}

}  // namespace scatter
