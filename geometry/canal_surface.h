// The continuous limit of the paper's sphere distribution (model.md section 2, issue 4): the
// canal surface, the envelope of a continuous family of spheres centred on the body x axis,
// centre s in [s0, s1], radius rho(s). A chain of N inscribed spheres is N samples of it, and
// its surface converges to this one as N grows (bump depth d^2/(8 rho) -> 0).
//
// rho(s) is the radius of the largest on-axis sphere inside the body at s: the distance from
// (s, 0) to the profile curve. For a profile made of segments and circular arcs that distance
// is, piece by piece, one of
//   linear          rho = alpha + beta s                  (nearest point inside a segment)
//   vertex          rho = sqrt((s - a)^2 + b^2)            (nearest point a corner (a, b))
//   arc             rho = +-(R - sqrt((s - a)^2 + b^2))    (nearest point inside an arc centred (a, b))
// all of the form alpha + beta s + gamma sqrt((s - a)^2 + b^2): smooth inside a piece, rho
// continuous everywhere, rho' with a jump only where the nearest feature changes. The
// envelope itself has a continuous normal there (a convex corner of the profile is rounded by
// the arc of the one sphere that touches both sides), so the contact normal never jumps.
//
// Smooth bodies: a profile's points that lie on one circular arc to 1e-4 of the body radius
// (a tangent ogive, a rounded nose, sampled) are taken as samples of that arc, so the canal
// carries the arc's exact, smooth rho and normal instead of the polyline's facets.
//
// Flat ends: a sphere centred on the axis cannot reach the rim of a flat end; the spheres
// end in the one of radius r_e at s = x0 + r_e, (sqrt(2) - 1) r_e from the rim, and would
// meet the end face only at its centre, with a normal tilted asin(y / r_e) at y off the axis.
// So each flat end keeps its true surface as strips (CanalStrip): the face (a disc) and the
// side band from the rim along the adjacent profile segment for two end radii. A contact
// against an end face, its rim edge or the side by it is exact (a strip against the other
// body's sphere family, a 1-D minimisation). Still a limit: two strips face to face (base to
// base) meet through one strip and the other end's spheres (strip-strip is not modelled), and
// an arc or a step next to a flat end gets no band. canalDeviation leaves the end zone out,
// as chainSideDeviation does (revolution_profile.h); a chain has the same gap and no strips.
//
// Limits, stated (not removed by any resolution, as for chains):
// - convex corners of the profile (shoulders, a boattail's start) are rounded by the sphere
//   that touches both sides: the canal is up to rho (1/cos(theta/2) - 1) inside such a corner
//   (theta the turn of the profile there), and canalDeviation reports it.
#pragma once

#include <optional>
#include <vector>

#include "geometry/bounding_volumes.h"
#include "geometry/chain_contact.h"
#include "geometry/revolution_profile.h"
#include "geometry/types.h"

namespace scatter {

// A segment of the true profile in the (x, r) meridian half-plane, (xa, ra) to (xb, rb), with
// its outward unit normal (nx, nr), kept exactly as a surface of revolution: the faces of
// flat ends and the side bands next to them, where no on-axis sphere reaches.
struct CanalStrip {
  double xa = 0.0, ra = 0.0, xb = 0.0, rb = 0.0;
  double nx = 0.0, nr = 0.0;
  // Faces only: the outward normal of the side line through the rim (xb, rb), 0 if unknown.
  // Behind the face counts as inside only behind that line too: a centre beyond the side
  // near the face's plane is outside the body, and its nearest surface point is not on the
  // face.
  double sideNx = 0.0, sideNr = 0.0;
};

// rho(s) = alpha + beta s + gamma sqrt((s - a)^2 + b2) on one piece (b2 > 0 where gamma != 0,
// so the square root never vanishes: a vertex on the axis gives a linear piece instead).
struct CanalPiece {
  double alpha = 0.0;
  double beta = 0.0;
  double gamma = 0.0;
  double a = 0.0;
  double b2 = 0.0;
};

// Body x axis, s from the body origin. Piece k holds on [knots[k], knots[k+1]]; knots are
// nondecreasing, knots.front() = s0, knots.back() = s1 (s0 == s1 is a single sphere).
struct CanalSurface {
  std::vector<double> knots;
  std::vector<CanalPiece> pieces;
  double maxRadius = 0.0;  // an upper bound of rho, tight to 1e-6 of the length
  // rho is concave (every piece and every knot): true for every convex body (the distance to
  // the boundary of a convex region is concave), and then the contact minimisation is convex
  // and its one local minimum is the global one.
  bool concaveRadius = true;
  // canalDeviation from the profile it was built from (canalFromProfile), m; 0 otherwise.
  double sideDeviation = 0.0;
  // Flat ends (the profile's r0 > 0 at s0, r1 > 0 at s1): discs of these radii in the planes
  // s = s0 and s = s1, outward normals -x and +x, kept as features of their own (0: none).
  double flatStartRadius = 0.0;
  double flatEndRadius = 0.0;
  // Per flat end: its face (the disc) and the side band from its rim along the adjacent
  // profile segment for two end radii (none where that segment is an arc or a step).
  std::vector<CanalStrip> strips;

