#include "core/collision_service.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "core/broadphase.h"
#include "core/element_test.h"
#include "core/impulse.h"
#include "core/placement.h"
#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"

namespace scatter {
namespace {

using PairList = std::vector<BodyPair>;

// The grid broadphase (core/broadphase.h) over the bounding spheres: candidate pairs whose
// spheres' boxes overlap, sorted by (a, b), so everything after it is independent of how the
// grid visited the pairs.
PairList broadphasePairs(const std::vector<Placement>& placed) {
  std::vector<Vec3> centers(placed.size());
  std::vector<double> radii(placed.size());
  for (std::size_t i = 0; i < placed.size(); ++i) {
    centers[i] = placed[i].sphereCenter;
    radii[i] = placed[i].sphereRadius;
  }
  return GridBroadphase().pairs(centers, radii);
}

PairList allPairs(int n) {
  PairList pairs;
  pairs.reserve(static_cast<std::size_t>(n) * (n - 1) / 2);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
  return pairs;
}

}  // namespace

HierarchyCounters& HierarchyCounters::operator+=(const HierarchyCounters& o) {
  for (auto [mine, theirs] : {std::pair{&broadphase, &o.broadphase},
                              std::pair{&relativeDistance, &o.relativeDistance},
                              std::pair{&orientation, &o.orientation},
                              std::pair{&element, &o.element}}) {
    mine->pairsIn += theirs->pairsIn;
    mine->pairsPassed += theirs->pairsPassed;
  }
  return *this;
}

CollisionService::CollisionService(CollisionSettings settings) : settings_(settings) {
  if (!(settings_.restitution >= 0.0 && settings_.restitution <= 1.0))
    throw std::invalid_argument("restitution must be in [0, 1]");
  if (settings_.maxSweeps < 1) throw std::invalid_argument("maxSweeps must be at least 1");
}

BodyId CollisionService::addBody(std::shared_ptr<const Shape> shape, const MassProperties& mass) {
  if (!shape) throw std::invalid_argument("addBody: null shape");
  bodies_.push_back({std::move(shape), mass});
  return static_cast<BodyId>(bodies_.size() - 1);
}

std::vector<Contact> CollisionService::findContacts(std::span<const BodyState> states,
                                                    HierarchyCounters* countersOut) const {
  const int n = bodyCount();
  if (static_cast<int>(states.size()) != n)
    throw std::invalid_argument("findContacts: one state per registered body expected");
  const HierarchySwitches& on = settings_.switches;

  std::vector<Placement> placed(n);
  for (int i = 0; i < n; ++i) placed[i] = placeBody(*bodies_[i].shape, states[i]);

  HierarchyCounters counters;
  const PairList pairs = on.broadphase ? broadphasePairs(placed) : allPairs(n);
  counters.broadphase.pairsIn = static_cast<std::uint64_t>(n) * (n > 0 ? n - 1 : 0) / 2;
  counters.broadphase.pairsPassed = pairs.size();

  std::vector<Contact> contacts;
  for (const auto& [i, j] : pairs) {
    const Placement& a = placed[i];
    const Placement& b = placed[j];
    if (on.relativeDistanceTest) {
      ++counters.relativeDistance.pairsIn;
      if (!relativeDistanceTest(a.sphereCenter, a.sphereRadius, b.sphereCenter, b.sphereRadius))
        continue;
      ++counters.relativeDistance.pairsPassed;
    }
    const Shape& shapeA = *bodies_[i].shape;
    const Shape& shapeB = *bodies_[j].shape;
    if (on.orientationTest && !(shapeA.isCentredSphere && shapeB.isCentredSphere)) {
      ++counters.orientation.pairsIn;
      if (!orientationTest(a.cylinder, b.cylinder)) continue;
      ++counters.orientation.pairsPassed;
    }
    ++counters.element.pairsIn;
    const auto element = elementTest(shapeA, a, states[i], shapeB, b, states[j]);
    if (!element) continue;
    ++counters.element.pairsPassed;
    // Arms [24] from B's placement: exact differences of nearby positions, never of the
    // far-from-origin point (see Contact::armA).
    const Vec3 fromB = element->pointFromB + (b.elementOrigin - states[j].positionInertial);
    const Vec3 bToA = states[j].positionInertial - states[i].positionInertial;
    contacts.push_back({i, j, element->point, element->normal, element->depth,
                        element->touchingPairs, fromB + bToA, fromB});
  }
  if (countersOut) *countersOut = counters;
  return contacts;
}

CollisionReport CollisionService::collide(std::span<BodyState> states) {
  CollisionReport report;
  report.contacts = findContacts(states, &report.counters);
  totals_ += report.counters;
  if (report.contacts.empty()) return report;

  // Attitudes do not change during the impulses: b of both bodies once per contact (sized by
  // the contacts, not by the scene: a step of 10^5 bodies with a few contacts allocates a few).
  struct ContactFrames {
    Mat3 a, b;
  };
  std::vector<ContactFrames> dcm(report.contacts.size());
  for (std::size_t k = 0; k < report.contacts.size(); ++k) {
    dcm[k].a = rotationBodyToInertial(states[report.contacts[k].bodyA]).transpose();
    dcm[k].b = rotationBodyToInertial(states[report.contacts[k].bodyB]).transpose();
  }
  for (int sweep = 0; sweep < settings_.maxSweeps; ++sweep) {
    bool anyApplied = false;
    for (std::size_t k = 0; k < report.contacts.size(); ++k) {
      const Contact& c = report.contacts[k];
      const ContactImpulse r = resolveContactAtArms(
          states[c.bodyA], bodies_[c.bodyA].mass, dcm[k].a, states[c.bodyB],
          bodies_[c.bodyB].mass, dcm[k].b, c.armA, c.armB, c.normalInertial,
          settings_.restitution);
      if (!r.applied) continue;
      anyApplied = true;
      report.impulses.push_back(
          {static_cast<int>(k), c.bodyA, c.bodyB, r.approachSpeed, r.impulse, sweep});
    }
    report.sweeps = sweep + 1;
    if (!anyApplied) return report;
  }
  // The bound was reached: say whether something still approaches.
  for (std::size_t k = 0; k < report.contacts.size(); ++k) {
    const Contact& c = report.contacts[k];
    BodyState a = states[c.bodyA], b = states[c.bodyB];
    if (resolveContactAtArms(a, bodies_[c.bodyA].mass, dcm[k].a, b, bodies_[c.bodyB].mass,
                             dcm[k].b, c.armA, c.armB, c.normalInertial, settings_.restitution)
            .applied) {
      report.sweepLimitReached = true;
      break;
    }
  }
  return report;
}

}  // namespace scatter
