// The submunition of meshes/ as a profile and its loft into triangles: shared by
// make_meshes (the bundled files) and bench/accuracy_* (the same body at any tessellation),
// so both tessellate one definition. Header-only; units metres.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace scatter::meshgen {

constexpr double kPi = 3.14159265358979323846;

struct P3 {
  double x, y, z;
};
struct Tri {
  P3 a, b, c;
};

// The ogive-cylinder-boattail submunition of the paper's Fig. 2: length 0.30 m, radius
// 0.03 m; base at x = 0, nose tip at x = 0.30. Boattail 0.04 m from r = 0.022 m, cylinder to
// x = 0.21 m, tangent ogive of 0.09 m (ogive radius (R^2 + L^2) / (2 R) = 0.15 m).
constexpr double kLength = 0.30, kRadius = 0.03, kBoattail = 0.04, kBaseRadius = 0.022,
                 kOgive = 0.09;

inline double submunitionRadius(double x) {
  if (x <= kBoattail) return kBaseRadius + (kRadius - kBaseRadius) * x / kBoattail;
  const double ogiveStart = kLength - kOgive;
  if (x <= ogiveStart) return kRadius;
  const double rho = (kRadius * kRadius + kOgive * kOgive) / (2.0 * kRadius);
  const double u = x - ogiveStart;
  return std::max(0.0, std::sqrt(rho * rho - u * u) - (rho - kRadius));
}

// Stations: cosine-spaced on the ogive (curvature near the tip), uniform elsewhere.
inline std::vector<double> stations(int alongCount) {
  std::vector<double> xs = {0.0, kBoattail};
  const double ogiveStart = kLength - kOgive;
  const int cylinderCount = std::max(1, alongCount / 4);
  for (int i = 1; i <= cylinderCount; ++i)
    xs.push_back(kBoattail + (ogiveStart - kBoattail) * i / cylinderCount);
  const int ogiveCount = std::max(2, alongCount - cylinderCount - 1);
  for (int i = 1; i <= ogiveCount; ++i)
    xs.push_back(ogiveStart + kOgive * std::sin(0.5 * kPi * i / ogiveCount));
  xs.back() = kLength;
  return xs;
}

// radius(x, theta): the ring's radius at each angle (theta-dependent for the fins).
inline std::vector<Tri> loft(const std::vector<double>& xs, int around,
                      const std::function<double(double, double)>& radius) {
  std::vector<Tri> tris;
  auto ring = [&](double x, int j) {
    const double theta = 2.0 * kPi * (j % around) / around;  // j = around is j = 0, bit for bit
    const double r = radius(x, theta);
    return P3{x, r * std::cos(theta), r * std::sin(theta)};
  };
  // Base cap (normal -x) as a fan about the axis.
  const P3 base{xs.front(), 0.0, 0.0};
  for (int j = 0; j < around; ++j) tris.push_back({base, ring(xs.front(), j + 1), ring(xs.front(), j)});
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const bool tip = i + 2 == xs.size() && radius(xs[i + 1], 0.0) == 0.0;
    for (int j = 0; j < around; ++j) {
      const P3 a = ring(xs[i], j), b = ring(xs[i], j + 1);
      if (tip) {
        tris.push_back({a, b, P3{xs[i + 1], 0.0, 0.0}});
        continue;
      }
      const P3 c = ring(xs[i + 1], j + 1), d = ring(xs[i + 1], j);
      tris.push_back({a, b, c});
      tris.push_back({a, c, d});
    }
  }
  if (radius(xs.back(), 0.0) > 0.0) {
    const P3 top{xs.back(), 0.0, 0.0};
    for (int j = 0; j < around; ++j) tris.push_back({top, ring(xs.back(), j), ring(xs.back(), j + 1)});
  }
  return tris;
}

}  // namespace scatter::meshgen
