// The geometry of a body as the collision service sees it: the element model (a sphere chain)
// and the two bounding volumes of the hierarchy, all in body axes. Shapes are immutable and
// shared: identical bodies hold one std::shared_ptr<const Shape>.
#pragma once

#include <memory>

#include "geometry/bounding_volumes.h"
#include "geometry/sphere_chain.h"

namespace scatter {

struct Shape {
  SphereChain chain;
  BoundingSphere boundingSphere;
  BoundingCylinder boundingCylinder;
  // A single sphere centred on the c.g.: its bounding sphere is the body itself, so the
  // orientation test cannot add anything for a pair of them and is skipped.
  bool isCentredSphere = false;
};

std::shared_ptr<const Shape> makeChainShape(SphereChain chain);

}  // namespace scatter
