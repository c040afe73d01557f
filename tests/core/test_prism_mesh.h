// Test support: a closed, outward right prism with a regular n-gon section (a cylinder
// approximation) along the x axis, centred on the origin: discs (length << radius) and rods.
#pragma once

#include <cmath>
#include <numbers>

#include "geometry/triangle_mesh.h"

namespace scatter::testing {

inline TriangleMesh prismMesh(double radius, double length, int sides) {
  TriangleMesh m;
  const double h = 0.5 * length;
  for (int end = 0; end < 2; ++end) {
    const double x = end == 0 ? -h : h;
    for (int k = 0; k < sides; ++k) {
      const double a = 2.0 * std::numbers::pi * k / sides;
      m.vertices.emplace_back(x, radius * std::cos(a), radius * std::sin(a));
    }
  }
  const int back = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(-h, 0.0, 0.0);
  m.vertices.emplace_back(h, 0.0, 0.0);
  for (int k = 0; k < sides; ++k) {
    const int k1 = (k + 1) % sides;
    // Side: outward normal radial; the section turns counter-clockwise about +x.
    m.triangles.emplace_back(k, k1, sides + k1);
    m.triangles.emplace_back(k, sides + k1, sides + k);
    m.triangles.emplace_back(back, k1, k);                  // the -x end, normal -x
    m.triangles.emplace_back(back + 1, sides + k, sides + k1);  // the +x end, normal +x
  }
  return m;
}

}  // namespace scatter::testing
