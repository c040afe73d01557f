#include "io/json_output.h"

#include <charconv>
#include <cmath>
#include <cstdint>

namespace scatter::io {
namespace {

bool isFlatArray(const OrderedJson& v) {
  if (!v.is_array()) return false;
  for (const auto& e : v)
    if (e.is_structured()) return false;
  return true;
}

// A string as dump() spells it: printable ASCII other than '"' and '\\' goes as it is, the
// rest through dump() (escapes, UTF-8).
void appendString(std::string& out, std::string_view text) {
  for (char c : text)
    if (c < 0x20 || c > 0x7e || c == '"' || c == '\\') {
      out += OrderedJson(text).dump();
      return;
    }
  out += '"';
  out += text;
  out += '"';
}

// A scalar as dump() spells it, appended in place: dump() returned a new string for each
// number, and the numbers are most of an output. A double goes through the Grisu2 that
// nlohmann's dump itself uses (shortest round trip, "1.0" for an integral value); the test
// compares the two over a million doubles.
void appendScalar(std::string& out, const OrderedJson& v) {
  char buffer[64];
  switch (v.type()) {
    case OrderedJson::value_t::number_float: {
      const double x = v.get<double>();
      if (!std::isfinite(x)) {
        out += "null";  // as dump() writes it
        return;
      }
      out.append(buffer, nlohmann::detail::to_chars(buffer, buffer + sizeof buffer, x));
      return;
    }
    case OrderedJson::value_t::number_integer:
      out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer,
                                       v.get<std::int64_t>()).ptr);
      return;
    case OrderedJson::value_t::number_unsigned:
      out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer,
                                       v.get<std::uint64_t>()).ptr);
      return;
    case OrderedJson::value_t::string:
      appendString(out, v.get_ref<const std::string&>());
      return;
    default:
      out += v.dump();  // null, booleans, and anything structured
  }
}

void newLineAndPad(std::string& out, int width) {
  out += '\n';
  out.append(static_cast<std::size_t>(width), ' ');
}

void writePretty(std::string& out, const OrderedJson& v, int indent) {
  if (v.is_object() && !v.empty()) {
    out += '{';
    bool first = true;
    for (const auto& [key, value] : v.items()) {
      if (!first) out += ',';
      first = false;
      newLineAndPad(out, indent + 2);
      appendString(out, key);
      out += ": ";
      writePretty(out, value, indent + 2);
    }
    newLineAndPad(out, indent);
    out += '}';
  } else if (v.is_array() && !v.empty() && !isFlatArray(v)) {
    out += '[';
    bool first = true;
    for (const auto& value : v) {
      if (!first) out += ',';
      first = false;
      newLineAndPad(out, indent + 2);
      writePretty(out, value, indent + 2);
    }
    newLineAndPad(out, indent);
    out += ']';
  } else if (v.is_array()) {
    out += '[';
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k) out += ", ";
      appendScalar(out, v[k]);
    }
    out += ']';
  } else {
    appendScalar(out, v);
  }
}

}  // namespace

std::string prettyJson(const OrderedJson& value) {
  std::string out;
  writePretty(out, value, 0);
  out += "\n";
  return out;
}

PrettyObjectWriter::PrettyObjectWriter(std::string& out) : out_(out) { out_ += "{"; }

void PrettyObjectWriter::key(std::string_view name) {
  out_ += fields_++ > 0 ? ",\n  " : "\n  ";
  appendString(out_, name);
  out_ += ": ";
}

void PrettyObjectWriter::field(std::string_view name, const OrderedJson& value) {
  key(name);
  writePretty(out_, value, 2);
}

void PrettyObjectWriter::beginArrayElement(std::size_t index) {
  out_ += index == 0 ? "[\n    " : ",\n    ";
}

void PrettyObjectWriter::writeArrayElement(const OrderedJson& element) {
  writePretty(out_, element, 4);
}

void PrettyObjectWriter::endArray(std::size_t count) { out_ += count == 0 ? "[]" : "\n  ]"; }

void PrettyObjectWriter::finish() { out_ += fields_ > 0 ? "\n}\n" : "}\n"; }

OrderedJson vectorJson(const Vec3& v) { return OrderedJson::array({v.x(), v.y(), v.z()}); }

OrderedJson quaternionJson(const Quat& q) {
  return OrderedJson::array({q.w(), q.x(), q.y(), q.z()});
}

OrderedJson bodyJson(const SceneBody& b, const BodyState& s) {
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
  return j;
}

void writeBodies(PrettyObjectWriter& out, const Scene& scene, std::span<const BodyState> states) {
  out.arrayField("bodies", scene.bodies.size(),
                 [&](std::size_t i) { return bodyJson(scene.bodies[i], states[i]); });
}

void writeTotals(PrettyObjectWriter& out, const SystemTotals& initial, const SystemTotals& final) {
  out.field("energy", {{"initial", initial.energy}, {"final", final.energy}});
  out.field("kinetic_energy",
            {{"initial", initial.kineticEnergy}, {"final", final.kineticEnergy}});
  out.field("linear_momentum", {{"initial", vectorJson(initial.linearMomentum)},
                                {"final", vectorJson(final.linearMomentum)}});
  out.field("angular_momentum", {{"initial", vectorJson(initial.angularMomentum)},
                                 {"final", vectorJson(final.angularMomentum)}});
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

std::string collideText(const Scene& scene, const CollisionService& service,
                        std::span<const BodyState> before, std::span<const BodyState> after,
                        const CollisionReport& report) {
  std::vector<double> total(report.contacts.size(), 0.0);
  std::vector<int> applied(report.contacts.size(), 0);
  for (const AppliedImpulse& imp : report.impulses) {
    total[imp.contactIndex] += imp.impulse;
    ++applied[imp.contactIndex];
  }
  std::string text;
  PrettyObjectWriter out(text);
  out.field("scene", scene.name);
  writeBodies(out, scene, after);
  out.arrayField("contacts", report.contacts.size(), [&](std::size_t k) {
    const Contact& c = report.contacts[k];
    return OrderedJson{{"body_a", scene.bodies[c.bodyA].name},
                       {"body_b", scene.bodies[c.bodyB].name},
                       {"point", vectorJson(c.pointInertial)},
                       {"normal", vectorJson(c.normalInertial)},
                       {"impulse", total[k]},
                       {"depth", c.depth},
                       {"touching_element_pairs", c.touchingElementPairs},
                       {"impulses_applied", applied[k]}};
  });
  out.field("impulses", report.impulses.size());
  out.field("sweeps", report.sweeps);
  out.field("sweep_limit_reached", report.sweepLimitReached);
  writeTotals(out, systemTotals(service, before, scene.gravity),
              systemTotals(service, after, scene.gravity));
  out.field("hierarchy", countersJson(report.counters));
  out.finish();
  return text;
}

}  // namespace scatter::io
