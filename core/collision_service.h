// The collision service: what a host 6DOF program embeds (model.md sections 1-3).
//
// A host registers each body's shape and mass properties once, then at the end of each of its
// integration steps hands over the bodies' states; the service finds the contacts through the
// decision hierarchy (broadphase, relativeDistanceTest [1-2], orientationTest [3-7], element
// test [8-11]) and resolves them with the impulse of [36], changing velocities and angular
// rates in place. Positions and attitudes are never changed. The service knows nothing of
// integrators or files. Results are a pure function of the registered bodies, the settings
// and the states.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/body_state.h"
#include "core/contact.h"
#include "core/mass_properties.h"
#include "core/shape.h"

namespace scatter {

// Each stage of the hierarchy can be switched off to measure its worth; a switched-off stage
// passes every pair on and counts nothing. Switching stages off never changes the contacts
// found (the prefilters are conservative), only the cost.
struct HierarchySwitches {
  bool broadphase = true;  // grid over the bounding spheres (core/broadphase.h); off: all pairs
  bool relativeDistanceTest = true;
  bool orientationTest = true;
};

struct StageCount {
  std::uint64_t pairsIn = 0;
  std::uint64_t pairsPassed = 0;
};

struct HierarchyCounters {
  StageCount broadphase;  // pairsIn: N(N-1)/2; pairsPassed: candidate pairs
  StageCount relativeDistance;
  StageCount orientation;
  StageCount element;  // pairsPassed: contacts
  HierarchyCounters& operator+=(const HierarchyCounters& other);
};

struct CollisionSettings {
  double restitution = 1.0;  // CR in [0, 1], every pair
  // Contacts are resolved in a fixed order (by bodyA, then bodyB) in sweeps, repeated until
  // none approaches. A sweep applies at least one impulse or ends the loop; the bound stops a
  // jammed cluster from looping on, and CollisionReport says when it was reached.
  int maxSweeps = 1000;
  HierarchySwitches switches;
};

struct CollisionReport {
  std::vector<Contact> contacts;         // every contact found, in resolution order
  std::vector<AppliedImpulse> impulses;  // in the order applied
  int sweeps = 0;
  bool sweepLimitReached = false;  // some contact still approached after maxSweeps
  HierarchyCounters counters;      // of this call
};

class CollisionService {
 public:
  // Throws std::invalid_argument for a restitution outside [0, 1] or maxSweeps < 1.
  explicit CollisionService(CollisionSettings settings = {});

  // Registers a body; ids are 0, 1, 2, ... in registration order and index the state spans.
  BodyId addBody(std::shared_ptr<const Shape> shape, const MassProperties& mass);
  // Room for `count` bodies, so a large scene holds exactly what it registers.
  void reserveBodies(int count) { bodies_.reserve(static_cast<std::size_t>(count)); }
  int bodyCount() const { return static_cast<int>(bodies_.size()); }
  const Shape& shape(BodyId id) const { return *bodies_[id].shape; }
  const MassProperties& massProperties(BodyId id) const { return bodies_[id].mass; }

  const CollisionSettings& settings() const { return settings_; }
  void setSwitches(const HierarchySwitches& switches) { settings_.switches = switches; }

  // The contacts at these poses, without resolving them. states.size() == bodyCount().
  std::vector<Contact> findContacts(std::span<const BodyState> states,
                                    HierarchyCounters* counters = nullptr) const;

  // Finds the contacts and resolves them, updating velocities and angular rates in `states`.
  CollisionReport collide(std::span<BodyState> states);

  // Totals over every collide() call since construction.
  const HierarchyCounters& totalCounters() const { return totals_; }

 private:
  struct Body {
    std::shared_ptr<const Shape> shape;
    MassProperties mass;
  };
  CollisionSettings settings_;
  std::vector<Body> bodies_;
  HierarchyCounters totals_;
};

// A service that also owns the states: for hosts that hand the state over once and read it
// back, or for the CLI's `collide`.
class OwningCollisionService {
 public:
  explicit OwningCollisionService(CollisionSettings settings = {}) : service_(settings) {}
  BodyId addBody(std::shared_ptr<const Shape> shape, const MassProperties& mass,
                 const BodyState& initial) {
    states_.push_back(initial);
    return service_.addBody(std::move(shape), mass);
  }
  BodyState& state(BodyId id) { return states_[id]; }
  const std::vector<BodyState>& states() const { return states_; }
  CollisionReport collide() { return service_.collide(states_); }
  CollisionService& service() { return service_; }

 private:
  CollisionService service_;
  std::vector<BodyState> states_;
};

}  // namespace scatter
