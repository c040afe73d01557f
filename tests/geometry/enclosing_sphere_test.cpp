// Smallest enclosing spheres and circles (geometry/enclosing_sphere.h, Welzl) against brute
// force: the smallest ball is the circumball (in their own affine hull) of at most D + 1 of the
// points, so the least such ball over every 1-, 2-, 3- and 4-subset that holds all points is
// the answer. Random sets with fixed seeds, and the degenerate ones: collinear, coplanar,
// duplicated, a single point, none.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "geometry/enclosing_sphere.h"
#include "tests/geometry/test_random.h"

namespace scatter {
namespace {

template <int D>
using Point = Eigen::Matrix<double, D, 1>;

template <int D>
struct BruteBall {
  Point<D> center = Point<D>::Zero();
  double radius = std::numeric_limits<double>::infinity();
};

// Circumball of the chosen points in their affine hull; false if they are affinely dependent.
template <int D>
bool circumball(const std::vector<Point<D>>& s, Point<D>& center, double& radius) {
  const int m = static_cast<int>(s.size()) - 1;
  if (m == 0) {
    center = s[0];
    radius = 0.0;
    return true;
  }
  Eigen::MatrixXd a(m, D);
  Eigen::VectorXd rhs(m);
  for (int i = 0; i < m; ++i) {
    a.row(i) = (s[i + 1] - s[0]).transpose();
    rhs(i) = 0.5 * a.row(i).squaredNorm();
  }
  const Eigen::MatrixXd gram = a * a.transpose();
  // Well away from dependent: brute force only needs the non-degenerate supports.
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(gram).eigenvalues();
  if (!(eig(0) > 1e-10 * eig(m - 1))) return false;
  center = s[0] + a.transpose() * gram.ldlt().solve(rhs);
  radius = (s[0] - center).norm();
  return true;
}

template <int D>
BruteBall<D> bruteForce(const std::vector<Point<D>>& points) {
  BruteBall<D> best;
  const int n = static_cast<int>(points.size());
  std::vector<int> pick;
  auto consider = [&] {
    std::vector<Point<D>> s;
    for (int i : pick) s.push_back(points[i]);
    Point<D> c;
    double r;
    if (!circumball<D>(s, c, r) || !(r < best.radius)) return;
    for (const Point<D>& p : points)
      if ((p - c).norm() > r * (1.0 + 1e-10) + 1e-300) return;
    best.center = c;
    best.radius = r;
  };
  // Every subset of size 1 .. D + 1, in lexicographic order.
  std::function<void(int)> choose = [&](int from) {
    if (!pick.empty()) consider();
    if (static_cast<int>(pick.size()) == D + 1) return;
    for (int i = from; i < n; ++i) {
      pick.push_back(i);
      choose(i + 1);
      pick.pop_back();
    }
  };
  choose(0);
  return best;
}

Ball3 welzl(const std::vector<Vec3>& p) { return minimalEnclosingSphere(p); }

void expectContainsAll(const std::vector<Vec3>& points, const Ball3& b, const std::string& what) {
  for (const Vec3& p : points)
    ASSERT_LE((p - b.center).norm(), b.radius * (1.0 + 1e-12)) << what;
}

void expectSameAsBruteForce(const std::vector<Vec3>& points, const std::string& what) {
  const Ball3 w = welzl(points);
  expectContainsAll(points, w, what);
  const BruteBall<3> b = bruteForce<3>(points);
  ASSERT_TRUE(std::isfinite(b.radius)) << what;
  const double scale = std::max(b.radius, 1e-300);
  EXPECT_NEAR(w.radius, b.radius, 1e-9 * scale) << what;
  EXPECT_LE((w.center - b.center).norm(), 1e-6 * scale) << what;
}

TEST(MinimalEnclosingSphere, RandomSetsMatchBruteForce) {
  testing::Random rng(7201);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + trial % 12;
    std::vector<Vec3> points;
    const Vec3 offset = rng.inBox(5.0);
    for (int i = 0; i < n; ++i) points.push_back(offset + rng.inBox(1.0));
    expectSameAsBruteForce(points, "box trial " + std::to_string(trial));
  }
}

// The same sets at 1e-100 and 1e100 times their size give the same ball scaled (the support
// solve is done in units of the support's extent; in metres its degeneracy test overflowed or
// underflowed there, every support looked degenerate, and the search did not end).
TEST(MinimalEnclosingSphere, ScaledSetsGiveTheScaledBall) {
  testing::Random rng(7202);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Vec3> points;
    for (int i = 0; i < 200; ++i) points.push_back(rng.inBox(1.0));
    const Ball3 unit = minimalEnclosingSphere(points);
    for (double scale : {1e-100, 1e-30, 1e30, 1e100}) {
      std::vector<Vec3> scaled;
      for (const Vec3& p : points) scaled.push_back(scale * p);
      const Ball3 b = minimalEnclosingSphere(scaled);
      EXPECT_NEAR(b.radius / scale, unit.radius, 1e-12 * unit.radius) << scale;
      EXPECT_LE((b.center / scale - unit.center).norm(), 1e-9 * unit.radius) << scale;
    }
  }
}

