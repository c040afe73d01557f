#include "core/simulation.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>

#include "core/host_integrator.h"
#include "core/impulse.h"
#include "core/time_step_safety.h"

namespace scatter {

SystemTotals systemTotals(const CollisionService& service, std::span<const BodyState> states,
                          const Vec3& gravity) {
  SystemTotals t;
  for (int i = 0; i < service.bodyCount(); ++i) {
    const SystemTotals b = bodyTotals(states[i], service.massProperties(i), gravity);
    t.kineticEnergy += b.kineticEnergy;
    t.energy += b.energy;
    t.linearMomentum += b.linearMomentum;
    t.angularMomentum += b.angularMomentum;
  }
  return t;
}

SystemTotals bodyTotals(const BodyState& state, const MassProperties& mass, const Vec3& gravity) {
  SystemTotals b;
  b.kineticEnergy = kineticEnergy(state, mass);
  b.energy = b.kineticEnergy - mass.mass * gravity.dot(state.positionInertial);
  b.linearMomentum = mass.mass * state.velocityInertial;
  b.angularMomentum = angularMomentumAboutOrigin(state, mass);
  return b;
}

std::int64_t stepCount(double duration, double timeStep) {
  const double ratio = duration / timeStep;
  const double nearest = std::round(ratio);
  if (std::abs(ratio - nearest) <= 1e-9 * std::max(1.0, nearest))
    return static_cast<std::int64_t>(nearest);
  return static_cast<std::int64_t>(std::ceil(ratio));
}

namespace {

void checkFinite(std::span<const BodyState> states, double time) {
  for (std::size_t i = 0; i < states.size(); ++i) {
    const BodyState& s = states[i];
    if (!s.positionInertial.allFinite() || !s.orientation.coeffs().allFinite() ||
        !s.velocityInertial.allFinite() || !s.omegaBody.allFinite())
      throw SimulationError("state became non-finite", static_cast<BodyId>(i), time);
  }
}

// Every body by h, noting the attitude integrator's limits. On the service's threads, in the
// blocks of its bounding-sphere pass (CollisionService::parallelForBodies), so that each state
// is in the cache of the thread that reads it next; a step of 72,200 spheres integrated on one
// thread took 7 ms against the collision check's 1.2 (docs/performance.md, the collision
// share). Each body's integration is its own, and the limits are a maximum and a count: the
// same for any thread count.
void advanceAll(const CollisionService& service, std::vector<BodyState>& states, const Vec3& gravity,
                double h, TimeStepSafetyStats& stats) {
  std::mutex merge;
  service.parallelForBodies([&](int begin, int end) {
    double maxRotation = 0.0;
    std::int64_t limitHits = 0;
    for (int i = begin; i < end; ++i) {
      maxRotation = std::max(maxRotation, states[i].omegaBody.norm() * h);
      if (integrateBody(states[i], service.massProperties(i), gravity, h).substepLimitReached)
        ++limitHits;
    }
    const std::lock_guard lock(merge);
    stats.maxRotationPerStep = std::max(stats.maxRotationPerStep, maxRotation);
    stats.substepLimitHits += limitHits;
  });
}

void noteRisks(const std::vector<TunnellingRisk>& risks, double stepStart, TimeStepSafetyStats& stats) {
  if (risks.empty()) return;
  ++stats.stepsAtRisk;
  stats.pairsAtRisk += static_cast<std::int64_t>(risks.size());
  for (const TunnellingRisk& r : risks) {
    stats.worstTravelRatio = std::max(stats.worstTravelRatio, r.travel / r.thickness);
    if (!stats.hasFirstRisk) {
      stats.hasFirstRisk = true;
      stats.firstRiskTime = stepStart;
      stats.firstRiskBodyA = r.bodyA;
      stats.firstRiskBodyB = r.bodyB;
      stats.firstRiskTravel = r.travel;
      stats.firstRiskThickness = r.thickness;
    }
  }
}

// Applies [36] to every pair of `risks` that is within its impact distance now and
// approaching, in the list's order (by body ids), reporting them as one check at `time`.
void resolveImpactsNow(CollisionService& service, std::vector<BodyState>& states,
                       const std::vector<TunnellingRisk>& risks, double time,
                       SimulationResult& result, SimulationObserver& observer) {
  CollisionReport report;
  for (const TunnellingRisk& r : risks) {
    const Separation now = bodySeparation(service, r.bodyA, r.bodyB, states[r.bodyA], states[r.bodyB]);
    if (!(now.distance <= impactDistance(service, r.bodyA, r.bodyB))) continue;
    const Contact& c = now.contact;
    const ContactImpulse applied = resolveContactWithLever(
        states[c.bodyA], states[c.bodyB], service.contactLeverOf(c, states), c.normalInertial,
        service.settings().restitution);
    if (!applied.applied) continue;
    report.impulses.push_back({static_cast<int>(report.contacts.size()), c.bodyA, c.bodyB,
                               applied.approachSpeed, applied.impulse, 0});
    report.contacts.push_back(c);
  }
  if (report.impulses.empty()) return;
  report.sweeps = 1;
  result.impulses += static_cast<std::int64_t>(report.impulses.size());
  result.timeStepSafety.impactsResolved += static_cast<std::int64_t>(report.impulses.size());
  observer.onCollisions(time, report);
}

// The continuous check over one step (SimulationSettings::continuousCollision): pairs at risk
// already within their impact distance are resolved at once; then everything is advanced to
// the earliest time of impact among the pairs at risk, every pair at risk then within its
// impact distance gets [36] (simultaneous impacts in one pass), the risks of what is left of
// the step are found again, and so on; at most kMaxImpactsPerStep such times a step, then the
// step is finished plainly.
void stepWithImpacts(CollisionService& service, std::vector<BodyState>& states,
                     const SimulationSettings& settings, double stepStart,
                     std::vector<TunnellingRisk> risks, SimulationResult& result,
                     SimulationObserver& observer) {
  const double dt = settings.timeStep;
  double elapsed = 0.0;
  resolveImpactsNow(service, states, risks, stepStart, result, observer);
  int impacts = 0;
  for (; impacts < kMaxImpactsPerStep; ++impacts) {
    const double remaining = dt - elapsed;
    if (!(remaining > 0.0) || risks.empty()) break;
    std::optional<double> first;
    for (const TunnellingRisk& r : risks) {
      const auto impact = timeOfImpact(service, r.bodyA, r.bodyB, states[r.bodyA], states[r.bodyB],
                                       remaining, settings.gravity);
      if (impact && (!first || impact->time < *first)) first = impact->time;
    }
    if (!first) break;
    advanceAll(service, states, settings.gravity, *first, result.timeStepSafety);
    elapsed += *first;
    resolveImpactsNow(service, states, risks, stepStart + elapsed, result, observer);
    if (dt - elapsed > 0.0) risks = tunnellingRisks(service, states, dt - elapsed);
  }
  if (impacts == kMaxImpactsPerStep) ++result.timeStepSafety.impactLimitSteps;
  if (dt - elapsed > 0.0) advanceAll(service, states, settings.gravity, dt - elapsed, result.timeStepSafety);
}

}  // namespace

SimulationResult runSimulation(CollisionService& service, std::vector<BodyState> states,
                               const SimulationSettings& settings, SimulationObserver& observer) {
  if (!(settings.duration > 0.0)) throw std::invalid_argument("duration must be positive");
  if (!(settings.timeStep > 0.0)) throw std::invalid_argument("time_step must be positive");
  if (!(settings.outputInterval >= 0.0))
    throw std::invalid_argument("output_interval must not be negative");
  if (static_cast<int>(states.size()) != service.bodyCount())
    throw std::invalid_argument("one state per registered body expected");

  SimulationResult result;
  result.steps = stepCount(settings.duration, settings.timeStep);
  result.initial = systemTotals(service, states, settings.gravity);
  observer.onOutput(0.0, states);

  CollisionReport report;  // one for every step: its arrays stay allocated
  auto check = [&](double time) {
    service.collide(states, report);
    result.impulses += static_cast<std::int64_t>(report.impulses.size());
    if (report.sweepLimitReached) ++result.sweepLimitHits;
    result.counters += report.counters;
    if (!report.contacts.empty()) observer.onCollisions(time, report);
    checkFinite(states, time);
  };
  check(0.0);

  // An interval no longer than the step means every step, as 0 does: a step is the finest
  // output there is. (Counting such an interval up to each step's time took one addition per
  // interval passed: 10^6 a step for 1e-12 s against 1e-6 s steps, and for far shorter ones
  // the sum no longer moved, and the loop never ended.)
  const double interval =
      settings.outputInterval <= settings.timeStep ? 0.0 : settings.outputInterval;
  double nextOutput = interval;
  for (std::int64_t step = 1; step <= result.steps; ++step) {
    const double time = static_cast<double>(step) * settings.timeStep;
    const double stepStart = static_cast<double>(step - 1) * settings.timeStep;
    std::vector<TunnellingRisk> risks;
    if (settings.detectTunnelling || settings.continuousCollision)
      risks = tunnellingRisks(service, states, settings.timeStep);
    noteRisks(risks, stepStart, result.timeStepSafety);
    if (settings.continuousCollision && !risks.empty()) {
      stepWithImpacts(service, states, settings, stepStart, std::move(risks), result, observer);
    } else {
      advanceAll(service, states, settings.gravity, settings.timeStep, result.timeStepSafety);
    }
    checkFinite(states, time);
    check(time);
    const bool last = step == result.steps;
    if (interval == 0.0 || time >= nextOutput - 1e-9 * settings.timeStep || last) {
      observer.onOutput(time, states);
      while (interval > 0.0 && nextOutput <= time + 1e-9 * settings.timeStep) nextOutput += interval;
    }
    observer.onProgress(step, result.steps);
  }
  result.final = systemTotals(service, states, settings.gravity);
  result.finalStates = std::move(states);
  return result;
}

}  // namespace scatter