  double s0() const { return knots.front(); }
  double s1() const { return knots.back(); }
  int pieceCount() const { return static_cast<int>(pieces.size()); }
};

struct CanalRadius {
  double rho = 0.0, slope = 0.0, curvature = 0.0;  // rho, rho', rho''
};
// rho and its derivatives at s in [s0, s1] (clamped to the piece that holds s; at a knot the
// piece on the right, except at s1).
CanalRadius canalRadius(const CanalSurface& canal, double s);

// The canal of a validated profile (validateProfile). `tolerance` (m) is the side deviation
// the canal must meet (canalDeviation); throws std::invalid_argument naming the deviation when
// the profile's corners make it impossible (no on-axis sphere family, canal or chain, can
// then meet it), or when the tolerance is not positive.
CanalSurface canalFromProfile(const RevolutionProfile& profile, double tolerance);

// The canal of one sphere of radius `radius` centred at s = x.
CanalSurface canalSphere(double x, double radius);

// The largest distance between the canal surface and the profile's surface (both ways,
// sampled; m), leaving out the end zones of flat ends (x < x0 + r0, x > x1 - r1) as
// chainSideDeviation does. This is what canalFromProfile's tolerance is held to.
double canalDeviation(const RevolutionProfile& profile, const CanalSurface& canal);

// A chain of equally spaced inscribed spheres of the canal (as chainFromProfile places
// them), for the pairs that the canal answers through a chain (canal vs mesh, by FCL).
SphereChain canalChain(const CanalSurface& canal, int sphereCount);

// Bounding volumes of the canal in its own frame (x along the axis), as bounding_volumes.h
// gives for chains: conservative (sampled maxima plus the Lipschitz bound of the sampling
// gap, |rho'| <= 1), then inflated by kBoundingInflation.
BoundingSphere canalBoundingSphere(const CanalSurface& canal);
BoundingCylinder canalBoundingCylinder(const CanalSurface& canal);

struct CanalPlacement {
  const CanalSurface* canal = nullptr;
  Vec3 origin = Vec3::Zero();  // body origin (the canal's s = 0), inertial
  Vec3 axis = Vec3::UnitX();   // body x axis, inertial, unit
};

// The element test for two canals. With c_A(s) = o_A + s a_A, c_B(t) = o_B + t a_B,
//   f(s, t) = |c_A(s) - c_B(t)| - rho_A(s) - rho_B(t)
// is the gap between the two spheres of the families at s and t; its minimum over the box
// [s0, s1] x [t0, t1] is the (negative) deepest overlap, zero where the surfaces touch. The
// contact exists when min f <= 0 (touching counts). Then, at the minimiser, the normal is
// n = (c_A - c_B)/|c_A - c_B| (B's outward normal, B towards A [11]: exact for the canal
// surfaces, as both envelopes touch their spheres there with normal n), the contact point the
// middle of the overlap on the line of centres [10], depth = -min f, touchingPairs 1.
// Degenerate cases, each a named fallback (never a NaN):
// - centres coincide at the minimum (axes that cross inside both bodies, deep overlap): the
//   normal is a_A x a_B oriented from B's origin towards A's, or, for parallel axes,
//   chainFallbackNormal;
// - exactly parallel axes with a flat valley of minimisers (cylinders side by side): the
//   middle of the valley, as the paper's averaging of sphere pairs would give.
// Flat ends: each strip of either body against the other's sphere family gives one more
// candidate, min over t of dist(c(t), strip) - rho(t) (convex in t for a concave rho and a
// flat face: the distance to a convex set is convex); the deepest candidate is the contact.
// Its normal is the direction from the strip's nearest point to the sphere's centre
// (oriented B towards A), the strip's outward normal for centres inside it (signed distance,
// down to one end radius behind it; deeper, the sphere families answer alone).
// The minimiser: see canal_contact.cpp (start, projected Newton, why it converges).
std::optional<ElementContact> canalContact(const CanalPlacement& a, const CanalPlacement& b);

// A canal against a sphere chain (either may be A): the chain's spheres, each a one-sphere
// canal against the canal, averaged over the touching spheres as chainContact averages
// sphere pairs (model.md section 2). pointFromB is relative to B's placement origin.
std::optional<ElementContact> canalChainContact(const CanalPlacement& canal,
                                                const ChainPlacement& chain, bool canalIsA);

}  // namespace scatter
