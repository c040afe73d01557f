// From a mesh of revolution to the paper's model: find the symmetry axis from the principal
// moments and read the radius profile r(x) off the mesh, so revolution_profile.h can turn it
// into a sphere chain to a tolerance.
#pragma once

#include <optional>

#include "geometry/revolution_profile.h"
#include "geometry/triangle_mesh.h"

namespace scatter {

// The axis of the distinct principal moment when the other two agree to `relativeTolerance`
// of the largest (a body of revolution has two equal transverse moments). nullopt when no two
// agree, or when all three do (no axis is preferred: a sphere, a cube).
std::optional<Vec3> symmetryAxis(const PrincipalAxes& principal, double relativeTolerance = 1e-3);

// r(x) of a mesh about the line through `originBody` along `axisBody` (unit), at `stations`
// equally spaced x from the mesh's first to its last point: the largest distance from the
// axis of the mesh's cross-section at x (the polygon's circumradius for a tessellated body).
RevolutionProfile meshRadiusProfile(const TriangleMesh& meshBody, const Vec3& originBody,
                                    const Vec3& axisBody, int stations);

}  // namespace scatter
