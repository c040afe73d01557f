// Clean-up and checks of an imported triangle mesh: degenerate triangles, closedness
// (watertight: every edge shared by exactly two triangles that run it in opposite directions).
#pragma once

#include <cstddef>
#include <vector>

#include "geometry/triangle_mesh.h"

namespace scatter {

// Removes triangles with a repeated vertex index or zero area (|cross| at or below 1e-14 of
// the squared longest edge); returns how many were dropped.
int dropDegenerateTriangles(TriangleMesh& mesh);

// Merges vertices whose coordinates are exactly equal (==: equal to the bit, except that -0
// and +0 are one), re-indexing the triangles; returns how many were merged. The survivors are
// the first occurrences, in input order. Coordinates must be finite.
int joinIdenticalVertices(TriangleMesh& mesh);

// The join of joinIdenticalVertices one vertex at a time, for a reader that joins as it reads
// (io/mesh_import.cpp: the unjoined vertices of a triangle soup are never stored). add()
// returns the index of v among the distinct vertices so far, first occurrences in order.
class VertexJoiner {
 public:
  explicit VertexJoiner(std::size_t expectedDistinct = 0);
  int add(const Vec3& v);
  const std::vector<Vec3>& vertices() const { return unique_; }
  std::vector<Vec3> takeVertices();

 private:
  void grow();
  std::vector<int> table_;  // open addressing: an index into unique_, or -1
  std::size_t mask_ = 0;
  std::vector<Vec3> unique_;
};

struct MeshTopology {
  int boundaryEdges = 0;      // used by one triangle only
  int nonManifoldEdges = 0;   // used by three or more
  int inconsistentEdges = 0;  // two triangles running the edge the same way
  bool watertight() const {
    return boundaryEdges == 0 && nonManifoldEdges == 0 && inconsistentEdges == 0;
  }
};
MeshTopology meshTopology(const TriangleMesh& mesh);

// Reverses every triangle (for a closed mesh with negative signed volume).
void flipOrientation(TriangleMesh& mesh);

}  // namespace scatter
