// Test support: an independent reader of binary STL (float triples, vertices joined bit for
// bit), so geometry and core tests can load the bundled meshes without io/, and io's tests
// have a second opinion on what assimp read.
#pragma once

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "geometry/mesh_topology.h"
#include "geometry/triangle_mesh.h"

namespace scatter::testing {

inline TriangleMesh readBinaryStl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 84) throw std::runtime_error("cannot read " + path);
  std::uint32_t count;
  std::memcpy(&count, bytes.data() + 80, 4);
  if (bytes.size() < 84 + 50ull * count) throw std::runtime_error("short STL " + path);
  TriangleMesh m;
  for (std::uint32_t t = 0; t < count; ++t) {
    const char* p = bytes.data() + 84 + 50ull * t + 12;
    const int base = static_cast<int>(m.vertices.size());
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, p + 12 * k, 12);
      m.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    m.triangles.emplace_back(base, base + 1, base + 2);
  }
  joinIdenticalVertices(m);
  return m;
}

}  // namespace scatter::testing
