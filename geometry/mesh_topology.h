// Clean-up and checks of an imported triangle mesh: degenerate triangles, closedness
// (watertight: every edge shared by exactly two triangles that run it in opposite directions).
#pragma once

#include "geometry/triangle_mesh.h"

namespace scatter {

// Removes triangles with a repeated vertex index or zero area (|cross| at or below 1e-14 of
// the squared longest edge); returns how many were dropped.
int dropDegenerateTriangles(TriangleMesh& mesh);

// Merges vertices that are equal to the bit (what assimp's JoinIdenticalVertices leaves split
// across sub-meshes), re-indexing the triangles; returns how many were merged.
int joinIdenticalVertices(TriangleMesh& mesh);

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
