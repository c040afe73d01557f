#include "core/shape.h"

#include "geometry/mesh_bounds.h"

namespace scatter {

const FclGeometry& Shape::fclGeometry() const {
  std::call_once(fclOnce_, [this] {
    if (model == ElementModel::kMesh) {
      fcl_ = std::make_unique<FclGeometry>(FclGeometry::fromMesh(*mesh, bvhKind));
    } else {
      // In the chain's own frame; the caller composes chainFrameBody into the pose.
      fcl_ = std::make_unique<FclGeometry>(FclGeometry::fromChain(chain));
    }
    fclBuilt_.store(true, std::memory_order_release);
  });
  return *fcl_;
}

std::shared_ptr<const Shape> makeChainShape(SphereChain chain) {
  return makeChainShape(std::move(chain), Mat3::Identity(), Vec3::Zero());
}

std::shared_ptr<const Shape> makeChainShape(SphereChain chain, const Mat3& frameBody,
                                            const Vec3& originBody) {
  auto shape = std::make_shared<Shape>();
  shape->model = ElementModel::kSphereChain;
  shape->chainFrameBody = frameBody;
  shape->chainOriginBody = originBody;
  // The chain's own volumes are along its x from its origin: move them to the body's axes.
  const Mat3& chainToBody = frameBody;
  shape->boundingSphere = boundingSphere(chain);
  shape->boundingSphere.centerBody = originBody + chainToBody * shape->boundingSphere.centerBody;
  shape->boundingCylinder = boundingCylinder(chain);
  shape->boundingCylinder.centerBody =
      originBody + chainToBody * shape->boundingCylinder.centerBody;
  shape->boundingCylinder.axisBody = frameBody.col(0);
  shape->isCentredSphere =
      chain.size() == 1 && chain.x[0] == 0.0 && originBody == Vec3::Zero();
  shape->chain = std::move(chain);
  return shape;
}

std::shared_ptr<const Shape> makeCanalShape(CanalSurface canal, const Mat3& frameBody,
                                            const Vec3& originBody) {
  auto shape = std::make_shared<Shape>();
  shape->model = ElementModel::kCanal;
  shape->chainFrameBody = frameBody;
  shape->chainOriginBody = originBody;
  shape->boundingSphere = canalBoundingSphere(canal);
  shape->boundingSphere.centerBody = originBody + frameBody * shape->boundingSphere.centerBody;
  shape->boundingCylinder = canalBoundingCylinder(canal);
  shape->boundingCylinder.centerBody = originBody + frameBody * shape->boundingCylinder.centerBody;
  shape->boundingCylinder.axisBody = frameBody.col(0);
  shape->chain = canalChain(canal, kCanalFclSpheres);
  shape->canal = std::move(canal);
  return shape;
}

std::shared_ptr<const Shape> makeMeshShape(TriangleMesh meshBody, const Mat3& principalAxesBody,
                                           BvhKind bvhKind) {
  return makeMeshShape(std::make_shared<const TriangleMesh>(std::move(meshBody)),
                       principalAxesBody, bvhKind);
}

std::shared_ptr<const Shape> makeMeshShape(std::shared_ptr<const TriangleMesh> meshBody,
                                           const Mat3& principalAxesBody, BvhKind bvhKind) {
  auto shape = std::make_shared<Shape>();
  shape->model = ElementModel::kMesh;
  shape->boundingSphere = meshBoundingSphere(*meshBody);
  shape->boundingCylinder = tightestPrincipalCylinder(*meshBody, principalAxesBody);
  shape->bvhKind = bvhKind;
  shape->mesh = std::move(meshBody);
  return shape;
}

}  // namespace scatter
