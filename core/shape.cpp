#include "core/shape.h"

namespace scatter {

std::shared_ptr<const Shape> makeChainShape(SphereChain chain) {
  auto shape = std::make_shared<Shape>();
  shape->boundingSphere = boundingSphere(chain);
  shape->boundingCylinder = boundingCylinder(chain);
  shape->isCentredSphere = chain.size() == 1 && chain.x[0] == 0.0;
  shape->chain = std::move(chain);
  return shape;
}

}  // namespace scatter
