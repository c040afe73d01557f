// One scene per bad-input rule of docs/interface.md ("Errors"), each a valid base scene with a
// single defect, and the key (and body) its error message must name. Shared by
// tests/io/scene_reader_test.cpp (io::readScene throws InputError) and tests/apps/cli_test.cpp
// (the executable exits 2 with one line on stderr and writes nothing).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace scatter::testing {

// Three bodies, one of each geometry type and both ways of giving mass.
inline nlohmann::json baseScene() {
  return nlohmann::json::parse(R"({
    "name": "base",
    "duration": 0.002,
    "time_step": 1e-4,
    "gravity": [0, 0, -9.81],
    "restitution": 0.5,
    "output_interval": 1e-3,
    "bodies": [
      {"name": "a", "geometry": {"type": "sphere", "radius": 0.05},
       "mass": 1.0, "inertia": [0.001, 0.001, 0.001],
       "position": [0, 0, 0], "orientation": [1, 0, 0, 0],
       "velocity": [1, 0, 0], "angular_velocity": [0, 0, 0]},
      {"name": "b", "geometry": {"type": "sphere_chain", "spheres": [[-0.02, 0.01], [0.02, 0.015]]},
       "density": 1000, "position": [1, 0, 0]},
      {"name": "c", "geometry": {"type": "revolution", "spheres": 8,
                                 "profile": [[-0.05, 0.0], [-0.03, 0.01], [0.05, 0.01]]},
       "mass": 0.2, "inertia": [[1e-5, 0, 0], [0, 5e-5, 0], [0, 0, 5e-5]],
       "position": [2, 0, 0]}
    ]
  })");
}

struct BadScene {
  std::string label;
  std::string text;  // the scene file's contents
  std::string key;   // must appear in the message
  std::string body;  // must appear in the message when not empty
};

