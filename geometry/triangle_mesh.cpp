#include "geometry/triangle_mesh.h"

#include <Eigen/Eigenvalues>
#include <array>

namespace scatter {
namespace {

Vec3 boundingBoxCentre(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) return Vec3::Zero();
  Vec3 lo = mesh.vertices.front(), hi = lo;
  for (const Vec3& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return 0.5 * (lo + hi);
}

// Eberly's subexpressions for one coordinate of a triangle's three vertices.
struct Subexpressions {
  double f1, f2, f3, g0, g1, g2;
};
Subexpressions subexpressions(double w0, double w1, double w2) {
  const double temp0 = w0 + w1;
  const double temp1 = w0 * w0;
  const double temp2 = temp1 + w1 * temp0;
  Subexpressions s;
  s.f1 = temp0 + w2;
  s.f2 = temp2 + w2 * s.f1;
  s.f3 = w0 * temp1 + w1 * temp2 + w2 * s.f2;
  s.g0 = s.f2 + w0 * (s.f1 + w0);
  s.g1 = s.f2 + w1 * (s.f1 + w1);
  s.g2 = s.f2 + w2 * (s.f1 + w2);
  return s;
}

// The ten volume integrals of 1, x, y, z, x^2, y^2, z^2, xy, yz, zx about `origin`.
std::array<double, 10> volumeIntegrals(const TriangleMesh& mesh, const Vec3& origin) {
  std::array<double, 10> sum{};
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vec3 p0 = mesh.vertices[t(0)] - origin;
    const Vec3 p1 = mesh.vertices[t(1)] - origin;
    const Vec3 p2 = mesh.vertices[t(2)] - origin;
    const Vec3 d = (p1 - p0).cross(p2 - p0);
    const Subexpressions x = subexpressions(p0.x(), p1.x(), p2.x());
    const Subexpressions y = subexpressions(p0.y(), p1.y(), p2.y());
    const Subexpressions z = subexpressions(p0.z(), p1.z(), p2.z());
    sum[0] += d.x() * x.f1;
    sum[1] += d.x() * x.f2;
    sum[2] += d.y() * y.f2;
    sum[3] += d.z() * z.f2;
    sum[4] += d.x() * x.f3;
    sum[5] += d.y() * y.f3;
    sum[6] += d.z() * z.f3;
    sum[7] += d.x() * (p0.y() * x.g0 + p1.y() * x.g1 + p2.y() * x.g2);
    sum[8] += d.y() * (p0.z() * y.g0 + p1.z() * y.g1 + p2.z() * y.g2);
    sum[9] += d.z() * (p0.x() * z.g0 + p1.x() * z.g1 + p2.x() * z.g2);
  }
  static constexpr std::array<double, 10> scale = {1.0 / 6,   1.0 / 24,  1.0 / 24, 1.0 / 24,
                                                   1.0 / 60,  1.0 / 60,  1.0 / 60, 1.0 / 120,
                                                   1.0 / 120, 1.0 / 120};
  for (int i = 0; i < 10; ++i) sum[i] *= scale[i];
  return sum;
}

}  // namespace

double signedVolume(const TriangleMesh& mesh) {
  return volumeIntegrals(mesh, boundingBoxCentre(mesh))[0];
}

MeshMassProperties meshMassProperties(const TriangleMesh& mesh) {
  const Vec3 origin = boundingBoxCentre(mesh);
  const std::array<double, 10> v = volumeIntegrals(mesh, origin);
  MeshMassProperties m;
  m.volume = v[0];
  const Vec3 c = Vec3(v[1], v[2], v[3]) / v[0];  // about `origin`
  m.centroid = origin + c;
  // Second moments about the centroid (parallel axis theorem on the origin-relative ones).
  const double xx = v[4] - m.volume * c.x() * c.x();
  const double yy = v[5] - m.volume * c.y() * c.y();
  const double zz = v[6] - m.volume * c.z() * c.z();
  const double xy = v[7] - m.volume * c.x() * c.y();
  const double yz = v[8] - m.volume * c.y() * c.z();
  const double zx = v[9] - m.volume * c.z() * c.x();
  m.inertiaAboutCentroid << yy + zz, -xy, -zx,  //
      -xy, zz + xx, -yz,                        //
      -zx, -yz, xx + yy;
  return m;
}

PrincipalAxes principalAxes(const Mat3& inertia) {
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(0.5 * (inertia + inertia.transpose()));
  PrincipalAxes p;
  p.moments = eigen.eigenvalues();
  p.axes = eigen.eigenvectors();
  if (p.axes.determinant() < 0.0) p.axes.col(2) = -p.axes.col(2);
  return p;
}

}  // namespace scatter
