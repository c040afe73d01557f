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
struct MeshRadiusProfile {
  RevolutionProfile profile;
  // Largest spread (max - min) of the cross-section's edge crossings' distances from the axis
  // at the interior stations, relative to the largest radius: 1 - cos(pi / n) for a regular
  // n-gon tessellation (2% at n = 16), far more for fins or flats.
  double outOfRound = 0.0;
};
MeshRadiusProfile meshRadiusProfile(const TriangleMesh& meshBody, const Vec3& originBody,
                                    const Vec3& axisBody, int stations);

// Above this outOfRound a mesh is not taken as a body of revolution (a 10-gon is 4.9%).
inline constexpr double kMaxOutOfRound = 0.05;

}  // namespace scatter
