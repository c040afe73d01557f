#include "core/mesh_body.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/mesh_profile.h"

namespace scatter {

MeshBody makeMeshBody(TriangleMesh mesh, BvhKind bvhKind) {
  MeshBody body;
  body.unitDensity = meshMassProperties(mesh);
  const MeshMassProperties& unit = body.unitDensity;
  // The integrals grow as size^3 (volume) to size^5 (inertia): far enough from metres they
  // overflow, or underflow to nothing, in double precision. Said here, never passed on as a
  // NaN or a zero moment.
  if (!std::isfinite(unit.volume) || !unit.centroid.allFinite() ||
      !unit.inertiaAboutCentroid.allFinite())
    throw std::invalid_argument(
        "mesh is too large for its mass properties in double precision (they grow as size^5, "
        "and overflow here): scale it nearer to metres");
  if (!(unit.volume > 0.0))
    throw std::invalid_argument("mesh encloses no positive volume (open or inward?)");
  body.centroidMesh = unit.centroid;
  for (Vec3& v : mesh.vertices) v -= body.centroidMesh;
  body.principal = principalAxes(unit.inertiaAboutCentroid);
  if (!(body.principal.moments.minCoeff() >= std::numeric_limits<double>::min()))
    throw std::invalid_argument(
        "mesh is too small for its mass properties in double precision (its moments of inertia "
        "grow as size^5, and underflow here): scale it nearer to metres");
  body.shape = makeMeshShape(std::move(mesh), body.principal.axes, bvhKind);
  return body;
}

namespace {

struct MeasuredProfile {
  Vec3 axisBody;
  RevolutionProfile profile;
};

// The symmetry axis and r(x) of a mesh of revolution, or std::invalid_argument saying why
// it has none.
MeasuredProfile measureProfile(const MeshBody& body, int profileStations) {
  const auto axis = symmetryAxis(body.principal);
  if (!axis)
    throw std::invalid_argument("mesh is not a body of revolution (no two principal moments agree "
                                "to 1e-3), so it has no sphere-chain model");
  MeasuredProfile out;
  out.axisBody = *axis;
  const MeshRadiusProfile measured =
      meshRadiusProfile(*body.shape->mesh, Vec3::Zero(), out.axisBody, profileStations);
  if (measured.outOfRound > kMaxOutOfRound) {
    char figure[32];
    std::snprintf(figure, sizeof figure, "%.1f%%", 100.0 * measured.outOfRound);
    throw std::invalid_argument(std::string("mesh is not a body of revolution: its cross-sections are ") +
                                figure + " out of round (fins or flats), so it has no sphere-chain model");
  }
  out.profile = measured.profile;
  return out;
}

}  // namespace

MeshChainFit makeMeshChain(const MeshBody& body, double tolerance, int profileStations) {
  const MeasuredProfile measured = measureProfile(body, profileStations);
  MeshChainFit out;
  out.axisBody = measured.axisBody;
  out.profile = measured.profile;
  out.fit = chainFromProfileTolerance(out.profile, tolerance);
  const Mat3 frame = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), out.axisBody).toRotationMatrix();
  out.shape = makeChainShape(out.fit.chain, frame, Vec3::Zero());
  return out;
}

MeshCanalFit makeMeshCanal(const MeshBody& body, double tolerance, int profileStations) {
  const MeasuredProfile measured = measureProfile(body, profileStations);
  MeshCanalFit out;
  out.axisBody = measured.axisBody;
  out.profile = measured.profile;
  CanalSurface canal = canalFromProfile(out.profile, tolerance);
  out.sideDeviation = canal.sideDeviation;
  const Mat3 frame = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), out.axisBody).toRotationMatrix();
  out.shape = makeCanalShape(std::move(canal), frame, Vec3::Zero());
  return out;
}

}  // namespace scatter