inline std::vector<BadScene> badScenes() {
  using Json = nlohmann::json;
  std::vector<BadScene> out;
  auto add = [&](std::string label, const std::function<void(Json&)>& change, std::string key,
                 std::string body = "") {
    Json scene = baseScene();
    change(scene);
    out.push_back({std::move(label), scene.dump(1), std::move(key), std::move(body)});
  };
  // Raw text, for what a json object cannot hold.
  auto addText = [&](std::string label, std::string text, std::string key, std::string body = "") {
    out.push_back({std::move(label), std::move(text), std::move(key), std::move(body)});
  };
  auto replaced = [](const Json& scene, const std::string& from, const std::string& to) {
    std::string text = scene.dump(1);
    text.replace(text.find(from), from.size(), to);
    return text;
  };

  // The file and its JSON.
  addText("parse_error", "{\n  \"duration\": 1,,\n}\n", "line 2");
  addText("empty_file", "", "JSON does not parse");
  addText("top_level_array", "[1, 2, 3]", "a scene must be a JSON object");
  {
    Json s = baseScene();
    s["bodies"][0]["mass"] = 12345.678;
    addText("infinite_mass", replaced(s, "12345.678", "1e999"), "bodies[0].mass");
    s = baseScene();
    s["extra"] = {{"deep", {1, 2, 12345.678}}};
    addText("infinite_unknown_key", replaced(s, "12345.678", "-1e999"), "extra.deep[2]");
    s = baseScene();
    s["bodies"][2]["geometry"]["profile"][1][1] = 12345.678;
    addText("infinite_profile", replaced(s, "12345.678", "1e400"),
            "bodies[2].geometry.profile[1][1]");
  }

  // Scene settings.
  add(
      "missing_duration", [](Json& s) { s.erase("duration"); }, "duration");
  add(
      "missing_time_step", [](Json& s) { s.erase("time_step"); }, "time_step");
  add(
      "mistyped_time_step", [](Json& s) { s["time_step"] = "fast"; }, "time_step");
  add(
      "zero_time_step", [](Json& s) { s["time_step"] = 0; }, "time_step");
  add(
      "negative_time_step", [](Json& s) { s["time_step"] = -1e-4; }, "time_step");
  add(
      "zero_duration", [](Json& s) { s["duration"] = 0.0; }, "duration");
  add(
      "negative_duration", [](Json& s) { s["duration"] = -1; }, "duration");
  add(
      "absurd_step_count", [](Json& s) { s["duration"] = 1e9, s["time_step"] = 1e-9; },
      "time_step");
  add(
      "restitution_above_one", [](Json& s) { s["restitution"] = 1.5; }, "restitution");
  add(
      "restitution_negative", [](Json& s) { s["restitution"] = -0.1; }, "restitution");
  add(
      "restitution_mistyped", [](Json& s) { s["restitution"] = true; }, "restitution");
  add(
      "gravity_short",
      [](Json& s) {
        s["gravity"] = {0, 0};
      },
      "gravity");
  add(
      "gravity_mistyped", [](Json& s) { s["gravity"][2] = "down"; }, "gravity[2]");
  add(
      "output_interval_negative", [](Json& s) { s["output_interval"] = -1; }, "output_interval");
  add(
      "name_mistyped", [](Json& s) { s["name"] = 7; }, "name");
  add(
      "bodies_missing", [](Json& s) { s.erase("bodies"); }, "bodies");
  add(
      "bodies_empty", [](Json& s) { s["bodies"] = Json::array(); }, "bodies");
  add(
      "bodies_mistyped", [](Json& s) { s["bodies"] = Json::object(); }, "bodies");
  add(
      "body_mistyped", [](Json& s) { s["bodies"][1] = 5; }, "bodies[1]");

  // Names.
  add(
      "body_name_missing", [](Json& s) { s["bodies"][1].erase("name"); }, "bodies[1].name");
  add(
      "body_name_empty", [](Json& s) { s["bodies"][1]["name"] = ""; }, "bodies[1].name");
  add(
      "body_name_comma", [](Json& s) { s["bodies"][1]["name"] = "b,1"; }, "bodies[1].name");
  add(
      "duplicate_body_names", [](Json& s) { s["bodies"][2]["name"] = "a"; }, "bodies[2].name", "a");

  // Geometry.
  add(
      "geometry_missing", [](Json& s) { s["bodies"][0].erase("geometry"); }, "bodies[0].geometry",
      "a");
  add(
      "geometry_type_missing", [](Json& s) { s["bodies"][0]["geometry"].erase("type"); },
      "bodies[0].geometry.type", "a");
  add(
      "geometry_type_unknown", [](Json& s) { s["bodies"][0]["geometry"]["type"] = "cube"; },
      "bodies[0].geometry.type", "a");
  add(
      "geometry_mesh",
      [](Json& s) {
        s["bodies"][0]["geometry"] = {{"type", "mesh"}, {"file", "x.stl"}, {"scale", 1}};
      },
      "bodies[0].geometry.file", "a");
  add(
      "mesh_open_with_density",
      [](Json& s) {
        s["bodies"][0]["geometry"] = {{"type", "mesh"},
                                      {"file", "/usr/share/assimp/models/STL/Wuson.stl"}};
        s["bodies"][0].erase("mass");
        s["bodies"][0].erase("inertia");
        s["bodies"][0]["density"] = 1000;
      },
      "bodies[0].density", "a");
  add(
      "mesh_model_unknown",
      [](Json& s) {
        s["bodies"][0]["geometry"] = {{"type", "mesh"},
                                      {"file", SCATTER_SOURCE_DIR "/meshes/submunition-coarse.stl"},
                                      {"model", "voxels"}};
      },
      "bodies[0].geometry.model", "a");
  add(
      "mesh_chain_of_finned_body",
      [](Json& s) {
        s["bodies"][0]["geometry"] = {{"type", "mesh"},
                                      {"file", SCATTER_SOURCE_DIR "/meshes/submunition-finned.stl"},
                                      {"model", "chain"},
                                      {"tolerance", 5e-4}};
      },
      "bodies[0].geometry.model", "a");
  add(
      "radius_zero", [](Json& s) { s["bodies"][0]["geometry"]["radius"] = 0; },
      "bodies[0].geometry.radius", "a");
  add(
      "radius_negative", [](Json& s) { s["bodies"][0]["geometry"]["radius"] = -0.05; },
      "bodies[0].geometry.radius", "a");
  add(
      "radius_mistyped", [](Json& s) { s["bodies"][0]["geometry"]["radius"] = "5 cm"; },
      "bodies[0].geometry.radius", "a");
  add(
      "chain_radius_negative", [](Json& s) { s["bodies"][1]["geometry"]["spheres"][1][1] = -0.01; },
      "bodies[1].geometry.spheres[1][1]", "b");
  add(
      "chain_empty", [](Json& s) { s["bodies"][1]["geometry"]["spheres"] = Json::array(); },
      "bodies[1].geometry.spheres", "b");
  add(
      "chain_pair_short", [](Json& s) { s["bodies"][1]["geometry"]["spheres"][0] = {0.1}; },
      "bodies[1].geometry.spheres[0]", "b");
  add(
      "profile_x_decreasing", [](Json& s) { s["bodies"][2]["geometry"]["profile"][2][0] = -0.04; },
      "bodies[2].geometry.profile[2][0]", "c");
  add(
      "profile_radius_negative",
      [](Json& s) { s["bodies"][2]["geometry"]["profile"][1][1] = -0.01; },
      "bodies[2].geometry.profile[1][1]", "c");
  add(
      "profile_one_point",
      [](Json& s) {
        s["bodies"][2]["geometry"]["profile"] = {{0.0, 0.01}};
      },
      "bodies[2].geometry.profile", "c");
  add(
      "revolution_spheres_and_tolerance",
      [](Json& s) { s["bodies"][2]["geometry"]["tolerance"] = 1e-3; }, "bodies[2].geometry.spheres",
      "c");
  add(
      "revolution_neither_spheres_nor_tolerance",
      [](Json& s) { s["bodies"][2]["geometry"].erase("spheres"); }, "bodies[2].geometry.spheres",
      "c");
  add(
      "revolution_spheres_zero", [](Json& s) { s["bodies"][2]["geometry"]["spheres"] = 0; },
      "bodies[2].geometry.spheres", "c");
  add(
      "revolution_spheres_fraction", [](Json& s) { s["bodies"][2]["geometry"]["spheres"] = 2.5; },
      "bodies[2].geometry.spheres", "c");
  add(
      "revolution_tolerance_negative",
      [](Json& s) {
        s["bodies"][2]["geometry"].erase("spheres");
        s["bodies"][2]["geometry"]["tolerance"] = -1e-3;
      },
      "bodies[2].geometry.tolerance", "c");
  // The profile's corner at x = -0.03 (a cone meeting a cylinder): spheres on the axis never
  // come within about 0.28 mm of it, whatever their number.
  add(
      "revolution_tolerance_unreachable",
      [](Json& s) {
        s["bodies"][2]["geometry"].erase("spheres");
        s["bodies"][2]["geometry"]["tolerance"] = 1e-6;
      },
      "bodies[2].geometry.tolerance", "c");

  // Mass and inertia.
  add(
      "mass_negative", [](Json& s) { s["bodies"][0]["mass"] = -1; }, "bodies[0].mass", "a");
  add(
      "mass_zero", [](Json& s) { s["bodies"][0]["mass"] = 0; }, "bodies[0].mass", "a");
  add(
      "mass_mistyped", [](Json& s) { s["bodies"][0]["mass"] = Json::array({1}); }, "bodies[0].mass",
      "a");
  add(
      "mass_missing", [](Json& s) { s["bodies"][0].erase("mass"); }, "bodies[0].mass", "a");
  add(
      "inertia_missing", [](Json& s) { s["bodies"][0].erase("inertia"); }, "bodies[0].inertia",
      "a");
  add(
      "mass_and_inertia_missing",
      [](Json& s) {
        s["bodies"][0].erase("mass");
        s["bodies"][0].erase("inertia");
      },
      "bodies[0].mass", "a");
  add(
      "mass_and_density", [](Json& s) { s["bodies"][1]["mass"] = 1.0; }, "bodies[1].density", "b");
  add(
      "density_negative", [](Json& s) { s["bodies"][1]["density"] = -1000; }, "bodies[1].density",
      "b");
  add(
      "density_zero", [](Json& s) { s["bodies"][1]["density"] = 0; }, "bodies[1].density", "b");
  add(
      "inertia_not_positive_definite",
      [](Json& s) {
        s["bodies"][0]["inertia"] = {1e-3, -1e-3, 1e-3};
      },
      "bodies[0].inertia", "a");
  add(
      "inertia_zero_moment",
      [](Json& s) {
        s["bodies"][0]["inertia"] = {1e-3, 0, 1e-3};
      },
      "bodies[0].inertia", "a");
  add(
      "inertia_triangle_inequality",
      [](Json& s) {
        s["bodies"][0]["inertia"] = {1e-3, 1e-3, 3e-3};
      },
      "bodies[0].inertia", "a");
  add(
      "inertia_not_symmetric",
      [](Json& s) {
        s["bodies"][2]["inertia"] = {{1e-5, 1e-6, 0}, {0, 5e-5, 0}, {0, 0, 5e-5}};
      },
      "bodies[2].inertia", "c");
  add(
      "inertia_wrong_shape",
      [](Json& s) {
        s["bodies"][0]["inertia"] = {1e-3, 1e-3};
      },
      "bodies[0].inertia", "a");
  add(
      "inertia_row_short",
      [](Json& s) {
        s["bodies"][2]["inertia"][1] = {0, 5e-5};
      },
      "bodies[2].inertia[1]", "c");

  // Pose and velocities.
  add(
      "quaternion_not_unit",
      [](Json& s) {
        s["bodies"][0]["orientation"] = {1, 0.1, 0, 0};
      },
      "bodies[0].orientation", "a");
  add(
      "quaternion_zero",
      [](Json& s) {
        s["bodies"][0]["orientation"] = {0, 0, 0, 0};
      },
      "bodies[0].orientation", "a");
  add(
      "quaternion_just_beyond_round_off",
      [](Json& s) {
        s["bodies"][0]["orientation"] = {1.0 + 1e-8, 0, 0, 0};
      },
      "bodies[0].orientation", "a");
  add(
      "quaternion_short",
      [](Json& s) {
        s["bodies"][0]["orientation"] = {1, 0, 0};
      },
      "bodies[0].orientation", "a");
  add(
      "position_mistyped", [](Json& s) { s["bodies"][0]["position"][1] = "0"; },
      "bodies[0].position[1]", "a");
  add(
      "velocity_long",
      [](Json& s) {
        s["bodies"][1]["velocity"] = {1, 2, 3, 4};
      },
      "bodies[1].velocity", "b");
  add(
      "angular_velocity_null", [](Json& s) { s["bodies"][2]["angular_velocity"] = nullptr; },
      "bodies[2].angular_velocity", "c");

  // Issue 4: element models "canal" and "auto", and the top-level tolerance.
  add(
      "scene_tolerance_zero", [](Json& s) { s["tolerance"] = 0; }, "tolerance");
  add(
      "scene_tolerance_negative", [](Json& s) { s["tolerance"] = -1e-4; }, "tolerance");
  add(
      "scene_tolerance_mistyped", [](Json& s) { s["tolerance"] = "1 mm"; }, "tolerance");
  add(
      "revolution_model_unknown", [](Json& s) { s["bodies"][2]["geometry"]["model"] = "nurbs"; },
      "bodies[2].geometry.model", "c");
  add(
      "revolution_model_mistyped", [](Json& s) { s["bodies"][2]["geometry"]["model"] = 2; },
      "bodies[2].geometry.model", "c");
  add(
      "revolution_canal_with_spheres",
      [](Json& s) { s["bodies"][2]["geometry"]["model"] = "canal"; },
      "bodies[2].geometry.spheres", "c");
  add(
      "revolution_canal_without_tolerance",
      [](Json& s) {
        s["bodies"][2]["geometry"].erase("spheres");
        s["bodies"][2]["geometry"]["model"] = "canal";
      },
      "bodies[2].geometry.tolerance", "c");
  add(
      "revolution_auto_without_tolerance",
      [](Json& s) {
        s["bodies"][2]["geometry"].erase("spheres");
        s["bodies"][2]["geometry"]["model"] = "auto";
      },
      "bodies[2].geometry.tolerance", "c");
  add(
      "revolution_canal_tolerance_negative",
      [](Json& s) {
        s["bodies"][2]["geometry"].erase("spheres");
        s["bodies"][2]["geometry"]["model"] = "canal";
        s["bodies"][2]["geometry"]["tolerance"] = -1e-4;
      },
      "bodies[2].geometry.tolerance", "c");
  // The profile's shoulder at x = -0.03 turns 27 degrees: every on-axis sphere family leaves
  // 2.8e-4 m of it, so 1e-6 is out of reach of the canal, and of auto.
  add(
      "revolution_canal_tolerance_below_corner_rounding",
      [](Json& s) {
        s["bodies"][2]["geometry"].erase("spheres");
        s["bodies"][2]["geometry"]["model"] = "canal";
        s["bodies"][2]["geometry"]["tolerance"] = 1e-6;
      },
      "bodies[2].geometry.tolerance", "c");
  add(
      "revolution_auto_scene_tolerance_below_corner_rounding",
      [](Json& s) {
        s["tolerance"] = 1e-6;
        s["bodies"][2]["geometry"].erase("spheres");
        s["bodies"][2]["geometry"]["model"] = "auto";
      },
      "tolerance", "c");
  add(
      "mesh_canal_of_finned_body",
      [](Json& s) {
        s["bodies"][0]["geometry"] = {{"type", "mesh"},
                                      {"file", SCATTER_SOURCE_DIR "/meshes/submunition-finned.stl"},
                                      {"model", "canal"},
                                      {"tolerance", 5e-4}};
      },
      "bodies[0].geometry.model", "a");
  add(
      "mesh_canal_without_tolerance",
      [](Json& s) {
        s["bodies"][0]["geometry"] = {{"type", "mesh"},
                                      {"file", SCATTER_SOURCE_DIR "/meshes/submunition-coarse.stl"},
                                      {"model", "canal"}};
      },
      "bodies[0].geometry.tolerance", "a");
  add(
      "mesh_model_mesh_with_tolerance",
      [](Json& s) {
        s["bodies"][0]["geometry"] = {{"type", "mesh"},
                                      {"file", SCATTER_SOURCE_DIR "/meshes/submunition-coarse.stl"},
                                      {"model", "mesh"},
                                      {"tolerance", 5e-4}};
      },
      "bodies[0].geometry.tolerance", "a");

  // Finite inputs whose totals at t = 0 are not: a body's kinetic energy, a spin's, a
  // potential energy far from the origin, and two bodies whose angular momenta about the
  // origin (1.44e308 each) are finite but not their sum.
  add(
      "kinetic_energy_overflows", [](Json& s) { s["bodies"][1]["velocity"] = {1e300, 0, 0}; },
      "bodies[1]", "b");
  add(
      "spin_energy_overflows",
      [](Json& s) { s["bodies"][2]["angular_velocity"] = {1e200, 1e200, 1e200}; }, "bodies[2]",
      "c");
  add(
      "potential_energy_overflows",
      [](Json& s) { s["bodies"][0]["position"] = {0, 0, 1e308}; }, "bodies[0]", "a");
  add(
      "total_angular_momentum_overflows",
      [](Json& s) {
        s["bodies"][0]["position"] = {1.2e154, 0, 0};
        s["bodies"][0]["velocity"] = {0, 1.2e154, 0};
        s["bodies"][2]["mass"] = 1.0;
        s["bodies"][2]["position"] = {-1.2e154, 0, 0};
        s["bodies"][2]["velocity"] = {0, -1.2e154, 0};
      },
      "bodies: their total");
  return out;
}

}  // namespace scatter::testing
