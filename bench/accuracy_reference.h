// The reference of the geometry-comparison suite (issue 4): an exact convex body of
// revolution, and contact scenarios built so that their true contact is known by construction.
//
// Why by construction: two convex bodies that touch at a point p0 with a common normal n are
// separated by the plane through p0 normal to n. Push A a distance delta along -n and the
// overlap of their projections on n is exactly delta, with p0 (on B) and p0 - delta n (on A)
// the deepest points. That is the least translation that separates them (the penetration depth)
// as long as the overlap on every other direction u, f(u) = h_A(-u) + h_B(u) with h the
// support function, stays above delta: true whenever delta is below the summed radii of
// curvature at p0 in every direction (0.03 m or more here against a delta of 0.3 mm; a flat or
// a ridge only makes f rise faster). tests/geometry/model_agreement_test.cpp checks the claim
// against f sampled over all directions and on rings about n. The reference contact is then:
//   normal n (B's outward normal, B towards A, model.md [11]), depth delta, and the point
//   p0 - (delta/2) n, the middle of the overlap as model.md [10] takes it for spheres.
// Header-only so the tests can use it without a library of bench code.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "geometry/revolution_profile.h"
#include "geometry/types.h"
#include "meshes/generator/submunition_loft.h"

namespace scatter::accuracy {

// One piece of the meridian (x, r >= 0) of a convex body of revolution, traversed from the
// base (on the axis) over the top to the nose (on the axis): a segment, or a circular arc
// whose polar angle about its centre (from +x towards +r) runs from theta0 down to theta1.
struct MeridianPiece {
  bool arc = false;
  double x0 = 0.0, r0 = 0.0, x1 = 0.0, r1 = 0.0;  // ends (both kinds)
  double cx = 0.0, cr = 0.0, radius = 0.0, theta0 = 0.0, theta1 = 0.0;  // arc only
};

// A convex body of revolution about its body x axis; body origin on the axis.
struct RevolutionBody {
  std::string name;
  std::vector<MeridianPiece> pieces;
  double length = 0.0, maxRadius = 0.0;
};

inline MeridianPiece segmentPiece(double x0, double r0, double x1, double r1) {
  MeridianPiece p;
  p.x0 = x0, p.r0 = r0, p.x1 = x1, p.r1 = r1;
  return p;
}

inline MeridianPiece arcPiece(double cx, double cr, double radius, double theta0, double theta1) {
  MeridianPiece p;
  p.arc = true;
  p.cx = cx, p.cr = cr, p.radius = radius, p.theta0 = theta0, p.theta1 = theta1;
  p.x0 = cx + radius * std::cos(theta0), p.r0 = std::max(0.0, cr + radius * std::sin(theta0));
  p.x1 = cx + radius * std::cos(theta1), p.r1 = std::max(0.0, cr + radius * std::sin(theta1));
  return p;
}

// The bundled submunition (meshes/generator/submunition_loft.h): flat base r = 0.022 m at
// x = 0, boattail cone to x = 0.04, cylinder r = 0.03 to x = 0.21, tangent ogive (radius
// 0.15 m, centre 0.12 m below the axis) to the tip at x = 0.30. Pieces 0..3: base, boattail,
// cylinder, ogive.
inline RevolutionBody submunitionBody() {
  using namespace meshgen;
  const double ogiveStart = kLength - kOgive;
  const double rho = (kRadius * kRadius + kOgive * kOgive) / (2.0 * kRadius);
  const double tipAngle = std::atan2(rho - kRadius, kOgive);  // at the tip: (kOgive, -(rho-R))
  RevolutionBody body;
  body.name = "submunition";
  body.pieces = {segmentPiece(0.0, 0.0, 0.0, kBaseRadius),
                 segmentPiece(0.0, kBaseRadius, kBoattail, kRadius),
                 segmentPiece(kBoattail, kRadius, ogiveStart, kRadius),
                 arcPiece(ogiveStart, kRadius - rho, rho, 0.5 * kPi, tipAngle)};
  body.length = kLength;
  body.maxRadius = kRadius;
  return body;
}

// A sphere of radius r about x = r (one arc), and a flat-ended cylinder: closed forms.
inline RevolutionBody sphereBody(double r) {
  RevolutionBody body;
  body.name = "sphere";
  body.pieces = {arcPiece(r, 0.0, r, meshgen::kPi, 0.0)};
  body.length = 2.0 * r;
  body.maxRadius = r;
  return body;
}
inline RevolutionBody cylinderBody(double length, double r) {
  RevolutionBody body;
  body.name = "cylinder";
  body.pieces = {segmentPiece(0, 0, 0, r), segmentPiece(0, r, length, r),
                 segmentPiece(length, r, length, 0)};
  body.length = length;
  body.maxRadius = r;
  return body;
}

// The piecewise-linear profile of the body for chains (and canals): arcs cut into chords
// short enough that their sagitta (R (1 - cos(dtheta/2))) is below `chordSagitta`.
inline RevolutionProfile profileOf(const RevolutionBody& body, double chordSagitta = 1e-9) {
  RevolutionProfile profile;
  auto add = [&](double x, double r) {
    if (!profile.points.empty() && profile.points.back().x == x && profile.points.back().r == r)
      return;
    profile.points.push_back({x, r});
  };
  for (const MeridianPiece& p : body.pieces) {
    if (!p.arc) {
      // A flat end (a drop to the axis) is the closure RevolutionProfile adds by itself.
      if (p.x0 == p.x1 && (p.r0 == 0.0 || p.r1 == 0.0)) continue;
      add(p.x0, p.r0);
      add(p.x1, p.r1);
      continue;
    }
    const double step = 2.0 * std::acos(1.0 - chordSagitta / p.radius);
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(p.theta0 - p.theta1) / step)));
    for (int i = 0; i <= n; ++i) {
      const double t = p.theta0 + (p.theta1 - p.theta0) * i / n;
      add(p.cx + p.radius * std::cos(t), std::max(0.0, p.cr + p.radius * std::sin(t)));
    }
  }
  return profile;
}

