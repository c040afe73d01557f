#include "geometry/mesh_profile.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace scatter {

std::optional<Vec3> symmetryAxis(const PrincipalAxes& principal, double relativeTolerance) {
  const Vec3& m = principal.moments;  // ascending
  const double tol = relativeTolerance * m(2);
  const bool lowPair = m(1) - m(0) <= tol;
  const bool highPair = m(2) - m(1) <= tol;
  if (lowPair && highPair) return std::nullopt;
  if (lowPair) return Vec3(principal.axes.col(2));   // oblate: the largest moment is axial
  if (highPair) return Vec3(principal.axes.col(0));  // prolate: the smallest moment is axial
  return std::nullopt;
}

MeshRadiusProfile meshRadiusProfile(const TriangleMesh& meshBody, const Vec3& originBody,
                                    const Vec3& axisBody, int stations) {
  if (stations < 2) throw std::invalid_argument("meshRadiusProfile: at least two stations");
  const Vec3 axis = axisBody.normalized();
  std::vector<double> xs(meshBody.vertices.size()), rs(meshBody.vertices.size());
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < meshBody.vertices.size(); ++i) {
    const Vec3 d = meshBody.vertices[i] - originBody;
    xs[i] = d.dot(axis);
    rs[i] = (d - xs[i] * axis).norm();
    lo = std::min(lo, xs[i]);
    hi = std::max(hi, xs[i]);
  }
  MeshRadiusProfile out;
  RevolutionProfile& profile = out.profile;
  profile.points.resize(stations);
  double spread = 0.0, largest = 0.0;
  for (int s = 0; s < stations; ++s) {
    const double x = s == stations - 1 ? hi : lo + (hi - lo) * s / (stations - 1);
    double r = 0.0, rMin = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3i& t : meshBody.triangles) {
      for (int k = 0; k < 3; ++k) {
        const int i = t(k), j = t((k + 1) % 3);
        const double xi = xs[i], xj = xs[j];
        if (xi == x) r = std::max(r, rs[i]);
        if ((xi - x) * (xj - x) >= 0.0) continue;
        // The edge crosses the station plane: the distance of the crossing from the axis.
        const double u = (x - xi) / (xj - xi);
        const Vec3 p = meshBody.vertices[i] + u * (meshBody.vertices[j] - meshBody.vertices[i]) -
                       originBody;
        const double radial = (p - p.dot(axis) * axis).norm();
        r = std::max(r, radial);
        rMin = std::min(rMin, radial);
      }
    }
    profile.points[s] = {x, r};
    largest = std::max(largest, r);
    if (s > 0 && s < stations - 1 && std::isfinite(rMin)) spread = std::max(spread, r - rMin);
  }
  out.outOfRound = largest > 0.0 ? spread / largest : 0.0;
  return out;
}

}  // namespace scatter
