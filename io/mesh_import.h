// Mesh import (issue 3): any format assimp reads, scaled, cleaned and validated, as a closed
// triangle mesh in the file's own axes.
//
// Pipeline: assimp reads and triangulates; every node's meshes are placed by the node's
// accumulated transform (nested nodes and several meshes per node each keep their own vertex
// offsets); points and lines are dropped; vertices equal to the bit are joined across meshes
// (our own exact join, not assimp's JoinIdenticalVertices step: that one merges within an
// epsilon, which can weld distinct vertices, and it was 98% of assimp's read time on a
// 100,000-triangle STL, docs/performance.md);
// degenerate triangles are dropped and counted; then the checks: no triangles, non-finite
// coordinates, zero volume (error), inverted orientation (flipped, and said), open
// (non-watertight, reported: the caller decides, since mass properties need a closed mesh).
// Every failure throws io::InputError naming the file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geometry/mesh_topology.h"
#include "geometry/triangle_mesh.h"

namespace scatter::io {

// The post-processing importMesh asks of assimp (io/mesh_import.cpp says why each step).
extern const unsigned kAssimpImportFlags;

// Bounds on what an import may hold, so a hostile file cannot exhaust memory.
inline constexpr std::size_t kMaxImportTriangles = 20'000'000;
// The range of sizes (largest extent of the bounding box, m, after scaling) whose mass
// properties double precision holds: they grow as size^5.
inline constexpr double kMinImportSize = 1e-60;
inline constexpr double kMaxImportSize = 1e60;

struct ImportedMesh {
  TriangleMesh mesh;  // file axes, metres (file units times scale)
  int sourceMeshes = 0;
  int droppedDegenerateTriangles = 0;
  int droppedNonTriangles = 0;  // points and lines
  int joinedVertices = 0;
  bool flipped = false;  // closed mesh with negative signed volume, turned outward
  MeshTopology topology;
  double signedVolume = 0.0;  // after any flip
  std::vector<std::string> notes;  // one line each: what was changed or found
  bool watertight() const { return topology.watertight(); }
};

// `key` names the scene key (or command-line option) the path came from, for messages.
ImportedMesh importMesh(const std::filesystem::path& file, double scale,
                        const std::string& key = "");

}  // namespace scatter::io
