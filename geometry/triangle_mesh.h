// Closed triangle meshes: the general body model of scatter (beyond the paper's sphere
// chains), and their exact mass properties.
#pragma once

#include <vector>

#include "geometry/types.h"

namespace scatter {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices, counter-clockwise seen from outside
};

// Volume, centroid and inertia tensor of the solid a closed, outward-oriented mesh bounds,
// with unit density, by the divergence theorem (D. Eberly, "Polyhedral Mass Properties
// (Revisited)", 2002): exact to round-off for any closed polyhedron. The integrals are taken
// about the centre of the mesh's bounding box, so meshes far from their own origin keep
// their digits. A mesh with inward triangles gives a negative volume (see signedVolume).
struct MeshMassProperties {
  double volume = 0.0;
  Vec3 centroid = Vec3::Zero();
  Mat3 inertiaAboutCentroid = Mat3::Zero();  // per unit density, mesh axes
};
MeshMassProperties meshMassProperties(const TriangleMesh& mesh);

double signedVolume(const TriangleMesh& mesh);

// Principal moments (ascending) and axes (columns, right-handed) of a symmetric tensor.
struct PrincipalAxes {
  Vec3 moments = Vec3::Zero();
  Mat3 axes = Mat3::Identity();
};
PrincipalAxes principalAxes(const Mat3& inertia);

}  // namespace scatter
