// Bounding volumes of a triangle mesh for the prefilters (model.md section 1): the minimal
// enclosing sphere of its vertices, and the tightest enclosing cylinder along a given axis.
// Body axes; both inflated by tolerance::kBoundingInflation like the chains' volumes.
#pragma once

#include "geometry/bounding_volumes.h"
#include "geometry/triangle_mesh.h"

namespace scatter {

BoundingSphere meshBoundingSphere(const TriangleMesh& mesh);

// Along `axisBody` (unit): the axial extent of the vertices, and the smallest circle holding
// their projection on the plane normal to the axis.
BoundingCylinder meshBoundingCylinder(const TriangleMesh& mesh, const Vec3& axisBody);

// The principal axis whose cylinder has the least volume: the symmetry axis for a body of
// revolution, the long axis for an elongated one.
BoundingCylinder tightestPrincipalCylinder(const TriangleMesh& mesh, const Mat3& principalAxes);

}  // namespace scatter
