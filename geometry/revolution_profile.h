// Piecewise-linear radius profiles r(x) of bodies of revolution, turned into sphere chains
// (model.md section 2) with N spheres or to a surface-deviation tolerance.
#pragma once

#include <vector>

#include "geometry/sphere_chain.h"

namespace scatter {

struct ProfilePoint {
  double x = 0.0;  // along the body x axis, m
  double r = 0.0;  // radius, m (>= 0)
};

// Points in increasing x (equal x allowed for a step); the body is closed at both ends by
// the segments from the first and last points down to the axis.
struct RevolutionProfile {
  std::vector<ProfilePoint> points;
};

// Throws std::invalid_argument with the index of the offending point: fewer than two points,
// non-finite values, negative radius, decreasing x, zero length, or no positive radius.
void validateProfile(const RevolutionProfile& profile);

double profileRadius(const RevolutionProfile& profile, double x);

struct ChainFit {
  SphereChain chain;
  // Distance between the true surface (the profile, its end closures included) and the
  // surface of the union of spheres, m, both ways (Hausdorff): the largest distance from a
  // point of either surface to the other. Both ways are needed even though the spheres are
  // inscribed: from the true surface the nearest sphere is sqrt(rho^2 + d^2/4) - rho away,
  // but the union's creases lie the bump depth rho - sqrt(rho^2 - d^2/4) (model.md section 2)
  // inside it, which is deeper.
  double maxDeviation = 0.0;
  // The same along the side only: samples within an end radius r_e of a flat end (x < x0 + r0,
  // x > x1 - r1) are left out. Spheres centred on the axis cannot reach the rim of a flat end:
  // whatever N, it stays about (sqrt(2) - 1) r_e from the chain, an end effect of the paper's
  // model that maxDeviation reports and no sphere count removes. Equal to maxDeviation for
  // pointed or rounded ends. This is what a tolerance is held to.
  double sideDeviation = 0.0;
};

// N spheres centred at the midpoints of N equal axial cells, each the largest sphere about
// its centre that fits inside the closed profile.
ChainFit chainFromProfile(const RevolutionProfile& profile, int sphereCount);

// The fewest equally spaced spheres (as above) whose side deviation is at most `tolerance`.
// Throws std::invalid_argument if the tolerance is not positive or needs more than
// kMaxChainSpheres spheres.
ChainFit chainFromProfileTolerance(const RevolutionProfile& profile, double tolerance);

inline constexpr int kMaxChainSpheres = 100000;

// Deviation of any chain from the profile, as defined for ChainFit::maxDeviation.
double chainDeviation(const RevolutionProfile& profile, const SphereChain& chain);
// ChainFit::sideDeviation of any chain.
double chainSideDeviation(const RevolutionProfile& profile, const SphereChain& chain);

// Solid of revolution of the profile with unit density: volume, centroid x, and the moments
// of inertia about the centroid (axial Ixx, transverse Iyy = Izz). Exact for the
// piecewise-linear profile (Gauss-Legendre of sufficient order on each segment).
struct RevolutionMassProperties {
  double volume = 0.0;
  double centroidX = 0.0;
  double axialInertia = 0.0;
  double transverseInertia = 0.0;
};
RevolutionMassProperties revolutionMassProperties(const RevolutionProfile& profile);

// Same for the union of a chain's spheres (its envelope), by composite quadrature between the
// envelope's breakpoints; relative error below 1e-12.
RevolutionMassProperties chainMassProperties(const SphereChain& chain);

}  // namespace scatter
