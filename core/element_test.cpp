#include "core/element_test.h"

#include "geometry/fcl_geometry.h"

namespace scatter {

std::optional<ElementContact> elementTest(const Shape& shapeA, const Placement& a,
                                          const BodyState& stateA, const Shape& shapeB,
                                          const Placement& b, const BodyState& stateB) {
  if (shapeA.model == ElementModel::kSphereChain && shapeB.model == ElementModel::kSphereChain)
    return chainContact({&shapeA.chain, a.elementOrigin, a.chainAxis},
                        {&shapeB.chain, b.elementOrigin, b.chainAxis});
  auto fclPose = [](const Shape& shape, const Placement& p, const BodyState& state) {
    if (shape.model == ElementModel::kMesh) return FclPose{state.positionInertial, p.rotation};
    return FclPose{p.elementOrigin, p.rotation * shape.chainFrameBody};
  };
  auto contact = fclContact(shapeA.fclGeometry(), fclPose(shapeA, a, stateA),
                            shapeB.fclGeometry(), fclPose(shapeB, b, stateB));
  if (contact) contact->pointFromB = contact->point - b.elementOrigin;
  return contact;
}

}  // namespace scatter
