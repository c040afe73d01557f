// The JSON objects of the outputs: the `bodies` array shared by summary.json and
// `scatter collide`, system totals, hierarchy counters, and collide's whole answer as text
// (docs/interface.md, "Commands"). Each piece is an nlohmann::ordered_json, so keys keep the
// order written here, and dump() writes every double in round-trip form (io/number_format.h);
// the long arrays are written a piece at a time (PrettyObjectWriter).
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

#include "core/collision_service.h"
#include "core/simulation.h"
#include "io/scene.h"

namespace scatter::io {

using OrderedJson = nlohmann::ordered_json;

// Indented JSON text, with arrays of numbers, strings or booleans kept on one line
// ("position": [0.1, 0, 2.5]); every value is spelled by nlohmann's dump. Ends with a newline.
std::string prettyJson(const OrderedJson& value);

// A top-level object in prettyJson's layout, to the byte, written field by field into `out`,
// so that an array of 10^5 bodies or 10^6 contacts never exists as one document: each element
// is formed, written and dropped in turn. (As one ordered_json, 72,200 bodies' collide answer
// took about half of `scatter collide`'s 2 s, and 4.5 million contacts 9 GB.)
class PrettyObjectWriter {
 public:
  explicit PrettyObjectWriter(std::string& out);  // writes "{"
  void field(std::string_view key, const OrderedJson& value);
  // An array of `count` elements, element(i) forming the i-th (an object, as prettyJson lays
  // out an array that holds objects; an empty array is written "[]").
  template <class Element>
  void arrayField(std::string_view key, std::size_t count, Element element) {
    this->key(key);
    for (std::size_t i = 0; i < count; ++i) {
      beginArrayElement(i);
      writeArrayElement(element(i));
    }
    endArray(count);
  }
  void finish();  // "}" and the final newline

 private:
  void key(std::string_view name);
  void beginArrayElement(std::size_t index);
  void writeArrayElement(const OrderedJson& element);
  void endArray(std::size_t count);
  std::string& out_;
  int fields_ = 0;
};

OrderedJson vectorJson(const Vec3& v);
OrderedJson quaternionJson(const Quat& q);  // [w, x, y, z]

// One body's entry: name, position, orientation, velocity, angular_velocity (the contract),
// then geometry, model, spheres, the deviations that apply, mass.
OrderedJson bodyJson(const SceneBody& body, const BodyState& state);
// The "bodies" array, one bodyJson per body, in scene order.
void writeBodies(PrettyObjectWriter& out, const Scene& scene, std::span<const BodyState> states);

// Writes energy, kinetic_energy, linear_momentum and angular_momentum (about the inertial
// origin), each {"initial": ..., "final": ...}.
void writeTotals(PrettyObjectWriter& out, const SystemTotals& initial, const SystemTotals& final);

// {"broadphase": {"pairs_in", "pairs_passed"}, "relative_distance": ..., "orientation": ...,
//  "element": ...}
OrderedJson countersJson(const HierarchyCounters& counters);

// summary.json's "time_step_safety" (docs/interface.md): {"continuous_collision": bool,
// "steps_at_risk", "pairs_at_risk", "worst_travel_ratio", "first_risk": {"time", "body_a",
// "body_b", "travel", "thickness"} or null, "impacts_resolved", "impact_limit_steps",
// "max_rotation_per_step", "substep_limit_hits"}.
OrderedJson timeStepSafetyJson(const Scene& scene, const TimeStepSafetyStats& stats);

// The answer of `scatter collide` as prettyJson would lay it out: bodies after the impulses,
// one entry per contact found
// (body_a, body_b, point, normal, impulse = the sum of G applied to it over all sweeps, 0 when
// the pair was not approaching; then depth, touching_element_pairs, impulses_applied), the
// resolution loop's sweeps and whether it hit its bound, the totals before and after, and the
// hierarchy counters.
std::string collideText(const Scene& scene, const CollisionService& service,
                        std::span<const BodyState> before, std::span<const BodyState> after,
                        const CollisionReport& report);

}  // namespace scatter::io
