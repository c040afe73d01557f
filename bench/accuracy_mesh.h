// The submunition as a triangle mesh at any tessellation, lofted by the generator's own code
// (meshes/generator/submunition_loft.h), and a bound on its distance from the true surface.
// Header-only (the tests use it too).
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

#include "geometry/triangle_mesh.h"
#include "meshes/generator/submunition_loft.h"

namespace scatter::accuracy {

// `along` x `around`: stations(along) stations, `around` vertices per ring; body axes (base at
// x = 0, the loft's y = r cos(theta), z = r sin(theta)).
inline TriangleMesh submunitionMesh(int along, int around) {
  using namespace meshgen;
  const std::vector<Tri> tris =
      loft(stations(along), around, [](double x, double) { return submunitionRadius(x); });
  // The loft repeats ring vertices bit for bit, so an exact join gives the shared vertices
  // FCL's convex hull wants (the BVH does not care).
  TriangleMesh mesh;
  std::map<std::tuple<double, double, double>, int> index;
  auto vertex = [&](const P3& p) {
    const auto key = std::make_tuple(p.x, p.y, p.z);
    auto [it, added] = index.try_emplace(key, static_cast<int>(mesh.vertices.size()));
    if (added) mesh.vertices.emplace_back(p.x, p.y, p.z);
    return it->second;
  };
  for (const Tri& t : tris) mesh.triangles.emplace_back(vertex(t.a), vertex(t.b), vertex(t.c));
  return mesh;
}

inline double submunitionMeshDeviation(int along, int around) {
  using namespace meshgen;
  const std::vector<double> xs = stations(along);
  // Ring chords: a regular n-gon inscribed in radius r lies r (1 - cos(pi/n)) inside at most.
  const double ring = kRadius * (1.0 - std::cos(kPi / around));
  // Meridian chords between stations: the sagitta of the true radius over each chord, sampled.
  double meridian = 0.0;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double x0 = xs[i], x1 = xs[i + 1];
    const double r0 = submunitionRadius(x0), r1 = submunitionRadius(x1);
    for (int k = 1; k < 64; ++k) {
      const double x = x0 + (x1 - x0) * k / 64;
      const double chord = r0 + (r1 - r0) * k / 64;
      meridian = std::max(meridian, submunitionRadius(x) - chord);
    }
  }
  return ring + meridian;
}

}  // namespace scatter::accuracy
