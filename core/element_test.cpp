#include "core/element_test.h"

#include "geometry/canal_surface.h"

namespace scatter {

FclPose fclPoseOf(const Shape& shape, const Placement& p, const BodyState& state) {
  if (shape.model == ElementModel::kMesh) return FclPose{state.positionInertial, p.rotation};
  return FclPose{p.elementOrigin, p.rotation * shape.chainFrameBody};
}

std::optional<ElementContact> elementTest(const Shape& shapeA, const Placement& a,
                                          const BodyState& stateA, const Shape& shapeB,
                                          const Placement& b, const BodyState& stateB) {
  const ElementModel ma = shapeA.model, mb = shapeB.model;
  if (ma == ElementModel::kSphereChain && mb == ElementModel::kSphereChain)
    return chainContact({&shapeA.chain, a.elementOrigin, a.chainAxis},
                        {&shapeB.chain, b.elementOrigin, b.chainAxis});
  // Canals (core/shape.h has the table): pointFromB is relative to B's element origin in
  // each, as the service expects.
  if (ma == ElementModel::kCanal && mb == ElementModel::kCanal)
    return canalContact({&shapeA.canal, a.elementOrigin, a.chainAxis},
                        {&shapeB.canal, b.elementOrigin, b.chainAxis});
  if (ma == ElementModel::kCanal && mb == ElementModel::kSphereChain)
    return canalChainContact({&shapeA.canal, a.elementOrigin, a.chainAxis},
                             {&shapeB.chain, b.elementOrigin, b.chainAxis}, true);
  if (ma == ElementModel::kSphereChain && mb == ElementModel::kCanal)
    return canalChainContact({&shapeB.canal, b.elementOrigin, b.chainAxis},
                             {&shapeA.chain, a.elementOrigin, a.chainAxis}, false);
  auto contact = fclContact(shapeA.fclGeometry(), fclPoseOf(shapeA, a, stateA),
                            shapeB.fclGeometry(), fclPoseOf(shapeB, b, stateB));
  if (contact) contact->pointFromB = contact->point - b.elementOrigin;
  return contact;
}

}  // namespace scatter