// A point of the surface and its outward unit normal, body axes: piece `piece` at parameter
// t in [0, 1] along it (base to nose), azimuth phi about the axis (y = r cos phi, z = r sin phi,
// the loft's convention).
struct SurfacePoint {
  Vec3 pointBody = Vec3::Zero();
  Vec3 normalBody = Vec3::UnitX();
};

inline SurfacePoint surfacePoint(const RevolutionBody& body, int piece, double t, double phi) {
  const MeridianPiece& p = body.pieces.at(static_cast<std::size_t>(piece));
  double x, r, nx, nr;
  if (p.arc) {
    const double theta = p.theta0 + (p.theta1 - p.theta0) * t;
    x = p.cx + p.radius * std::cos(theta);
    r = p.cr + p.radius * std::sin(theta);
    nx = std::cos(theta), nr = std::sin(theta);
  } else {
    x = p.x0 + (p.x1 - p.x0) * t;
    r = p.r0 + (p.r1 - p.r0) * t;
    const double dx = p.x1 - p.x0, dr = p.r1 - p.r0, len = std::hypot(dx, dr);
    nx = -dr / len, nr = dx / len;  // right of the base-to-nose direction: outward
  }
  SurfacePoint s;
  s.pointBody = Vec3(x, r * std::cos(phi), r * std::sin(phi));
  s.normalBody = Vec3(nx, nr * std::cos(phi), nr * std::sin(phi));
  return s;
}

// Support function h(u) = max over the body of u.p, for the body placed at `origin` with
// rotation body-to-inertial `rotation`; exact (arcs in closed form).
inline double supportValue(const RevolutionBody& body, const Vec3& origin, const Mat3& rotation,
                           const Vec3& direction) {
  const Vec3 w = rotation.transpose() * direction;
  const double c = w.x(), s = std::hypot(w.y(), w.z());
  double best = -INFINITY;
  for (const MeridianPiece& p : body.pieces) {
    best = std::max({best, p.x0 * c + p.r0 * s, p.x1 * c + p.r1 * s});
    if (p.arc) {
      // The arc's outward normal (cos theta, sin theta) along (c, s) maximises it.
      const double theta = std::atan2(s, c);
      const double lo = std::min(p.theta0, p.theta1), hi = std::max(p.theta0, p.theta1);
      if (theta >= lo && theta <= hi)
        best = std::max(best, p.cx * c + p.cr * s + p.radius * std::hypot(c, s));
    }
  }
  return direction.dot(origin) + best;
}

