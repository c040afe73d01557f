// Sphere chains: the paper's body-of-revolution model (model.md section 2, Fig. 2).
// Spheres are centred on the body x axis (the axis of symmetry) at x from the body origin.
#pragma once

#include <string>
#include <vector>

namespace scatter {

struct ChainSphere {
  double x = 0.0;       // centre on the body x axis, m
  double radius = 0.0;  // m
};

// Structure of arrays, sorted by x, so the element test can window on the axial coordinate
// and the compiler can vectorise its inner loop.
struct SphereChain {
  std::vector<double> x;
  std::vector<double> radius;
  double maxRadius = 0.0;

  int size() const { return static_cast<int>(x.size()); }
};

// Builds a chain from spheres in any order; throws std::invalid_argument naming the sphere
// for a non-finite centre or a radius that is not positive and finite.
SphereChain makeSphereChain(std::vector<ChainSphere> spheres);

SphereChain makeSingleSphere(double radius);

// Bump depth of model.md section 2: how far the envelope of equal spheres of radius rho at
// spacing d dips below the cylinder of radius rho (exact form, not the d^2/(8 rho) limit).
double bumpDepth(double radius, double spacing);

// Radius of the union of the chain's spheres at axial coordinate x (0 outside it).
double envelopeRadius(const SphereChain& chain, double x);

}  // namespace scatter
