#include "io/mesh_import.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <functional>
#include <system_error>
#include <vector>

#include "io/mesh_header_check.h"
#include "io/number_format.h"
#include "io/scene.h"

namespace scatter::io {

const unsigned kAssimpImportFlags =
    aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType;

namespace {

// Gathering, scaling and joining in one pass: each node's meshes are placed by the node's
// accumulated transform, every vertex is checked finite, scaled and joined as it is read
// (VertexJoiner: exactly equal coordinates, after scaling, as joinIdenticalVertices would join
// them), so the unjoined vertices (300,000 for a 100,000-triangle STL, which stores three per
// triangle) are never stored.
struct Collector {
  const aiScene& scene;
  double scale;
  ImportedMesh& out;
  VertexJoiner& joiner;
  std::size_t vertexCount = 0;  // before joining
  std::vector<int> local;       // this mesh's vertex indices to joined indices
  const std::function<InputError(const std::string&)>& fail;

  void node(const aiNode& n, const aiMatrix4x4& parent) {
    const aiMatrix4x4 transform = parent * n.mTransformation;
    // Skipping the identity is exact: 1 x + 0 y + 0 z + 0 is x for finite x (bar the sign of
    // a zero), and a non-finite coordinate is an error either way. Exactly the identity:
    // aiMatrix4x4::IsIdentity() allows 1e-2 off, which would drop a small transform.
    const bool identity = transform == aiMatrix4x4();
    for (unsigned m = 0; m < n.mNumMeshes; ++m) {
      // A mesh used by two nodes is placed twice, each with its own transform.
      const aiMesh& mesh = *scene.mMeshes[n.mMeshes[m]];
      local.resize(mesh.mNumVertices);
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const aiVector3D p = identity ? mesh.mVertices[v] : transform * mesh.mVertices[v];
        const Vec3 position(p.x, p.y, p.z);
        if (!position.allFinite()) throw fail("has a non-finite vertex coordinate");
        const Vec3 scaled = position * scale;
        if (!scaled.allFinite()) throw fail("has a vertex coordinate that overflows once scaled");
        local[v] = joiner.add(scaled);
      }
      vertexCount += mesh.mNumVertices;
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace& face = mesh.mFaces[f];
        if (face.mNumIndices != 3) {
          ++out.droppedNonTriangles;
          continue;
        }
        // ValidateDataStructure has checked the indices; this keeps a loader's bad index an
        // error, not a read out of bounds, should that step ever be dropped.
        for (int k = 0; k < 3; ++k)
          if (face.mIndices[k] >= mesh.mNumVertices) throw fail("has a face with a vertex index out of range");
        out.mesh.triangles.emplace_back(local[face.mIndices[0]], local[face.mIndices[1]],
                                        local[face.mIndices[2]]);
      }
      ++out.sourceMeshes;
    }
    for (unsigned c = 0; c < n.mNumChildren; ++c) node(*n.mChildren[c], transform);
  }
};

}  // namespace

ImportedMesh importMesh(const std::filesystem::path& file, double scale, const std::string& key) {
  const std::string name = file.string();
  auto fail = [&](const std::string& problem) { return InputError(name, key, "", problem); };
  if (!std::isfinite(scale) || scale <= 0.0) throw fail("scale must be positive and finite");
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw fail("mesh file not found");
  if (std::filesystem::is_directory(file, ec)) throw fail("is a directory, not a mesh file");

  if (const auto problem = declaredCountsProblem(file)) throw fail(*problem);

  Assimp::Importer importer;
  // ValidateDataStructure runs before the other steps and turns a loader's inconsistent output
  // into an error: without it a 300-byte OFF file whose header claims more vertices than it
  // has (assimp's invalid/OutOfMemory.off) leaves faces with no indices, and Triangulate's
  // ai_assert aborts the process.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(name, kAssimpImportFlags);
  if (!scene || !scene->mRootNode) {
    std::string why = importer.GetErrorString();
    for (char& c : why)
      if (c == '\n' || c == '\r') c = ' ';
    throw fail("assimp cannot read it: " + (why.empty() ? std::string("unknown format") : why));
  }

  ImportedMesh out;
  std::size_t triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) triangles += scene->mMeshes[m]->mNumFaces;
  if (triangles > kMaxImportTriangles)
    throw fail("has " + std::to_string(triangles) + " faces, more than the limit of " +
               std::to_string(kMaxImportTriangles));
  std::size_t vertices = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) vertices += scene->mMeshes[m]->mNumVertices;
  // Sized for a triangle soup (STL: each vertex about six times over); it grows if need be.
  VertexJoiner joiner(vertices / 4);
  out.mesh.triangles.reserve(triangles);
  const std::function<InputError(const std::string&)> failWith = fail;
  Collector collector{*scene, scale, out, joiner, 0, {}, failWith};
  collector.node(*scene->mRootNode, aiMatrix4x4());
  out.joinedVertices = static_cast<int>(collector.vertexCount - joiner.vertices().size());
  out.mesh.vertices = joiner.takeVertices();
  if (out.mesh.triangles.empty()) throw fail("has no triangles");
  // The bounding box, for the size range here and the zero-volume test below (dropping
  // triangles keeps every vertex).
  Vec3 lo = out.mesh.vertices.front(), hi = lo;
  for (const Vec3& v : out.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Vec3 box = hi - lo;
  {
    // Volume, moments and inertia grow as size^3 to size^5: beyond 1e+-60 m (1e+-300 for the
    // inertia) double precision cannot hold them, and every later check would fail for that
    // reason under another name ("zero volume", "degenerate").
    const double size = box.maxCoeff();
    if (!(size >= kMinImportSize && size <= kMaxImportSize))
      throw fail("is " + formatDouble(size) + " m across after scale " + formatDouble(scale) +
                 ", outside the " + formatDouble(kMinImportSize) + " to " +
                 formatDouble(kMaxImportSize) +
                 " m that double precision holds for its mass properties (size^5): scale it "
                 "nearer to metres");
  }
  out.droppedDegenerateTriangles = dropDegenerateTriangles(out.mesh);
  if (out.mesh.triangles.empty()) throw fail("has no triangles that are not degenerate");
  if (out.droppedNonTriangles > 0)
    out.notes.push_back("dropped " + std::to_string(out.droppedNonTriangles) + " point or line faces");
  if (out.droppedDegenerateTriangles > 0)
    out.notes.push_back("dropped " + std::to_string(out.droppedDegenerateTriangles) +
                        " degenerate triangles");

  out.topology = meshTopology(out.mesh);
  out.signedVolume = signedVolume(out.mesh);
  if (!out.watertight()) {
    out.notes.push_back("open mesh: " + std::to_string(out.topology.boundaryEdges) +
                        " boundary, " + std::to_string(out.topology.nonManifoldEdges) +
                        " non-manifold, " + std::to_string(out.topology.inconsistentEdges) +
                        " inconsistently oriented edges");
    return out;
  }
  // Zero volume, relative to the bounding box: a flat or collapsed closed surface.
  if (!(std::abs(out.signedVolume) > 1e-12 * box.prod()) || !(box.prod() > 0.0))
    throw fail("encloses zero volume");
  if (out.signedVolume < 0.0) {
    flipOrientation(out.mesh);
    out.signedVolume = -out.signedVolume;
    out.flipped = true;
    out.notes.push_back("triangles were inward (negative signed volume): flipped outward");
  }
  return out;
}

}  // namespace scatter::io
