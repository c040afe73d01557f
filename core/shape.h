// The geometry of a body as the collision service sees it: the element model and the two
// bounding volumes of the hierarchy, all in body axes. Shapes are immutable and shared:
// identical bodies hold one std::shared_ptr<const Shape>, so a scene of thousands of copies
// of one mesh holds one mesh and one BVH.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>

#include "geometry/bounding_volumes.h"
#include "geometry/canal_surface.h"
#include "geometry/fcl_geometry.h"
#include "geometry/sphere_chain.h"
#include "geometry/triangle_mesh.h"

namespace scatter {

enum class ElementModel {
  kSphereChain,  // the paper's model: sphere pairs [8]-[11] against another chain
  kMesh,         // a closed triangle mesh: FCL's narrowphase
  kCanal,        // the chain's continuous limit, the canal surface (geometry/canal_surface.h)
};

// Which element test answers a pair (core/element_test.cpp):
//   chain-chain  sphere pairs [8]-[11] (chainContact)
//   canal-canal  the canal minimisation (canalContact)
//   canal-chain  each of the chain's spheres against the canal, averaged (canalChainContact)
//   any-mesh     FCL: a chain as FCL spheres, a canal as FCL spheres of its kCanalFclSpheres
//                chain (a mesh has facets anyway; the canal's smoothness would buy nothing)
inline constexpr int kCanalFclSpheres = 64;

class Shape {
 public:
  ElementModel model = ElementModel::kSphereChain;

  // kSphereChain: the chain's own frame (x along its axis) sits in body axes at
  // chainOriginBody, turned by chainFrameBody (columns: the chain's axes in body
  // coordinates), so a chain derived from a mesh keeps the mesh's body axes.
  // kCanal: the canal in the same frame (s along the frame's x), and in `chain` its
  // kCanalFclSpheres-sphere chain for the pairs FCL answers.
  SphereChain chain;
  CanalSurface canal;
  Mat3 chainFrameBody = Mat3::Identity();
  Vec3 chainOriginBody = Vec3::Zero();

  // kMesh: the mesh in body axes (origin at the c.g.).
  std::shared_ptr<const TriangleMesh> mesh;
  BvhKind bvhKind = BvhKind::kObbRss;

  BoundingSphere boundingSphere;
  BoundingCylinder boundingCylinder;
  // A single sphere centred on the c.g.: its bounding sphere is the body itself, so the
  // orientation test cannot add anything for a pair of them and is skipped.
  bool isCentredSphere = false;

  // The FCL form of the element model (the BVH of a mesh, or FCL spheres for a chain), built
  // on first use, once, thread-safely: a scene that never sends this shape to FCL never
  // builds it.
  const FclGeometry& fclGeometry() const;
  // Whether fclGeometry() has built the FCL form: read-only, for the tests that prove a
  // scene pays only for what it uses (a chain-only scene never builds one).
  bool fclGeometryBuilt() const { return fclBuilt_.load(std::memory_order_acquire); }

 private:
  mutable std::atomic<bool> fclBuilt_{false};
  mutable std::once_flag fclOnce_;
  mutable std::unique_ptr<FclGeometry> fcl_;
};

std::shared_ptr<const Shape> makeChainShape(SphereChain chain);

// A chain whose own frame is turned by `frameBody` (a rotation) and placed at `originBody`
// (for chains derived from meshes).
std::shared_ptr<const Shape> makeChainShape(SphereChain chain, const Mat3& frameBody,
                                            const Vec3& originBody);

// A canal in its own frame turned by `frameBody` and placed at `originBody`, as for chains;
// bounding sphere and cylinder from canalBoundingSphere/canalBoundingCylinder.
std::shared_ptr<const Shape> makeCanalShape(CanalSurface canal, const Mat3& frameBody = Mat3::Identity(),
                                            const Vec3& originBody = Vec3::Zero());

// A mesh already in body axes with its origin at the c.g.; the bounding cylinder runs along
// the principal axis (columns of principalAxesBody) that gives the least cylinder volume.
std::shared_ptr<const Shape> makeMeshShape(TriangleMesh meshBody, const Mat3& principalAxesBody,
                                           BvhKind bvhKind = BvhKind::kObbRss);
// The same sharing an existing mesh (another BVH kind of one imported file holds no copy).
std::shared_ptr<const Shape> makeMeshShape(std::shared_ptr<const TriangleMesh> meshBody,
                                           const Mat3& principalAxesBody,
                                           BvhKind bvhKind = BvhKind::kObbRss);

}  // namespace scatter
