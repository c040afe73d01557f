#include "io/json_output.h"

namespace scatter::io {
namespace {

bool isFlatArray(const OrderedJson& v) {
  if (!v.is_array()) return false;
  for (const auto& e : v)
    if (e.is_structured()) return false;
  return true;
}

void writePretty(std::string& out, const OrderedJson& v, int indent) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  if (v.is_object() && !v.empty()) {
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : v.items()) {
      if (!first) out += ",\n";
      first = false;
      out += pad + OrderedJson(key).dump() + ": ";
      writePretty(out, value, indent + 2);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (v.is_array() && !v.empty() && !isFlatArray(v)) {
    out += "[\n";
    bool first = true;
    for (const auto& value : v) {
      if (!first) out += ",\n";
      first = false;
      out += pad;
      writePretty(out, value, indent + 2);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else if (v.is_array()) {
    out += "[";
    for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + v[k].dump();
    out += "]";
  } else {
    out += v.dump();
  }
}

}  // namespace

std::string prettyJson(const OrderedJson& value) {
  std::string out;
  writePretty(out, value, 0);
  out += "\n";
  return out;
}

OrderedJson vectorJson(const Vec3& v) { return OrderedJson::array({v.x(), v.y(), v.z()}); }

OrderedJson quaternionJson(const Quat& q) {
  return OrderedJson::array({q.w(), q.x(), q.y(), q.z()});
}

OrderedJson bodiesJson(const Scene& scene, std::span<const BodyState> states) {
  OrderedJson bodies = OrderedJson::array();
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const SceneBody& b = scene.bodies[i];
    const BodyState& s = states[i];
    OrderedJson j;
    j["name"] = b.name;
    j["position"] = vectorJson(s.positionInertial);
    j["orientation"] = quaternionJson(s.orientation);
    j["velocity"] = vectorJson(s.velocityInertial);
    j["angular_velocity"] = vectorJson(s.omegaBody);
    j["geometry"] = b.geometryType;
    // The element model that answered the body's pairs ("auto" resolved), so a reader knows
    // which of the spheres / deviation fields apply.
    if (!b.model.empty()) j["model"] = b.model;
    j["spheres"] = b.sphereCount;
    if (b.canalDeviation) j["canal_deviation"] = *b.canalDeviation;
    if (b.chainDeviation) j["chain_deviation"] = *b.chainDeviation;
    if (b.chainSideDeviation) j["chain_side_deviation"] = *b.chainSideDeviation;
    j["mass"] = b.mass.mass;
    bodies.push_back(std::move(j));
  }
  return bodies;
}

void addTotals(OrderedJson& out, const SystemTotals& initial, const SystemTotals& final) {
  out["energy"] = {{"initial", initial.energy}, {"final", final.energy}};
  out["kinetic_energy"] = {{"initial", initial.kineticEnergy}, {"final", final.kineticEnergy}};
  out["linear_momentum"] = {{"initial", vectorJson(initial.linearMomentum)},
                            {"final", vectorJson(final.linearMomentum)}};
  out["angular_momentum"] = {{"initial", vectorJson(initial.angularMomentum)},
                             {"final", vectorJson(final.angularMomentum)}};
}

OrderedJson countersJson(const HierarchyCounters& c) {
  auto stage = [](const StageCount& s) {
    return OrderedJson{{"pairs_in", s.pairsIn}, {"pairs_passed", s.pairsPassed}};
  };
  return {{"broadphase", stage(c.broadphase)},
          {"relative_distance", stage(c.relativeDistance)},
          {"orientation", stage(c.orientation)},
          {"element", stage(c.element)}};
}

OrderedJson timeStepSafetyJson(const Scene& scene, const TimeStepSafetyStats& stats) {
  OrderedJson out;
  out["continuous_collision"] = scene.continuousCollision;
  out["steps_at_risk"] = stats.stepsAtRisk;
  out["pairs_at_risk"] = stats.pairsAtRisk;
  out["worst_travel_ratio"] = stats.worstTravelRatio;
  if (stats.hasFirstRisk) {
    auto name = [&](BodyId id) {
      return id >= 0 && id < static_cast<int>(scene.bodies.size()) ? scene.bodies[id].name
                                                                   : std::to_string(id);
    };
    out["first_risk"] = {{"time", stats.firstRiskTime},
                         {"body_a", name(stats.firstRiskBodyA)},
                         {"body_b", name(stats.firstRiskBodyB)},
                         {"travel", stats.firstRiskTravel},
                         {"thickness", stats.firstRiskThickness}};
  } else {
    out["first_risk"] = nullptr;
  }
  out["impacts_resolved"] = stats.impactsResolved;
  out["impact_limit_steps"] = stats.impactLimitSteps;
  out["max_rotation_per_step"] = stats.maxRotationPerStep;
  out["substep_limit_hits"] = stats.substepLimitHits;
  return out;
}

OrderedJson collideJson(const Scene& scene, const CollisionService& service,
                        std::span<const BodyState> before, std::span<const BodyState> after,
                        const CollisionReport& report) {
  std::vector<double> total(report.contacts.size(), 0.0);
  std::vector<int> applied(report.contacts.size(), 0);
  for (const AppliedImpulse& imp : report.impulses) {
    total[imp.contactIndex] += imp.impulse;
    ++applied[imp.contactIndex];
  }
  OrderedJson contacts = OrderedJson::array();
  for (std::size_t k = 0; k < report.contacts.size(); ++k) {
    const Contact& c = report.contacts[k];
    contacts.push_back({{"body_a", scene.bodies[c.bodyA].name},
                        {"body_b", scene.bodies[c.bodyB].name},
                        {"point", vectorJson(c.pointInertial)},
                        {"normal", vectorJson(c.normalInertial)},
                        {"impulse", total[k]},
                        {"depth", c.depth},
                        {"touching_element_pairs", c.touchingElementPairs},
                        {"impulses_applied", applied[k]}});
  }
  OrderedJson out;
  out["scene"] = scene.name;
  out["bodies"] = bodiesJson(scene, after);
  out["contacts"] = std::move(contacts);
  out["impulses"] = report.impulses.size();
  out["sweeps"] = report.sweeps;
  out["sweep_limit_reached"] = report.sweepLimitReached;
  addTotals(out, systemTotals(service, before, scene.gravity),
            systemTotals(service, after, scene.gravity));
  out["hierarchy"] = countersJson(report.counters);
  return out;
}

}  // namespace scatter::io
