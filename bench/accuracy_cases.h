// The scenario families of the geometry-comparison suite (issue 4), built on
// bench/accuracy_reference.h so each case's true contact is known, with the motion before the
// collision. Fixed seed: every run draws the same cases. Header-only (the tests use it too).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "bench/accuracy_reference.h"

namespace scatter::accuracy {

inline constexpr std::uint64_t kCaseSeed = 20261214;
inline constexpr double kDepth = 0.3e-3;  // m: the 0.30 mm true depth
inline constexpr double kSpeed = 10.0;    // m/s closing speed scale
inline constexpr double kRate = 20.0;     // rad/s body-rate scale (0.15 m arm: 3 m/s)

enum class Family { kSideGlancing, kNoseIntoSide, kNoseToNose, kNoseIntoBase, kNearParallel, kRandom };
inline const char* familyName(Family f) {
  switch (f) {
    case Family::kSideGlancing: return "side glancing";
    case Family::kNoseIntoSide: return "nose into side";
    case Family::kNoseToNose: return "nose to nose";
    case Family::kNoseIntoBase: return "nose into base";
    case Family::kNearParallel: return "near-parallel";
    case Family::kRandom: return "random";
  }
  return "?";
}
inline constexpr Family kFamilies[] = {Family::kSideGlancing, Family::kNoseIntoSide,
                                       Family::kNoseToNose,   Family::kNoseIntoBase,
                                       Family::kNearParallel, Family::kRandom};

namespace detail {

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Vec3 inBall(double r) {
    for (;;) {
      const Vec3 v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      if (v.squaredNorm() <= 1.0) return r * v;
    }
  }
  Mat3 rotation() {
    std::normal_distribution<double> gauss;
    Quat q(gauss(rng_), gauss(rng_), gauss(rng_), gauss(rng_));
    q.normalize();
    return q.toRotationMatrix();
  }

 private:
  std::mt19937_64 rng_;
};

// Motion before the collision: A closes on B along -n at kSpeed with a tangential part and
// both bodies spin; the rates are halved until the reference contact points approach at
// least a third of kSpeed (so every case is a collision, not a grazing separation).
inline void setMotion(ContactCase& c, double centroidX, Draw& draw) {
  const Vec3 n = c.normal;
  Vec3 tangential = draw.inBall(0.3 * kSpeed);
  tangential -= tangential.dot(n) * n;
  c.velocityA = -kSpeed * n + tangential;
  c.velocityB = draw.inBall(0.1 * kSpeed);
  Vec3 wa = draw.inBall(kRate), wb = draw.inBall(kRate);
  const Vec3 cgA = c.a.origin + centroidX * c.a.axis(), cgB = c.b.origin + centroidX * c.b.axis();
  for (int i = 0; i < 60; ++i, wa *= 0.5, wb *= 0.5) {
    const Vec3 va = c.velocityA + (c.a.rotation * wa).cross(c.point - cgA);
    const Vec3 vb = c.velocityB + (c.b.rotation * wb).cross(c.point - cgB);
    if ((vb - va).dot(n) >= kSpeed / 3.0) break;
  }
  c.omegaBodyA = wa, c.omegaBodyB = wb;
}

}  // namespace detail

// `perFamily` cases of `family` between two submunitions (pieces of submunitionBody(): 0 base,
// 1 boattail, 2 cylinder, 3 ogive; t from base to nose on each):
// - side glancing: cylinder on cylinder, axes crossed at 15..90 degrees;
// - nose into side: A's ogive (t 0.3..0.9) into B's cylinder, any twist;
// - end to end, as two families: nose to nose (ogive t 0.6..0.95 on both), and nose into the
//   flat base (B's point within 0.8 of the base radius);
// - near-parallel: cylinder on cylinder with axes 6..12 degrees apart (the first case exactly
//   parallel), crossing within 0.15 of the middle of both cylinders;
// - random: any curved piece of either (boattail, cylinder, ogive t 0.05..0.95), any twist.
// Azimuths and A's attitude are uniform throughout (they matter to the meshes).
inline std::vector<ContactCase> familyCases(const RevolutionBody& body, double centroidX,
                                            Family family, int perFamily,
                                            double depth = kDepth, std::uint64_t seed = kCaseSeed) {
  detail::Draw draw(seed + static_cast<std::uint64_t>(family) * 7919);
  const double deg = meshgen::kPi / 180.0;
  std::vector<ContactCase> cases;
  for (int i = 0; i < perFamily; ++i) {
    SurfaceSpec sa, sb;
    sa.phi = draw.uniform(0, 2 * meshgen::kPi), sb.phi = draw.uniform(0, 2 * meshgen::kPi);
    const Mat3 rotationA = draw.rotation();
    double twist = draw.uniform(-meshgen::kPi, meshgen::kPi);
    bool fromAxis = false;
    switch (family) {
      case Family::kSideGlancing:
        sa = {2, draw.uniform(0.15, 0.85), sa.phi}, sb = {2, draw.uniform(0.15, 0.85), sb.phi};
        twist = (draw.uniform(0, 1) < 0.5 ? -1 : 1) * draw.uniform(15, 90) * deg;
        fromAxis = true;
        break;
      case Family::kNoseIntoSide:
        sa = {3, draw.uniform(0.3, 0.9), sa.phi}, sb = {2, draw.uniform(0.15, 0.85), sb.phi};
        break;
      case Family::kNoseToNose:
        sa = {3, draw.uniform(0.6, 0.95), sa.phi}, sb = {3, draw.uniform(0.6, 0.95), sb.phi};
        break;
      case Family::kNoseIntoBase:
        sa = {3, draw.uniform(0.6, 0.95), sa.phi}, sb = {0, draw.uniform(0.0, 0.8), sb.phi};
        break;
      case Family::kNearParallel:
        // 6 to 12 degrees apart (and one exactly parallel, crossing mid-cylinder), crossing
        // within 0.15 of the middle of both cylinders: the overlap, 2 sqrt(4 r depth) /
        // sin(angle) long (at most 114 mm), stays on the cylinders, where it is symmetric about
        // the deepest point. Closer to parallel it runs onto the ogive and the boattail, and a
        // line contact has no single true point or normal for a rigid impulse; not scored.
        sa = {2, draw.uniform(0.35, 0.65), sa.phi}, sb = {2, draw.uniform(0.35, 0.65), sb.phi};
        twist = (draw.uniform(0, 1) < 0.5 ? -1 : 1) * draw.uniform(6, 12) * deg;
        if (i == 0) sa.t = sb.t = 0.5, twist = 0.0;
        fromAxis = true;
        break;
      case Family::kRandom: {
        auto any = [&](double phi) {
          const double u = draw.uniform(0, 1);
          const int piece = u < 0.15 ? 1 : (u < 0.6 ? 2 : 3);
          return SurfaceSpec{piece, draw.uniform(0.05, 0.95), phi};
        };
        sa = any(sa.phi), sb = any(sb.phi);
        break;
      }
    }
    ContactCase c = touchingCase(body, sa, body, sb, rotationA, twist, fromAxis, depth,
                                 draw.inBall(1.0));
    c.family = familyName(family);
    detail::setMotion(c, centroidX, draw);
    cases.push_back(std::move(c));
  }
  return cases;
}

}  // namespace scatter::accuracy
