// rho(s) on one piece and the piece that holds s: shared by the canal's construction
// (canal_surface.cpp) and its contact (canal_contact.cpp). Internal to geometry/.
#pragma once

#include <algorithm>
#include <cmath>

#include "geometry/canal_surface.h"

namespace scatter::canal_detail {

inline CanalRadius evaluate(const CanalPiece& p, double s) {
  CanalRadius out;
  out.rho = p.alpha + p.beta * s;
  out.slope = p.beta;
  if (p.gamma != 0.0) {
    const double u = s - p.a;
    const double q = std::sqrt(u * u + p.b2);
    out.rho += p.gamma * q;
    out.slope += p.gamma * u / q;
    out.curvature = p.gamma * p.b2 / (q * q * q);
  }
  return out;
}

inline int pieceIndex(const double* knots, int count, double s) {
  const int k = static_cast<int>(std::upper_bound(knots, knots + count + 1, s) - knots) - 1;
  return std::clamp(k, 0, count - 1);
}

}  // namespace scatter::canal_detail
