#include "geometry/mesh_topology.h"

#include <algorithm>
#include <map>
#include <tuple>
#include <utility>

namespace scatter {

int dropDegenerateTriangles(TriangleMesh& mesh) {
  const auto before = mesh.triangles.size();
  std::erase_if(mesh.triangles, [&](const Eigen::Vector3i& t) {
    if (t(0) == t(1) || t(1) == t(2) || t(2) == t(0)) return true;
    const Vec3& a = mesh.vertices[t(0)];
    const Vec3& b = mesh.vertices[t(1)];
    const Vec3& c = mesh.vertices[t(2)];
    const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    return !((b - a).cross(c - a).norm() > 1e-14 * longest2);
  });
  return static_cast<int>(before - mesh.triangles.size());
}

int joinIdenticalVertices(TriangleMesh& mesh) {
  auto key = [](const Vec3& v) { return std::make_tuple(v.x(), v.y(), v.z()); };
  std::map<std::tuple<double, double, double>, int> index;
  std::vector<int> remap(mesh.vertices.size());
  std::vector<Vec3> unique;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto [it, inserted] = index.emplace(key(mesh.vertices[i]), static_cast<int>(unique.size()));
    if (inserted) unique.push_back(mesh.vertices[i]);
    remap[i] = it->second;
  }
  const int merged = static_cast<int>(mesh.vertices.size() - unique.size());
  for (Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) t(k) = remap[t(k)];
  mesh.vertices = std::move(unique);
  return merged;
}

MeshTopology meshTopology(const TriangleMesh& mesh) {
  // For each undirected edge: how many triangles run it low->high and high->low.
  std::map<std::pair<int, int>, std::pair<int, int>> edges;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int from = t(k), to = t((k + 1) % 3);
      auto& uses = edges[{std::min(from, to), std::max(from, to)}];
      (from < to ? uses.first : uses.second) += 1;
    }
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

void flipOrientation(TriangleMesh& mesh) {
  for (Eigen::Vector3i& t : mesh.triangles) std::swap(t(1), t(2));
}

}  // namespace scatter
