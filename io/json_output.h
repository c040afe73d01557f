// The JSON objects of the outputs: the `bodies` array shared by summary.json and
// `scatter collide`, system totals, hierarchy counters, and collide's whole answer
// (docs/interface.md, "Commands"). Built as nlohmann::ordered_json so keys keep the order
// written here; dump() writes every double in round-trip form (io/number_format.h).
#pragma once

#include <nlohmann/json.hpp>
#include <span>

#include "core/collision_service.h"
#include "core/simulation.h"
#include "io/scene.h"

namespace scatter::io {

using OrderedJson = nlohmann::ordered_json;

// Indented JSON text, with arrays of numbers, strings or booleans kept on one line
// ("position": [0.1, 0, 2.5]); every value is spelled by nlohmann's dump. Ends with a newline.
std::string prettyJson(const OrderedJson& value);

OrderedJson vectorJson(const Vec3& v);
OrderedJson quaternionJson(const Quat& q);  // [w, x, y, z]

// One entry per body: name, position, orientation, velocity, angular_velocity (the contract),
// then geometry, spheres, chain_deviation and chain_side_deviation (revolution bodies), mass.
OrderedJson bodiesJson(const Scene& scene, std::span<const BodyState> states);

// Adds energy, kinetic_energy, linear_momentum and angular_momentum (about the inertial
// origin), each {"initial": ..., "final": ...}, to `out`.
void addTotals(OrderedJson& out, const SystemTotals& initial, const SystemTotals& final);

// {"broadphase": {"pairs_in", "pairs_passed"}, "relative_distance": ..., "orientation": ...,
//  "element": ...}
OrderedJson countersJson(const HierarchyCounters& counters);

// summary.json's "time_step_safety" (docs/interface.md): {"continuous_collision": bool,
// "steps_at_risk", "pairs_at_risk", "worst_travel_ratio", "first_risk": {"time", "body_a",
// "body_b", "travel", "thickness"} or null, "impacts_resolved", "impact_limit_steps",
// "max_rotation_per_step", "substep_limit_hits"}.
OrderedJson timeStepSafetyJson(const Scene& scene, const TimeStepSafetyStats& stats);

// The answer of `scatter collide`: bodies after the impulses, one entry per contact found
// (body_a, body_b, point, normal, impulse = the sum of G applied to it over all sweeps, 0 when
// the pair was not approaching; then depth, touching_element_pairs, impulses_applied), the
// resolution loop's sweeps and whether it hit its bound, the totals before and after, and the
// hierarchy counters.
OrderedJson collideJson(const Scene& scene, const CollisionService& service,
                        std::span<const BodyState> before, std::span<const BodyState> after,
                        const CollisionReport& report);

}  // namespace scatter::io
