#include "geometry/enclosing_sphere.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <random>

namespace scatter {
namespace {

// Relative slack of the containment test: keeps Welzl from recursing on points that sit on
// the boundary up to rounding.
constexpr double kContainSlack = 1e-12;

template <int D>
using Point = Eigen::Matrix<double, D, 1>;

template <int D>
struct Ball {
  Point<D> center = Point<D>::Zero();
  double radius2 = -1.0;  // empty
  bool contains(const Point<D>& p) const {
    return (p - center).squaredNorm() <= radius2 * (1.0 + 2.0 * kContainSlack) + 1e-300;
  }
};

// The smallest ball with all `count` support points on its boundary: the circumball of the
// points in their own affine hull. Degenerate supports (collinear triples, coplanar quadruples)
// fall back to the smallest ball through a subset that contains the rest.
template <int D>
Ball<D> ballFromSupport(const std::array<Point<D>, D + 1>& s, int count) {
  Ball<D> ball;
  if (count == 0) return ball;
  if (count == 1) {
    ball.center = s[0];
    ball.radius2 = 0.0;
    return ball;
  }
  // Centre = s0 + A^T lambda, with (A A^T) lambda = |a_i|^2 / 2, rows a_i = s_i - s0, solved
  // in units of the support's extent (its largest coordinate offset from s0): lambda is the
  // same in any unit, and the Gram matrix and the degeneracy test below are then of order one
  // at any size. (In metres, a mesh scaled by 1e100 made pow(scale, m) overflow, so every
  // support looked degenerate and the subset search below never ended; at 1e-100 it
  // underflowed alike.)
  const int m = count - 1;
  double extent = 0.0;
  for (int i = 0; i < m; ++i) extent = std::max(extent, (s[i + 1] - s[0]).cwiseAbs().maxCoeff());
  if (!(extent > 0.0)) {  // every support point is s0
    ball.center = s[0];
    ball.radius2 = 0.0;
    return ball;
  }
  Eigen::MatrixXd a(m, D);
  Eigen::VectorXd rhs(m);
  for (int i = 0; i < m; ++i) {
    a.row(i) = ((s[i + 1] - s[0]) / extent).transpose();
    rhs(i) = 0.5 * a.row(i).squaredNorm();
  }
  const Eigen::MatrixXd gram = a * a.transpose();
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(gram);
  const double scale = gram.cwiseAbs().maxCoeff();
  if (lu.rank() == m && std::abs(gram.determinant()) > 1e-20 * std::pow(scale, m)) {
    const Eigen::VectorXd lambda = lu.solve(rhs);
    ball.center = s[0] + extent * (a.transpose() * lambda);
    ball.radius2 = (s[0] - ball.center).squaredNorm();
    return ball;
  }
  // Degenerate: try every subset of one fewer point, keep the smallest that contains all.
  Ball<D> best;
  for (int drop = 0; drop < count; ++drop) {
    std::array<Point<D>, D + 1> sub;
    int k = 0;
    for (int i = 0; i < count; ++i)
      if (i != drop) sub[k++] = s[i];
    const Ball<D> candidate = ballFromSupport<D>(sub, count - 1);
    bool all = true;
    for (int i = 0; i < count && all; ++i) all = candidate.contains(s[i]);
    if (all && (best.radius2 < 0.0 || candidate.radius2 < best.radius2)) best = candidate;
  }
  return best;
}

// Welzl with move-to-front (Gaertner's formulation): the ball of points[0, end) with the
// support points on its boundary.
template <int D>
Ball<D> moveToFront(std::vector<Point<D>>& points, std::size_t end,
                    std::array<Point<D>, D + 1>& support, int supportCount) {
  Ball<D> ball = ballFromSupport<D>(support, supportCount);
  if (supportCount == D + 1) return ball;
  for (std::size_t i = 0; i < end; ++i) {
    if (ball.contains(points[i])) continue;
    support[supportCount] = points[i];
    ball = moveToFront<D>(points, i, support, supportCount + 1);
    std::rotate(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(i),
                points.begin() + static_cast<std::ptrdiff_t>(i) + 1);
  }
  return ball;
}

template <int D>
Ball<D> minimalBall(std::vector<Point<D>> points) {
  if (points.empty()) return {Point<D>::Zero(), 0.0};
  std::mt19937_64 random(0x5ca77e5u);
  // Fisher-Yates with our own draws: std::shuffle's sequence differs between libraries.
  for (std::size_t i = points.size() - 1; i > 0; --i) {
    const std::size_t j = random() % (i + 1);
    std::swap(points[i], points[j]);
  }
  std::array<Point<D>, D + 1> support;
  Ball<D> ball = moveToFront<D>(points, points.size(), support, 0);
  // Widen to cover every point exactly (rounding in the support solve).
  double r2 = ball.radius2;
  for (const Point<D>& p : points) r2 = std::max(r2, (p - ball.center).squaredNorm());
  ball.radius2 = r2;
  return ball;
}

}  // namespace

Ball3 minimalEnclosingSphere(std::vector<Vec3> points) {
  std::vector<Point<3>> p(points.begin(), points.end());
  const Ball<3> b = minimalBall<3>(std::move(p));
  return {b.center, std::sqrt(std::max(0.0, b.radius2))};
}

Disc2 minimalEnclosingCircle(std::vector<Eigen::Vector2d> points) {
  const Ball<2> b = minimalBall<2>(std::move(points));
  return {b.center, std::sqrt(std::max(0.0, b.radius2))};
}

}  // namespace scatter
