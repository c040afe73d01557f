#include "core/mass_properties.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace scatter {
namespace {

// Error-free transformations (Knuth's TwoSum, Dekker's product with Veltkamp's split): no FMA,
// so the result is the same with or without -mfma, and exact barring overflow.
struct Exact {
  double value, error;
};

Exact twoSum(double a, double b) {
  const double s = a + b;
  const double bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}

Exact twoProduct(double a, double b) {
  constexpr double kSplit = 134217729.0;  // 2^27 + 1
  const double p = a * b;
  const double ca = kSplit * a, cb = kSplit * b;
  const double aHigh = ca - (ca - a), aLow = a - aHigh;
  const double bHigh = cb - (cb - b), bLow = b - bHigh;
  return {p, ((aHigh * bHigh - p) + aHigh * bLow + aLow * bHigh) + aLow * bLow};
}

// v - I x, each component to about an ulp of itself (not of |I||x|): the residual that lets
// refinement recover the digits the factorisation lost.
Vec3 exactResidual(const Mat3& inertia, const Vec3& x, const Vec3& v) {
  Vec3 r;
  for (int i = 0; i < 3; ++i) {
    double sum = v(i), error = 0.0;
    for (int j = 0; j < 3; ++j) {
      const Exact p = twoProduct(inertia(i, j), x(j));
      const Exact s = twoSum(sum, -p.value);
      sum = s.value;
      error += s.error - p.error;
    }
    r(i) = sum + error;
  }
  return r;
}

}  // namespace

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
  // J = I^-1 [36] must be finite: a subnormal least moment (below 2^-1022 kg m^2) overflows it
  // to infinity, and the first impulse would turn the angular rate into NaN.
  if (!std::isnormal(moments(0)))
    return "least principal moment of inertia is too small to invert (subnormal)";
  if (moments(0) + moments(1) < moments(2) * (1.0 - 1e-9))
    return "principal moments break the triangle inequality (I1 + I2 < I3)";
  return std::nullopt;
}

MassProperties makeMassProperties(double mass, const Mat3& inertiaBody) {
  if (!std::isfinite(mass) || mass <= 0.0)
    throw std::invalid_argument("mass must be positive and finite");
  // 1 / m [34] must be finite too: a subnormal mass overflows it (that of a normal one cannot).
  if (!std::isnormal(mass))
    throw std::invalid_argument("mass is too small to invert (subnormal)");
  if (auto problem = inertiaProblem(inertiaBody)) throw std::invalid_argument(*problem);
  const Mat3 symmetric = 0.5 * (inertiaBody + inertiaBody.transpose());
  const Eigen::SelfAdjointEigenSolver<Mat3> eigen(symmetric);
  const Mat3& axes = eigen.eigenvectors();
  MassProperties m;
  m.mass = mass;
  m.inverseMass = 1.0 / mass;
  m.inertiaBody = symmetric;
  m.inverseInertiaBody = axes * eigen.eigenvalues().cwiseInverse().asDiagonal() * axes.transpose();
  m.inertiaCondition = eigen.eigenvalues()(2) / eigen.eigenvalues()(0);
  return m;
}

Vec3 refinedInverseInertiaTimes(const MassProperties& mass, const Vec3& v) {
  Vec3 x = mass.inverseInertiaBody * v;
  // Each round multiplies the error by about cond x eps (1e-4 at cond 1e12); a correction
  // below eps |x| changes nothing more. The count depends only on the inputs: deterministic.
  for (int round = 0; round < 8; ++round) {
    const Vec3 correction = mass.inverseInertiaBody * exactResidual(mass.inertiaBody, x, v);
    x += correction;
    if (!(correction.norm() > 0x1p-53 * x.norm())) break;
  }
  return x;
}

}  // namespace scatter
