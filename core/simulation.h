// The CLI's host: a fixed-step 6DOF loop around the collision service, as the paper's
// trajectory program uses it. Contacts are checked at t = 0 and at the end of every step
// (the static interference model of model.md section 1).
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "core/collision_service.h"

namespace scatter {

struct SimulationSettings {
  double duration = 0.0;        // s
  double timeStep = 0.0;        // s
  double outputInterval = 0.0;  // s; 0: every step
  Vec3 gravity = Vec3::Zero();  // m/s^2
  // Time-step safety (core/time_step_safety.h): at the start of every step the pairs at risk
  // of tunnelling are found and counted (SimulationResult::timeStepSafety), unless
  // detectTunnelling is off. With continuousCollision on, each step with pairs at risk is
  // advanced to the earliest time of impact among them, the impulse of [36] applied there to
  // every pair at risk then within its impact distance (simultaneous impacts together), and
  // the rest of the step taken the same way (at most kMaxImpactsPerStep impact times a step),
  // then the usual end-of-step check runs. A step without risk is the same single step either
  // way, bit for bit.
  bool detectTunnelling = true;
  bool continuousCollision = false;
};

// Impact times the continuous check takes within one step before it completes it plainly.
inline constexpr int kMaxImpactsPerStep = 64;

// What the host saw of its time step's limits (docs/stability.md).
struct TimeStepSafetyStats {
  std::int64_t stepsAtRisk = 0;  // steps that began with at least one pair at risk
  std::int64_t pairsAtRisk = 0;  // pairs at risk, summed over steps
  double worstTravelRatio = 0.0;  // largest travel / thickness of a pair at risk
  // The first pair at risk: the start time of its step, the pair, and its travel and thickness.
  bool hasFirstRisk = false;
  double firstRiskTime = 0.0;
  BodyId firstRiskBodyA = 0, firstRiskBodyB = 0;
  double firstRiskTravel = 0.0, firstRiskThickness = 0.0;
  std::int64_t impactsResolved = 0;  // impulses applied by the continuous check
  std::int64_t impactLimitSteps = 0;  // steps that used up kMaxImpactsPerStep
  // The attitude integrator (core/host_integrator.h): the largest |w| dt of a step, and the
  // body-steps that would have needed more than kMaxSubsteps substeps (less accurate).
  double maxRotationPerStep = 0.0;
  std::int64_t substepLimitHits = 0;
};

// Callbacks of one run; every method is optional.
class SimulationObserver {
 public:
  virtual ~SimulationObserver() = default;
  // At t = 0 (the states as given, before any impulse), at every output time, and at the end.
  virtual void onOutput(double /*time*/, std::span<const BodyState> /*states*/) {}
  // After each collision check that found contacts.
  virtual void onCollisions(double /*time*/, const CollisionReport& /*report*/) {}
  virtual void onProgress(std::int64_t /*step*/, std::int64_t /*steps*/) {}
};

// System totals; energy is kinetic plus gravitational potential -m g.x, so that it is
// conserved under gravity when CR = 1.
struct SystemTotals {
  double energy = 0.0;
  double kineticEnergy = 0.0;
  Vec3 linearMomentum = Vec3::Zero();
  Vec3 angularMomentum = Vec3::Zero();  // about the inertial origin
};

SystemTotals systemTotals(const CollisionService& service, std::span<const BodyState> states,
                          const Vec3& gravity);
// One body's share of the totals (systemTotals sums these in body order).
SystemTotals bodyTotals(const BodyState& state, const MassProperties& mass, const Vec3& gravity);

struct SimulationResult {
  std::vector<BodyState> finalStates;
  std::int64_t steps = 0;
  std::int64_t impulses = 0;
  std::int64_t sweepLimitHits = 0;  // collision checks whose resolution loop hit its bound
  SystemTotals initial;
  SystemTotals final;
  HierarchyCounters counters;
  TimeStepSafetyStats timeStepSafety;
};

// A state became non-finite during the run (exit status 1 in the CLI).
struct SimulationError : std::runtime_error {
  SimulationError(const std::string& what, BodyId body_, double time_)
      : std::runtime_error(what), body(body_), time(time_) {}
  BodyId body;
  double time;
};

// Number of steps: duration / timeStep, rounded to the nearest integer when within 1e-9 of
// one (so 0.01 / 1e-5 is 1000 steps, not 1001), else rounded up.
std::int64_t stepCount(double duration, double timeStep);

// Throws std::invalid_argument for non-positive duration or time step, negative interval.
SimulationResult runSimulation(CollisionService& service, std::vector<BodyState> states,
                               const SimulationSettings& settings, SimulationObserver& observer);

}  // namespace scatter
