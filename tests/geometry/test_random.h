// Seeded random poses and vectors for the property tests. Every test builds its own
// generator from a fixed seed, so each run draws the same cases.
#pragma once

#include <cmath>
#include <random>

#include "geometry/types.h"

namespace scatter::testing {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(engine_); }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(engine_); }

  // Uniform on the unit sphere (normalised Gaussian triple; the norm is never near zero in
  // practice, and a retry keeps it so).
  Vec3 unitVector() {
    for (;;) {
      const Vec3 v(normal(), normal(), normal());
      const double n = v.norm();
      if (n > 1e-3) return v / n;
    }
  }

  // Uniform in the ball of radius r.
  Vec3 inBall(double r) { return unitVector() * (r * std::cbrt(uniform(0.0, 1.0))); }

  Vec3 inBox(double half) { return Vec3(uniform(-half, half), uniform(-half, half), uniform(-half, half)); }

  // Uniform on SO(3) (normalised Gaussian quaternion).
  Quat rotation() {
    for (;;) {
      Eigen::Vector4d q(normal(), normal(), normal(), normal());
      const double n = q.norm();
      if (n > 1e-3) {
        q /= n;
        return Quat(q(0), q(1), q(2), q(3));
      }
    }
  }

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

// Largest absolute entry of a - b: the comparisons below are component-wise.
inline double maxAbsDiff(const Vec3& a, const Vec3& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace scatter::testing
