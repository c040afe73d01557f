// `scatter import MESH [--scale s] [--density rho] [--chain-tolerance t [--chain-out FILE]]`
// (docs/interface.md): the mesh described as a body, one JSON object on standard output.
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>

#include "apps/scatter/commands.h"
#include "core/mesh_body.h"
#include "geometry/mesh_bounds.h"
#include "geometry/mesh_profile.h"
#include "io/json_output.h"
#include "io/mesh_import.h"
#include "io/number_format.h"
#include "io/output_writers.h"
#include "io/scene.h"

namespace scatter::app {
namespace {

io::OrderedJson matrixJson(const Mat3& m) {
  io::OrderedJson rows = io::OrderedJson::array();
  for (int i = 0; i < 3; ++i) rows.push_back(io::vectorJson(m.row(i).transpose()));
  return rows;
}

// The chain of a mesh of revolution as a scene geometry object ("type": "sphere_chain"),
// with the frame it runs in.
io::OrderedJson chainJson(const MeshChainFit& fit) {
  io::OrderedJson spheres = io::OrderedJson::array();
  for (int k = 0; k < fit.fit.chain.size(); ++k)
    spheres.push_back(io::OrderedJson::array({fit.fit.chain.x[k], fit.fit.chain.radius[k]}));
  io::OrderedJson out;
  out["type"] = "sphere_chain";
  out["spheres"] = std::move(spheres);
  out["axis"] = io::vectorJson(fit.axisBody);
  out["sphere_count"] = fit.fit.chain.size();
  out["side_deviation"] = fit.fit.sideDeviation;
  out["max_deviation"] = fit.fit.maxDeviation;
  return out;
}

}  // namespace

int importMesh(const ImportOptions& options) {
  if (!(std::isfinite(options.density) && options.density > 0.0)) {
    reportError("--density must be positive and finite");
    return kExitBadInput;
  }
  if (options.chainTolerance && !(std::isfinite(*options.chainTolerance) && *options.chainTolerance > 0.0)) {
    reportError("--chain-tolerance must be positive and finite");
    return kExitBadInput;
  }
  if (!options.chainOut.empty() && !options.chainTolerance) {
    reportError("--chain-out needs --chain-tolerance");
    return kExitBadInput;
  }
  io::ImportedMesh imported = io::importMesh(options.mesh, options.scale, "");
  io::OrderedJson out;
  out["file"] = options.mesh;
  out["scale"] = options.scale;
  out["triangles"] = imported.mesh.triangles.size();
  out["vertices"] = imported.mesh.vertices.size();
  out["watertight"] = imported.watertight();
  const double density = options.density;

  std::optional<MeshBody> body;
  if (imported.watertight()) {
    try {
      body = makeMeshBody(imported.mesh);
    } catch (const std::invalid_argument& e) {
      reportError(options.mesh + ": " + e.what());
      return kExitBadInput;
    }
    const MeshMassProperties& unit = body->unitDensity;
    // The density times the unit-density moments: finite and positive, or the pair of them is
    // beyond double precision (a null in the answer would look like an open mesh's).
    const double massAtDensity = density * unit.volume;
    const Vec3 momentsAtDensity = density * body->principal.moments;
    if (!std::isfinite(massAtDensity) || !momentsAtDensity.allFinite() ||
        !(momentsAtDensity.minCoeff() >= std::numeric_limits<double>::min())) {
      reportError(options.mesh + ": --density " + io::formatDouble(density) +
                  ": mass or moments of inertia beyond double precision at this size and density");
      return kExitBadInput;
    }
    out["volume"] = unit.volume;
    out["centroid"] = io::vectorJson(unit.centroid);
    out["density"] = density;
    out["mass"] = density * unit.volume;
    out["inertia"] = matrixJson(density * unit.inertiaAboutCentroid);
    out["principal_moments"] = io::vectorJson(density * body->principal.moments);
    out["principal_axes"] = matrixJson(body->principal.axes.transpose());  // rows: axes
    // The volumes are the body's (centroid frame); reported in mesh axes, like the centroid.
    const BoundingSphere& sphere = body->shape->boundingSphere;
    const BoundingCylinder& cylinder = body->shape->boundingCylinder;
    out["bounding_sphere"] = {{"center", io::vectorJson(sphere.centerBody + unit.centroid)},
                              {"radius", sphere.radius}};
    out["bounding_cylinder"] = {{"center", io::vectorJson(cylinder.centerBody + unit.centroid)},
                                {"axis", io::vectorJson(cylinder.axisBody)},
                                {"length", cylinder.length},
                                {"radius", cylinder.radius}};
    const auto axis = symmetryAxis(body->principal);
    out["symmetry_axis"] = axis ? io::OrderedJson(io::vectorJson(*axis)) : io::OrderedJson(nullptr);
  } else {
    // No volume without a closed surface: mass properties must come from the user.
    for (const char* key : {"volume", "centroid", "mass", "inertia", "principal_moments"})
      out[key] = nullptr;
    const BoundingSphere sphere = meshBoundingSphere(imported.mesh);
    const BoundingCylinder cylinder = tightestPrincipalCylinder(imported.mesh, Mat3::Identity());
    out["bounding_sphere"] = {{"center", io::vectorJson(sphere.centerBody)}, {"radius", sphere.radius}};
    out["bounding_cylinder"] = {{"center", io::vectorJson(cylinder.centerBody)},
                                {"axis", io::vectorJson(cylinder.axisBody)},
                                {"length", cylinder.length},
                                {"radius", cylinder.radius}};
  }
  out["flipped"] = imported.flipped;
  out["dropped_degenerate_triangles"] = imported.droppedDegenerateTriangles;
  out["boundary_edges"] = imported.topology.boundaryEdges;
  out["non_manifold_edges"] = imported.topology.nonManifoldEdges;
  out["notes"] = imported.notes;

  if (options.chainTolerance) {
    if (!body) {
      reportError(options.mesh + ": --chain-tolerance: the mesh is open, so it has no sphere chain");
      return kExitBadInput;
    }
    MeshChainFit fit;
    try {
      fit = makeMeshChain(*body, *options.chainTolerance);
    } catch (const std::invalid_argument& e) {
      reportError(options.mesh + ": --chain-tolerance: " + e.what());
      return kExitBadInput;
    }
    out["chain"] = chainJson(fit);
    if (!options.chainOut.empty()) io::writeFileAtomically(options.chainOut, io::prettyJson(chainJson(fit)));
  }
  std::cout << io::prettyJson(out);
  std::cout.flush();
  if (!std::cout) {
    reportError("import: cannot write to standard output");
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace scatter::app
