#include "geometry/chain_contact.h"

#include <algorithm>
#include <cmath>

#include "geometry/sphere_pair_contact.h"
#include "geometry/tolerances.h"

namespace scatter {
namespace {

// Sums [10] and [11] over the touching pairs, then averages (model.md section 2).
struct ContactAverage {
  Vec3 pointSum = Vec3::Zero();
  Vec3 normalSum = Vec3::Zero();
  Vec3 deepestNormal = Vec3::UnitZ();
  double deepest = -1.0;
  int count = 0;

  void add(const SpherePairContact& c) {
    pointSum += c.point;
    normalSum += c.normal;
    if (c.depth > deepest) {
      deepest = c.depth;
      deepestNormal = c.normal;
    }
    ++count;
  }

  std::optional<ElementContact> finish() const {
    if (count == 0) return std::nullopt;
    ElementContact contact;
    contact.point = pointSum / count;
    const double length = normalSum.norm();
    contact.normal = length > 1e-9 * count ? Vec3(normalSum / length) : deepestNormal;
    contact.depth = deepest;
    contact.touchingPairs = count;
    return contact;
  }
};

double lengthScale(const ChainPlacement& a, const ChainPlacement& b) {
  return a.chain->maxRadius + b.chain->maxRadius;
}

}  // namespace

Vec3 chainFallbackNormal(const Vec3& originA, const Vec3& originB, double scale) {
  const Vec3 d = originA - originB;
  const double length = d.norm();
  if (length > tolerance::kCoincidentCenters * scale) return d / length;
  return Vec3::UnitZ();
}

std::optional<ElementContact> chainContact(const ChainPlacement& a, const ChainPlacement& b) {
  const SphereChain& ca = *a.chain;
  const SphereChain& cb = *b.chain;
  const Vec3 originOffset = b.origin - a.origin;  // relative first: positions far from 0 keep digits
  const Vec3 fallback = chainFallbackNormal(a.origin, b.origin, lengthScale(a, b));
  const double* xa = ca.x.data();
  const double* ra = ca.radius.data();
  const int na = ca.size();
  ContactAverage average;
  for (int l = 0; l < cb.size(); ++l) {
    // B's sphere l in A's axial frame: axial coordinate t and squared distance from A's axis.
    const Vec3 v = originOffset + cb.x[l] * b.axis;
    const double t = v.dot(a.axis);
    const double radial2 = (v - t * a.axis).squaredNorm();
    const double rl = cb.radius[l];
    const double reach = rl + ca.maxRadius;
    if (radial2 > reach * reach) continue;
    // A's spheres are sorted by x: only those within `reach` of t can touch.
    const int first = static_cast<int>(std::lower_bound(xa, xa + na, t - reach) - xa);
    for (int k = first; k < na && xa[k] <= t + reach; ++k) {
      const double dx = xa[k] - t;
      const double sum = ra[k] + rl;
      if (dx * dx + radial2 > sum * sum) continue;
      const SpherePairContact c = spherePairContact(a.origin + xa[k] * a.axis, ra[k],
                                                    b.origin + cb.x[l] * b.axis, rl, fallback);
      if (c.touching) average.add(c);
    }
  }
  return average.finish();
}

std::optional<ElementContact> chainContactAllPairs(const ChainPlacement& a,
                                                   const ChainPlacement& b) {
  const Vec3 fallback = chainFallbackNormal(a.origin, b.origin, lengthScale(a, b));
  ContactAverage average;
  for (int k = 0; k < a.chain->size(); ++k) {
    for (int l = 0; l < b.chain->size(); ++l) {
      const SpherePairContact c = spherePairContact(
          a.origin + a.chain->x[k] * a.axis, a.chain->radius[k],
          b.origin + b.chain->x[l] * b.axis, b.chain->radius[l], fallback);
      if (c.touching) average.add(c);
    }
  }
  return average.finish();
}

}  // namespace scatter
