#include "core/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace scatter {

std::optional<std::string> inertiaProblem(const Mat3& inertia) {
  if (!inertia.allFinite()) return "inertia is not finite";
  const double scale = inertia.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return "inertia is zero";
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
    return "inertia is not symmetric";
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(0.5 * (inertia + inertia.transpose()),
                                                  Eigen::EigenvaluesOnly);
  const Vec3 moments = eigen.eigenvalues();  // ascending
  if (!(moments(0) > 0.0)) return "inertia is not positive definite";
  if (moments(0) + moments(1) < moments(2) * (1.0 - 1e-9))
    return "principal moments break the triangle inequality (I1 + I2 < I3)";
  return std::nullopt;
}

MassProperties makeMassProperties(double mass, const Mat3& inertiaBody) {
  if (!std::isfinite(mass) || mass <= 0.0)
    throw std::invalid_argument("mass must be positive and finite");
  if (auto problem = inertiaProblem(inertiaBody)) throw std::invalid_argument(*problem);
  const Mat3 symmetric = 0.5 * (inertiaBody + inertiaBody.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(symmetric);
  const Mat3& axes = eigen.eigenvectors();
  MassProperties m;
  m.mass = mass;
  m.inverseMass = 1.0 / mass;
  m.inertiaBody = symmetric;
  m.inverseInertiaBody = axes * eigen.eigenvalues().cwiseInverse().asDiagonal() * axes.transpose();
  return m;
}

}  // namespace scatter
