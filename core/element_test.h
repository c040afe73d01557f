// Stage 3 of the decision hierarchy (model.md section 1): the real geometry of a pair that
// passed both prefilters. One place decides which element model answers which pair.
#pragma once

#include <optional>

#include "core/placement.h"
#include "geometry/chain_contact.h"
#include "geometry/fcl_geometry.h"

namespace scatter {

// Sphere pairs [8]-[11] for two chains; the canal minimisation for canals and canal-chain
// pairs; FCL for any pair with a mesh (the table in core/shape.h). The contact's
// pointFromB is relative to B's element origin (Placement::elementOrigin).
// Where FCL places a shape's FCL form: a mesh at the c.g. in body axes, a chain (or a canal's
// chain) at its own origin and frame.
FclPose fclPoseOf(const Shape& shape, const Placement& p, const BodyState& state);

std::optional<ElementContact> elementTest(const Shape& shapeA, const Placement& a,
                                          const BodyState& stateA, const Shape& shapeB,
                                          const Placement& b, const BodyState& stateB);

}  // namespace scatter
