#include "core/simulation.h"

#include <cmath>
#include <string>

#include "core/host_integrator.h"

namespace scatter {

SystemTotals systemTotals(const CollisionService& service, std::span<const BodyState> states,
                          const Vec3& gravity) {
  SystemTotals t;
  for (int i = 0; i < service.bodyCount(); ++i) {
    const MassProperties& m = service.massProperties(i);
    const double kinetic = kineticEnergy(states[i], m);
    t.kineticEnergy += kinetic;
    t.energy += kinetic - m.mass * gravity.dot(states[i].positionInertial);
    t.linearMomentum += m.mass * states[i].velocityInertial;
    t.angularMomentum += angularMomentumAboutOrigin(states[i], m);
  }
  return t;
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

  auto check = [&](double time) {
    CollisionReport report = service.collide(states);
    result.impulses += static_cast<std::int64_t>(report.impulses.size());
    if (report.sweepLimitReached) ++result.sweepLimitHits;
    result.counters += report.counters;
    if (!report.contacts.empty()) observer.onCollisions(time, report);
    checkFinite(states, time);
  };
  check(0.0);

  const double interval = settings.outputInterval;
  double nextOutput = interval;
  for (std::int64_t step = 1; step <= result.steps; ++step) {
    const double time = static_cast<double>(step) * settings.timeStep;
    for (int i = 0; i < service.bodyCount(); ++i)
      integrateBody(states[i], service.massProperties(i), settings.gravity, settings.timeStep);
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
