// Bodies from closed triangle meshes (issue 3): body axes are the mesh's own axes moved to
// its centroid (docs/interface.md), mass properties exact by the divergence theorem, and the
// choice of element model: the mesh itself (FCL) or a sphere chain read off a mesh of
// revolution (the paper's model).
#pragma once

#include <memory>

#include "core/mass_properties.h"
#include "core/shape.h"
#include "geometry/revolution_profile.h"
#include "geometry/triangle_mesh.h"

namespace scatter {

struct MeshBody {
  std::shared_ptr<const Shape> shape;
  MeshMassProperties unitDensity;  // volume, centroid (mesh axes), inertia about it
  PrincipalAxes principal;         // of the unit-density inertia
  Vec3 centroidMesh = Vec3::Zero();
};

// `meshFileAxes` must be closed and outward (io::importMesh checks both).
MeshBody makeMeshBody(TriangleMesh meshFileAxes, BvhKind bvhKind = BvhKind::kObbRss);

struct MeshChainFit {
  std::shared_ptr<const Shape> shape;
  ChainFit fit;      // the chain in its own frame and its deviation from the profile
  Vec3 axisBody;     // the symmetry axis the chain runs along
  RevolutionProfile profile;  // r(x) read off the mesh, x from the c.g. along axisBody
};

// The sphere chain of a mesh of revolution to `tolerance` (m). Throws std::invalid_argument
// when the mesh has no symmetry axis (two principal moments equal to 1e-3 relative) or its
// cross-sections are not round (kMaxOutOfRound: four fins keep two equal moments), or when
// the tolerance cannot be met (chainFromProfileTolerance).
// `body` is the result of makeMeshBody for the same mesh.
MeshChainFit makeMeshChain(const MeshBody& body, double tolerance, int profileStations = 256);

struct MeshCanalFit {
  std::shared_ptr<const Shape> shape;  // ElementModel::kCanal
  double sideDeviation = 0.0;          // canalDeviation from the measured profile, m
  Vec3 axisBody;
  RevolutionProfile profile;
};

// The canal surface of a mesh of revolution (geometry/canal_surface.h) from the same
// measured profile as makeMeshChain, held to `tolerance` (m) against it. Throws
// std::invalid_argument as makeMeshChain does, or when the canal misses the tolerance.
MeshCanalFit makeMeshCanal(const MeshBody& body, double tolerance, int profileStations = 256);

}  // namespace scatter
