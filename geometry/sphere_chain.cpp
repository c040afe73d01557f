#include "geometry/sphere_chain.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace scatter {

SphereChain makeSphereChain(std::vector<ChainSphere> spheres) {
  if (spheres.empty()) throw std::invalid_argument("sphere chain has no spheres");
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const ChainSphere& s = spheres[i];
    if (!std::isfinite(s.x))
      throw std::invalid_argument("sphere " + std::to_string(i) + ": centre x is not finite");
    if (!std::isfinite(s.radius) || s.radius <= 0.0)
      throw std::invalid_argument("sphere " + std::to_string(i) +
                                  ": radius must be positive and finite");
  }
  // Stable sort: equal centres keep the user's order, so the chain is a pure function of input.
  std::stable_sort(spheres.begin(), spheres.end(),
                   [](const ChainSphere& a, const ChainSphere& b) { return a.x < b.x; });
  SphereChain chain;
  chain.x.reserve(spheres.size());
  chain.radius.reserve(spheres.size());
  for (const ChainSphere& s : spheres) {
    chain.x.push_back(s.x);
    chain.radius.push_back(s.radius);
    chain.maxRadius = std::max(chain.maxRadius, s.radius);
  }
  return chain;
}

SphereChain makeSingleSphere(double radius) { return makeSphereChain({{0.0, radius}}); }

double bumpDepth(double radius, double spacing) {
  const double half = 0.5 * spacing;
  if (half >= radius) return radius;  // spheres no longer overlap: the envelope reaches the axis
  // rho - sqrt(rho^2 - d^2/4), written without cancellation: (d^2/4) / (rho + sqrt(...)).
  return half * half / (radius + std::sqrt((radius - half) * (radius + half)));
}

double envelopeRadius(const SphereChain& chain, double x) {
  double r2 = 0.0;
  for (int k = 0; k < chain.size(); ++k) {
    const double dx = x - chain.x[k];
    r2 = std::max(r2, chain.radius[k] * chain.radius[k] - dx * dx);
  }
  return std::sqrt(r2);
}

}  // namespace scatter