TEST(MinimalEnclosingSphere, PointsOnASphereMatchBruteForce) {
  // Many points on the boundary at once: the case where the support choice is most delicate.
  testing::Random rng(7202);
  for (int trial = 0; trial < 100; ++trial) {
    const int n = 3 + trial % 10;
    std::vector<Vec3> points;
    for (int i = 0; i < n; ++i) points.push_back(Vec3(1.0, 2.0, 3.0) + 0.5 * rng.unitVector());
    expectSameAsBruteForce(points, "sphere trial " + std::to_string(trial));
  }
}

TEST(MinimalEnclosingSphere, CosphericalAndCoplanarCornersMatchBruteForce) {
  // Mesh vertices are like this: subsets of a box's corners and of an 8-gon prism's rings,
  // with many exactly cospherical, cocircular and coplanar quadruples (singular supports).
  testing::Random rng(7209);
  for (int trial = 0; trial < 200; ++trial) {
    const Mat3 r = rng.rotation().toRotationMatrix();
    const Vec3 c = rng.inBox(10.0);
    const double s = rng.uniform(0.1, 3.0);
    std::vector<Vec3> points;
    for (int i = 0; i < 2 + trial % 11; ++i) {
      const int k = rng.integer(0, 7);
      if (trial % 2 == 0) {
        points.push_back(c + r * (s * Vec3((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 2.0 : -2.0)));
      } else {
        const double a = 2.0 * std::numbers::pi * k / 8.0;
        points.push_back(c + r * (s * Vec3(std::cos(a), std::sin(a), rng.integer(0, 1) ? 1.5 : 0.0)));
      }
    }
    expectSameAsBruteForce(points, "corners " + std::to_string(trial));
  }
}

TEST(MinimalEnclosingSphere, AntipodalPairOnAKnownSphereGivesThatSphere) {
  testing::Random rng(7203);
  const Vec3 c(-4.0, 0.5, 10.0);
  const double r = 2.5;
  std::vector<Vec3> points;
  const Vec3 u = rng.unitVector();
  points.push_back(c + r * u);
  points.push_back(c - r * u);
  for (int i = 0; i < 500; ++i) points.push_back(c + r * rng.unitVector());  // on it
  for (int i = 0; i < 500; ++i) points.push_back(c + rng.inBall(r));         // inside
  const Ball3 b = welzl(points);
  expectContainsAll(points, b, "known sphere");
  EXPECT_NEAR(b.radius, r, 1e-12 * r);
  EXPECT_LE((b.center - c).norm(), 1e-9 * r);
}

TEST(MinimalEnclosingSphere, CollinearPointsGiveTheSegmentsMidpointBall) {
  testing::Random rng(7204);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 origin = rng.inBox(3.0), dir = rng.unitVector();
    std::vector<Vec3> points;
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < 2 + trial % 9; ++i) {
      const double t = rng.uniform(-2.0, 2.0);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
      points.push_back(origin + t * dir);
    }
    const Ball3 b = welzl(points);
    expectContainsAll(points, b, "collinear");
    EXPECT_NEAR(b.radius, 0.5 * (hi - lo), 1e-12 * (1.0 + hi - lo)) << trial;
    EXPECT_LE((b.center - (origin + 0.5 * (lo + hi) * dir)).norm(), 1e-9) << trial;
    if (points.size() <= 8) expectSameAsBruteForce(points, "collinear " + std::to_string(trial));
  }
}