struct Placement {
  Vec3 origin = Vec3::Zero();       // body origin (profile x = 0), inertial
  Mat3 rotation = Mat3::Identity();  // body to inertial (b^T); column 0 is the axis
  Vec3 axis() const { return rotation.col(0); }
};

// One collision: the two placements, the reference contact, and the motion before it.
struct ContactCase {
  std::string family;
  std::string where;  // the touching points, e.g. "A piece 3 t 0.52, B piece 2 t 0.31"
  double touchXA = 0.0, touchXB = 0.0;  // body x of the touching points (base at 0), m
  Placement a, b;
  Vec3 normal = Vec3::UnitZ();  // reference, B towards A
  Vec3 point = Vec3::Zero();    // reference, middle of the overlap
  double depth = 0.0;           // reference penetration depth, m (< 0: a gap)
  Vec3 velocityA = Vec3::Zero(), velocityB = Vec3::Zero();  // c.g., inertial
  Vec3 omegaBodyA = Vec3::Zero(), omegaBodyB = Vec3::Zero();
};

// Where each body touches: piece, parameter and azimuth as for surfacePoint.
struct SurfaceSpec {
  int piece = 2;
  double t = 0.5;
  double phi = 0.0;
};

// Signed angle about `n` from u to v, both projected on the plane normal to n.
inline double angleAbout(const Vec3& n, const Vec3& u, const Vec3& v) {
  const Vec3 pu = u - u.dot(n) * n, pv = v - v.dot(n) * n;
  return std::atan2(n.dot(pu.cross(pv)), pu.dot(pv));
}

// Places A (rotation `rotationA`) and B so that A's point `sa` and B's point `sb` coincide at
// p0 with opposite normals, then pushes A by `depth` along -n (n: B's outward normal there).
// B is turned about n by `twist` from the orientation that maps its normal onto n by the
// shortest rotation; with `twistFromAxisOfA`, the twist is measured from the orientation whose
// axis is A's (both points on a cylinder: the twist is then the angle between the axes).
inline ContactCase touchingCase(const RevolutionBody& bodyA, const SurfaceSpec& sa,
                                const RevolutionBody& bodyB, const SurfaceSpec& sb,
                                const Mat3& rotationA, double twist, bool twistFromAxisOfA,
                                double depth, const Vec3& p0 = Vec3::Zero()) {
  const SurfacePoint pa = surfacePoint(bodyA, sa.piece, sa.t, sa.phi);
  const SurfacePoint pb = surfacePoint(bodyB, sb.piece, sb.t, sb.phi);
  ContactCase c;
  c.a.rotation = rotationA;
  const Vec3 n = -(rotationA * pa.normalBody);
  const Mat3 shortest = Quat::FromTwoVectors(pb.normalBody, n).toRotationMatrix();
  double angle = twist;
  if (twistFromAxisOfA) angle += angleAbout(n, shortest.col(0), rotationA.col(0));
  c.b.rotation = Eigen::AngleAxisd(angle, n).toRotationMatrix() * shortest;
  c.b.origin = p0 - c.b.rotation * pb.pointBody;
  c.a.origin = p0 - rotationA * pa.pointBody - depth * n;
  c.normal = n;
  c.depth = depth;
  c.point = p0 - 0.5 * depth * n;
  c.touchXA = pa.pointBody.x(), c.touchXB = pb.pointBody.x();
  c.where = "A piece " + std::to_string(sa.piece) + " t " + std::to_string(sa.t) + ", B piece " +
            std::to_string(sb.piece) + " t " + std::to_string(sb.t);
  return c;
}

// The overlap of the two bodies' projections on u: f(u) = h_A(-u) + h_B(u). Its minimum over
// unit u is the penetration depth and its minimiser the normal (B towards A).
inline double projectionOverlap(const RevolutionBody& bodyA, const Placement& a,
                                const RevolutionBody& bodyB, const Placement& b, const Vec3& u) {
  return supportValue(bodyA, a.origin, a.rotation, -u) + supportValue(bodyB, b.origin, b.rotation, u);
}

}  // namespace scatter::accuracy
