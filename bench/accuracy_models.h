// The models the geometry-comparison suite measures against the reference
// (bench/accuracy_reference.h), each behind one contact query on a ContactCase: sphere chains
// by count and by tolerance, FCL meshes lofted at any tessellation from the generator's own
// code, FCL primitives standing in for the whole body, and the canal surface.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "bench/accuracy_mesh.h"
#include "bench/accuracy_reference.h"
#include "geometry/chain_contact.h"
#include "geometry/triangle_mesh.h"

namespace scatter::accuracy {

enum class ModelKind { kChain, kChainTolerance, kMesh, kPrimitive, kCanal };
const char* kindName(ModelKind kind);

struct Model {
  std::string name;    // e.g. "chain N=16", "mesh 16x16"
  ModelKind kind = ModelKind::kChain;
  double parameter = 0.0;  // N, tessellation n, or tolerance (m)
  // Largest distance between the model's surface and the true one, m: the side deviation
  // for chains (ChainFit::sideDeviation: the flat base's rim, out of reach of spheres on the
  // axis, left out), the Hausdorff deviation for canals, a bound from the chord sagittas for
  // meshes; -1 where not computed.
  double deviation = 0.0;
  int elements = 0;  // spheres, triangles, canal segments (1 for a primitive)
  std::function<std::optional<ElementContact>(const ContactCase&)> contact;
};

struct ModelOptions {
  std::vector<int> chainCounts = {4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256};
  std::vector<double> chainTolerances = {1e-3, 3e-4, 1e-4, 3e-5, 1e-5};
  std::vector<int> meshTessellations = {8, 12, 16, 24, 32, 48, 64, 96, 128};
  std::vector<int> meshFirstContact = {16, 32, 64};
  bool primitives = true;
  bool canal = true;
};

// Every model of the submunition the options name. Chains and canals are fitted to
// profileOf(body); meshes come from submunitionMesh.
std::vector<Model> submunitionModels(const RevolutionBody& body, const ModelOptions& options);

}  // namespace scatter::accuracy