TEST(MinimalEnclosingSphere, CoplanarPointsGiveTheirCircle) {
  // The smallest sphere of points in a plane is centred in the plane on their smallest circle.
  testing::Random rng(7205);
  for (int trial = 0; trial < 100; ++trial) {
    const Mat3 frame = rng.rotation().toRotationMatrix();
    const Vec3 origin = rng.inBox(3.0);
    std::vector<Vec3> points;
    std::vector<Eigen::Vector2d> flat;
    for (int i = 0; i < 1 + trial % 12; ++i) {
      const Eigen::Vector2d q(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      flat.push_back(q);
      points.push_back(origin + q.x() * frame.col(0) + q.y() * frame.col(1));
    }
    const Disc2 d = minimalEnclosingCircle(flat);
    const Ball3 b = welzl(points);
    expectContainsAll(points, b, "coplanar");
    EXPECT_NEAR(b.radius, d.radius, 1e-9 * (1.0 + d.radius)) << trial;
    const Vec3 c = origin + d.center.x() * frame.col(0) + d.center.y() * frame.col(1);
    EXPECT_LE((b.center - c).norm(), 1e-6) << trial;
    expectSameAsBruteForce(points, "coplanar " + std::to_string(trial));
  }
}

TEST(MinimalEnclosingSphere, DuplicatesChangeNothing) {
  testing::Random rng(7206);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Vec3> points;
    for (int i = 0; i < 1 + trial % 6; ++i) points.push_back(rng.inBox(1.0));
    std::vector<Vec3> doubled = points;
    for (const Vec3& p : points) doubled.insert(doubled.end(), 3, p);
    const Ball3 once = welzl(points), many = welzl(doubled);
    expectContainsAll(doubled, many, "duplicates");
    EXPECT_NEAR(many.radius, once.radius, 1e-12 * (1.0 + once.radius)) << trial;
    EXPECT_LE((many.center - once.center).norm(), 1e-9) << trial;
    expectSameAsBruteForce(doubled, "duplicates " + std::to_string(trial));
  }
}

TEST(MinimalEnclosingSphere, SinglePointRepeatedAndEmpty) {
  const Vec3 p(1.5, -2.0, 7.25);
  for (int copies : {1, 2, 5}) {
    const Ball3 b = welzl(std::vector<Vec3>(copies, p));
    EXPECT_EQ(b.radius, 0.0) << copies;
    EXPECT_EQ(b.center, p) << copies;
  }
  const Ball3 none = welzl({});
  EXPECT_EQ(none.radius, 0.0);
  EXPECT_EQ(none.center, Vec3::Zero());
}

TEST(MinimalEnclosingSphere, LargeSetFarFromTheOriginContainsEveryPoint) {
  // No oracle at this size: every point contained, the farthest on the boundary, and the
  // radius within the ellipsoid the points fill (long semi-axis 2, nearly reached by 20000).
  testing::Random rng(7207);
  std::vector<Vec3> points;
  const Vec3 far(3e6, -1e6, 2e6);
  for (int i = 0; i < 20000; ++i) points.push_back(far + Vec3(2.0, 1.0, 0.5).cwiseProduct(rng.inBall(1.0)));
  const Ball3 b = welzl(points);
  expectContainsAll(points, b, "large");
  double farthest = 0.0;
  for (const Vec3& p : points) farthest = std::max(farthest, (p - b.center).norm());
  EXPECT_NEAR(farthest, b.radius, 1e-9 * b.radius);
  EXPECT_LE(b.radius, 2.0 * (1.0 + 1e-9));  // the ellipsoid's long semi-axis
  EXPECT_GE(b.radius, 1.9);
}

// 2D: the same algorithm with 2- and 3-point circumcircles.
TEST(MinimalEnclosingCircle, RandomAndDegenerateSetsMatchBruteForce) {
  testing::Random rng(7208);
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Eigen::Vector2d> points;
    const int n = 1 + trial % 12;
    const int kind = trial % 4;  // 0 random, 1 on a circle, 2 collinear, 3 with duplicates
    const Eigen::Vector2d dir(std::cos(0.1 * trial), std::sin(0.1 * trial));
    for (int i = 0; i < n; ++i) {
      Eigen::Vector2d q;
      if (kind == 0 || kind == 3) q = Eigen::Vector2d(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      else if (kind == 1) {
        const double t = rng.uniform(0.0, 2.0 * std::numbers::pi);
        q = Eigen::Vector2d(std::cos(t), std::sin(t));
      } else {
        q = rng.uniform(-1.0, 1.0) * dir;
      }
      points.push_back(q + Eigen::Vector2d(3.0, -1.0));
      if (kind == 3) points.push_back(points.back());
    }
    const Disc2 d = minimalEnclosingCircle(points);
    for (const auto& p : points) ASSERT_LE((p - d.center).norm(), d.radius * (1.0 + 1e-12)) << trial;
    const BruteBall<2> b = bruteForce<2>(points);
    ASSERT_TRUE(std::isfinite(b.radius)) << trial;
    EXPECT_NEAR(d.radius, b.radius, 1e-9 * std::max(b.radius, 1e-300)) << trial;
    EXPECT_LE((d.center - b.center).norm(), 1e-6 * std::max(b.radius, 1e-300)) << trial;
  }
}

TEST(MinimalEnclosingCircle, SinglePointAndEmpty) {
  const Eigen::Vector2d p(0.25, -8.0);
  const Disc2 one = minimalEnclosingCircle({p, p});
  EXPECT_EQ(one.radius, 0.0);
  EXPECT_EQ(one.center, p);
  const Disc2 none = minimalEnclosingCircle({});
  EXPECT_EQ(none.radius, 0.0);
  EXPECT_EQ(none.center, Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace scatter
