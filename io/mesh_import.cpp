#include "io/mesh_import.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <system_error>

#include "io/scene.h"

namespace scatter::io {
namespace {

void collectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
                 ImportedMesh& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    // Offsets are taken per mesh instance: a mesh used by two nodes is placed twice.
    const int offset = static_cast<int>(out.mesh.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      out.mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) {
        ++out.droppedNonTriangles;
        continue;
      }
      out.mesh.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]),
                                      offset + static_cast<int>(face.mIndices[1]),
                                      offset + static_cast<int>(face.mIndices[2]));
    }
    ++out.sourceMeshes;
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collectNode(scene, *node.mChildren[c], transform, out);
}

}  // namespace

ImportedMesh importMesh(const std::filesystem::path& file, double scale, const std::string& key) {
  const std::string name = file.string();
  auto fail = [&](const std::string& problem) { return InputError(name, key, "", problem); };
  if (!std::isfinite(scale) || scale <= 0.0) throw fail("scale must be positive and finite");
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw fail("mesh file not found");
  if (std::filesystem::is_directory(file, ec)) throw fail("is a directory, not a mesh file");

  Assimp::Importer importer;
  // ValidateDataStructure runs before the other steps and turns a loader's inconsistent output
  // into an error: without it a 300-byte OFF file whose header claims more vertices than it
  // has (assimp's invalid/OutOfMemory.off) leaves faces with no indices, and Triangulate's
  // ai_assert aborts the process.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      name, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType);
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
  collectNode(*scene, *scene->mRootNode, aiMatrix4x4(), out);

  for (Vec3& v : out.mesh.vertices) {
    if (!v.allFinite()) throw fail("has a non-finite vertex coordinate");
    v *= scale;
  }
  if (out.mesh.triangles.empty()) throw fail("has no triangles");
  out.joinedVertices = joinIdenticalVertices(out.mesh);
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
  Vec3 lo = out.mesh.vertices.front(), hi = lo;
  for (const Vec3& v : out.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Vec3 box = hi - lo;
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
