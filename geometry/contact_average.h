// The paper's reduction of several touching element pairs to one contact (model.md section 2,
// [10]-[11]): the average point, the average normal renormalised (the deepest pair's normal
// if the normals cancel: shorter than 1e-9 per pair), the largest depth. One pair is its own
// average, as it is. Shared by the chain element test and the canal-against-chain test.
#pragma once

#include <optional>

#include "geometry/chain_contact.h"
#include "geometry/types.h"

namespace scatter {

struct ContactAverage {
  Vec3 pointSum = Vec3::Zero();
  Vec3 normalSum = Vec3::Zero();
  Vec3 deepestNormal = Vec3::UnitZ();
  double deepest = -1.0;
  int count = 0;

  // `point` relative to B's origin (see finish).
  void add(const Vec3& point, const Vec3& normal, double depth) {
    pointSum += point;
    normalSum += normal;
    if (depth > deepest) {
      deepest = depth;
      deepestNormal = normal;
    }
    ++count;
  }

  // Points are summed relative to B's origin (`origin`): far from the inertial origin the
  // centres keep their digits, and so do R and the normal [8], [11].
  std::optional<ElementContact> finish(const Vec3& origin) const {
    if (count == 0) return std::nullopt;
    ElementContact contact;
    if (count == 1) {
      // The average of one pair is that pair: its normal is already unit, and dividing it by
      // its own rounded length would only move it by an ulp (and cost a square root and six
      // divisions in the commonest contact of a large scene, two spheres).
      contact.pointFromB = pointSum;
      contact.normal = normalSum;
    } else {
      contact.pointFromB = pointSum / count;
      const double length = normalSum.norm();
      contact.normal = length > 1e-9 * count ? Vec3(normalSum / length) : deepestNormal;
    }
    contact.point = origin + contact.pointFromB;
    contact.depth = deepest;
    contact.touchingPairs = count;
    return contact;
  }
};

}  // namespace scatter
