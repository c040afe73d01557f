// io::readScene: every bad-input rule of docs/interface.md gives an InputError naming the file,
// the key and the body; good scenes parse with the contract's defaults; density gives the mass
// properties of the geometry and moves the body origin to the centroid.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>
#include <nlohmann/json.hpp>

#include "geometry/revolution_profile.h"
#include "io/scene.h"
#include "tests/io/bad_scenes.h"

namespace scatter::io {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

class SceneReader : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scatter_scene_reader_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& text, const std::string& name = "scene.json") {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  Scene read(const Json& scene) { return readScene(write(scene.dump())); }

  fs::path dir_;
};

TEST_F(SceneReader, EveryBadInputRuleNamesFileKeyAndBody) {
  const auto cases = scatter::testing::badScenes();
  ASSERT_GT(cases.size(), 50u);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.label);
    const fs::path file = write(c.text, c.label + ".json");
    try {
      readScene(file);
      ADD_FAILURE() << "no InputError for " << c.label;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(file.string()), std::string::npos) << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << what;
      if (!c.body.empty())
        EXPECT_NE(what.find("(body \"" + c.body + "\")"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      EXPECT_FALSE(e.problem().empty());
    }
  }
}

TEST_F(SceneReader, MissingFileAndDirectory) {
  const fs::path missing = dir_ / "nope.json";
  try {
    readScene(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  try {
    readScene(dir_);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

// A device that never ends is refused once the read passes the cap (512 MiB, room for a
// 10^6-body scene of 176 MB), not read until memory runs out.
TEST_F(SceneReader, ADeviceThatNeverEndsIsRefusedAtTheCap) {
  if (!std::filesystem::exists("/dev/zero")) GTEST_SKIP() << "no /dev/zero";
  try {
    readScene("/dev/zero");
    FAIL() << "read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("larger than 512 MiB"), std::string::npos) << e.what();
  }
}

TEST_F(SceneReader, ParseErrorGivesLineAndColumn) {
  try {
    readScene(write("{\n \"duration\": 1,\n \"time_step\": tru\n}"));
    FAIL();
  } catch (const InputError& e) {
    // Where the bad token "tru" begins (nlohmann says where it stopped reading: line 4).
    EXPECT_NE(std::string(e.what()).find("line 3, column 15:"), std::string::npos) << e.what();
    EXPECT_EQ(e.key(), "time_step");
  }
  // Each kind of failing token at its own first byte: a structural character, a literal, a
  // string, a number, an invalid literal broken by a delimiter or by a letter, the end of
  // input. (nlohmann's token text runs from the last string or number, so its length alone
  // pointed at "a" in all but two of these.)
  const std::pair<const char*, const char*> cases[] = {
      {R"({"a": [1, 2})", "column 12:"},     // '}' where ']' belongs
      {R"({"a": [1,, 2]})", "column 10:"},   // the second ','
      {R"({"a" true})", "column 6:"},        // a literal where ':' belongs
      {R"({"a" 1})", "column 6:"},           // a number where ':' belongs
      {R"({"a": 1 "b": 2})", "column 9:"},   // a string where ',' belongs
      {R"({"a": [1, tru]})", "column 11:"},  // an invalid literal, broken by ']'
      {R"({"a": trux})", "column 7:"},       // broken by a letter
      {R"({"a": 1.x})", "column 7:"},        // an invalid number
      {R"({"a": [1, 2)", "column 12:"},      // the end of input, one past the last byte
  };
  // An unclosed nest of 10^5 arrays: still one short line, with both ends of the path.
  try {
    readScene(write(R"({"duration": 1, "bodies": )" + std::string(100000, '[')));
    ADD_FAILURE() << "parsed";
  } catch (const InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 400u);
    EXPECT_EQ(e.key().rfind("bodies[0][0]", 0), 0u) << e.key();
    EXPECT_NE(e.key().find("..."), std::string::npos) << e.key();
  }
  for (const auto& [text, where] : cases) {
    try {
      readScene(write(text));
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("line 1, ") + where), std::string::npos)
          << text << ": " << e.what();
    }
  }
  // An overflowing number has no position in nlohmann's message; the reader finds it.
  try {
    readScene(write("{\"duration\": 1,\n\"time_step\": 1e-3,\n  \"gravity\": [0, 0, 1e999]}"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "gravity[2]");
    EXPECT_NE(std::string(e.what()).find("line 3, column 21"), std::string::npos) << e.what();
  }
}

TEST_F(SceneReader, GoodSceneParsesWithValuesAndDefaults) {
  const Scene s = read(scatter::testing::baseScene());
  EXPECT_EQ(s.name, "base");
  EXPECT_EQ(s.duration, 0.002);
  EXPECT_EQ(s.timeStep, 1e-4);
  EXPECT_EQ(s.gravity, Vec3(0, 0, -9.81));
  EXPECT_EQ(s.restitution, 0.5);
  EXPECT_EQ(s.outputInterval, 1e-3);
  ASSERT_EQ(s.bodies.size(), 3u);
  EXPECT_EQ(s.bodies[0].name, "a");
  EXPECT_EQ(s.bodies[0].geometryType, "sphere");
  EXPECT_EQ(s.bodies[0].mass.mass, 1.0);
  EXPECT_EQ(s.bodies[0].mass.inertiaBody, Mat3(Vec3(0.001, 0.001, 0.001).asDiagonal()));
  EXPECT_EQ(s.bodies[0].initial.velocityInertial, Vec3(1, 0, 0));
  EXPECT_TRUE(s.bodies[0].shape->isCentredSphere);
  EXPECT_EQ(s.bodies[1].shape->chain.size(), 2);
  EXPECT_EQ(s.bodies[1].initial.positionInertial, Vec3(1, 0, 0));
  EXPECT_EQ(s.bodies[2].geometryType, "revolution");
  EXPECT_EQ(s.bodies[2].sphereCount, 8);
  ASSERT_TRUE(s.bodies[2].chainDeviation.has_value());
  EXPECT_GT(*s.bodies[2].chainDeviation, 0.0);
  EXPECT_EQ(s.bodies[2].mass.inertiaBody(1, 1), 5e-5);
  // Explicit mass: the profile's x values are relative to the c.g. as given.
  EXPECT_EQ(s.bodies[2].originShiftX, 0.0);
  EXPECT_LT(s.bodies[2].shape->chain.x.front(), -0.04);
  EXPECT_FALSE(s.bodies[1].chainDeviation.has_value());

  Json minimal = Json::parse(R"({"duration": 1, "time_step": 0.1, "bodies": [
      {"name": "x", "geometry": {"type": "sphere", "radius": 1}, "mass": 1, "inertia": [1, 1, 1]}]})");
  const Scene m = read(minimal);
  EXPECT_EQ(m.name, "scene");  // the file's stem
  EXPECT_EQ(m.gravity, Vec3::Zero());
  EXPECT_EQ(m.restitution, 1.0);
  EXPECT_EQ(m.outputInterval, 0.0);
  const BodyState& b = m.bodies[0].initial;
  EXPECT_EQ(b.positionInertial, Vec3::Zero());
  EXPECT_EQ(b.orientation.coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(b.velocityInertial, Vec3::Zero());
  EXPECT_EQ(b.omegaBody, Vec3::Zero());
}

TEST_F(SceneReader, RegistersBodiesInSceneOrder) {
  const Scene s = read(scatter::testing::baseScene());
  CollisionService service;
  registerBodies(s, service);
  ASSERT_EQ(service.bodyCount(), 3);
  EXPECT_EQ(service.massProperties(2).mass, 0.2);
  EXPECT_EQ(initialStates(s)[1].positionInertial, Vec3(1, 0, 0));
}

TEST_F(SceneReader, UnknownKeysAreIgnored) {
  Json scene = scatter::testing::baseScene();
  scene["comment"] = "extend, never break";
  scene["bodies"][0]["colour"] = {{"r", 1}};
  scene["bodies"][0]["geometry"]["finish"] = "matte";
  EXPECT_EQ(read(scene).bodies.size(), 3u);
}

TEST_F(SceneReader, QuaternionWithinRoundOffIsNormalised) {
  Json scene = scatter::testing::baseScene();
  const double c = std::sqrt(0.5) * (1.0 + 5e-10);
  scene["bodies"][0]["orientation"] = {c, 0, c, 0};
  const Quat q = read(scene).bodies[0].initial.orientation;
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  EXPECT_NEAR(q.w(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q.y(), std::sqrt(0.5), 1e-15);
}

TEST_F(SceneReader, FullInertiaMatrixIsAccepted) {
  Json scene = scatter::testing::baseScene();
  scene["bodies"][0]["inertia"] = {{2e-3, 1e-4, 0}, {1e-4, 2e-3, 0}, {0, 0, 3e-3}};
  const Mat3 I = read(scene).bodies[0].mass.inertiaBody;
  EXPECT_EQ(I(0, 1), 1e-4);
  EXPECT_EQ(I(1, 0), 1e-4);
  EXPECT_EQ(I(2, 2), 3e-3);
}

TEST_F(SceneReader, DensitySphereUsesExactFormulas) {
  Json scene = scatter::testing::baseScene();
  Json& a = scene["bodies"][0];
  a.erase("mass");
  a.erase("inertia");
  a["density"] = 7800.0;
  const SceneBody b = read(scene).bodies[0];
  const double r = 0.05, m = 7800.0 * 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(b.mass.mass, m, 1e-13 * m);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(b.mass.inertiaBody(k, k), 0.4 * m * r * r, 1e-13 * m * r * r);
  EXPECT_EQ(b.originShiftX, 0.0);
}

TEST_F(SceneReader, DensityChainIsTheUnionOfItsSpheresAboutItsCentroid) {
  // Two equal spheres of radius r, centres d apart: two balls less the lens they share,
  // V = 2 (4/3) pi r^3 - pi (4r + d)(2r - d)^2 / 12. Placed off the origin, the chain is
  // moved so its centroid (the middle) is the body origin.
  Json scene = scatter::testing::baseScene();
  const double r = 0.01, d = 0.012, rho = 2000.0;
  scene["bodies"][1]["geometry"]["spheres"] = {{0.3, r}, {0.3 + d, r}};
  scene["bodies"][1]["density"] = rho;
  const SceneBody b = read(scene).bodies[1];
  const double volume =
      2.0 * 4.0 / 3.0 * kPi * r * r * r - kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
  EXPECT_NEAR(b.mass.mass, rho * volume, 1e-11 * rho * volume);
  EXPECT_NEAR(b.originShiftX, -(0.3 + d / 2), 1e-12);
  EXPECT_NEAR(b.shape->chain.x[0], -d / 2, 1e-12);
  EXPECT_NEAR(b.shape->chain.x[1], d / 2, 1e-12);
  // One sphere alone is a sphere, wherever the file put it.
  scene["bodies"][1]["geometry"]["spheres"] = {{0.25, r}};
  const SceneBody one = read(scene).bodies[1];
  const double m = rho * 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(one.mass.mass, m, 1e-11 * m);
  EXPECT_NEAR(one.mass.inertiaBody(1, 1), 0.4 * m * r * r, 1e-11 * m * r * r);
  EXPECT_NEAR(one.shape->chain.x[0], 0.0, 1e-15);
}

TEST_F(SceneReader, DensityRevolutionUsesTheTrueProfile) {
  // A cylinder R = 0.02, L = 0.1 from x = 0 to 0.1: m = rho pi R^2 L, Ixx = m R^2 / 2,
  // Iyy = m (3 R^2 + L^2) / 12 about the centroid at x = 0.05, which becomes the origin.
  Json scene = scatter::testing::baseScene();
  const double R = 0.02, L = 0.1, rho = 2700.0;
  Json& c = scene["bodies"][2];
  c.erase("mass");
  c.erase("inertia");
  c["density"] = rho;
  c["geometry"] = {{"type", "revolution"}, {"spheres", 20}, {"profile", {{0.0, R}, {L, R}}}};
  const SceneBody b = read(scene).bodies[2];
  const double m = rho * kPi * R * R * L;
  EXPECT_NEAR(b.mass.mass, m, 1e-12 * m);
  EXPECT_NEAR(b.mass.inertiaBody(0, 0), 0.5 * m * R * R, 1e-12 * m * R * R);
  EXPECT_NEAR(b.mass.inertiaBody(1, 1), m * (3 * R * R + L * L) / 12.0, 1e-12 * m * L * L);
  EXPECT_NEAR(b.mass.inertiaBody(2, 2), b.mass.inertiaBody(1, 1), 1e-18);
  EXPECT_NEAR(b.originShiftX, -L / 2, 1e-15);
  EXPECT_NEAR(b.shape->chain.x.front(), -b.shape->chain.x.back(), 1e-15);  // symmetric about 0
  EXPECT_EQ(b.sphereCount, 20);

  // A cone, base radius R at x = 0 to the tip at x = H: m = rho pi R^2 H / 3, centroid H / 4.
  const double H = 0.08;
  c["geometry"]["profile"] = {{0.0, R}, {H, 0.0}};
  const SceneBody cone = read(scene).bodies[2];
  const double mc = rho * kPi * R * R * H / 3.0;
  EXPECT_NEAR(cone.mass.mass, mc, 1e-12 * mc);
  EXPECT_NEAR(cone.originShiftX, -H / 4, 1e-15);
  EXPECT_NEAR(cone.mass.inertiaBody(0, 0), 0.3 * mc * R * R, 1e-12 * mc * R * R);
}

TEST_F(SceneReader, RevolutionToToleranceMeetsIt) {
  // The corners at x = -0.03 and 0.03 keep every chain about 0.28 mm from the surface (see
  // bad_scenes.h); 1 mm is met.
  Json scene = scatter::testing::baseScene();
  Json& g = scene["bodies"][2]["geometry"];
  g.erase("spheres");
  g["tolerance"] = 1e-3;
  g["profile"] = {{-0.05, 0.0}, {-0.03, 0.01}, {0.03, 0.01}, {0.05, 0.0}};
  const SceneBody b = read(scene).bodies[2];
  ASSERT_TRUE(b.chainDeviation.has_value());
  ASSERT_TRUE(b.chainSideDeviation.has_value());
  EXPECT_LE(*b.chainSideDeviation, 1e-3);
  EXPECT_EQ(*b.chainDeviation, *b.chainSideDeviation);  // pointed ends: no end zones
  EXPECT_EQ(b.sphereCount, b.shape->chain.size());
  // The same rule as geometry's own search: the fewest spheres that meet it.
  RevolutionProfile p{{{-0.05, 0.0}, {-0.03, 0.01}, {0.03, 0.01}, {0.05, 0.0}}};
  EXPECT_EQ(b.sphereCount, chainFromProfileTolerance(p, 1e-3).chain.size());
  EXPECT_GT(chainFromProfile(p, b.sphereCount - 1).sideDeviation, 1e-3);
}

// A 0.1 m x 0.01 m capsule as a profile: hemispherical ends sampled at 16 points each (the
// canal takes them as arcs), no corner, so the canal meets any tolerance above its sampling.
Json capsuleProfile() {
  Json p = Json::array();
  for (int k = 0; k <= 16; ++k) {
    const double a = kPi / 2 * (1.0 - k / 16.0);  // from the tip (angle pi/2) to the side
    p.push_back({-0.04 - 0.01 * std::sin(a), 0.01 * std::cos(a)});
  }
  for (int k = 0; k <= 16; ++k) {
    const double a = kPi / 2 * k / 16.0;
    p.push_back({0.04 + 0.01 * std::sin(a), 0.01 * std::cos(a)});
  }
  p[0][1] = 0.0;
  p[p.size() - 1][1] = 0.0;
  return p;
}

TEST_F(SceneReader, RevolutionAsCanalMeetsItsTolerance) {
  Json scene = scatter::testing::baseScene();
  Json& g = scene["bodies"][2]["geometry"];
  g.erase("spheres");
  g["model"] = "canal";
  g["tolerance"] = 5e-4;
  const SceneBody b = read(scene).bodies[2];
  EXPECT_EQ(b.model, "canal");
  ASSERT_EQ(b.shape->model, ElementModel::kCanal);
  ASSERT_TRUE(b.canalDeviation.has_value());
  EXPECT_LE(*b.canalDeviation, 5e-4);
  // The shoulder's rounding, rho (1/cos(theta/2) - 1) with theta = atan(1/2), rho the sphere
  // touching both sides (0.01 cos... within 1% of 0.01): the canal's deviation is that.
  EXPECT_NEAR(*b.canalDeviation, 0.01 * (1 / std::cos(0.5 * std::atan(0.5)) - 1), 2e-5);
  EXPECT_EQ(b.sphereCount, 0);
  EXPECT_FALSE(b.chainDeviation.has_value());
}

TEST_F(SceneReader, TopLevelToleranceAppliesWhereABodySetsNone) {
  Json scene = scatter::testing::baseScene();
  scene["tolerance"] = 1e-3;
  scene["bodies"][2]["geometry"].erase("spheres");
  scene["bodies"][2]["geometry"]["profile"] = {{-0.05, 0.0}, {-0.03, 0.01}, {0.03, 0.01}, {0.05, 0.0}};
  Json own = scene;
  own.erase("tolerance");
  own["bodies"][2]["geometry"]["tolerance"] = 1e-3;
  const Scene fromTop = read(scene), fromOwn = read(own);
  EXPECT_EQ(*fromTop.tolerance, 1e-3);
  EXPECT_FALSE(fromOwn.tolerance.has_value());
  EXPECT_EQ(fromTop.bodies[2].sphereCount, fromOwn.bodies[2].sphereCount);
  EXPECT_EQ(fromTop.bodies[2].shape->chain.x, fromOwn.bodies[2].shape->chain.x);
  // A body's own tolerance wins over the scene's.
  Json both = scene;
  both["bodies"][2]["geometry"]["tolerance"] = 5e-3;
  EXPECT_LT(read(both).bodies[2].sphereCount, fromTop.bodies[2].sphereCount);
  // An explicit sphere count is kept whatever the scene's tolerance.
  Json counted = scene;
  counted["bodies"][2]["geometry"]["spheres"] = 5;
  EXPECT_EQ(read(counted).bodies[2].sphereCount, 5);
}

// The bodies are read while the file is parsed, and read again with the whole document where
// the scene's tolerance comes after bodies it may apply to (io/scene.cpp, parseScene): every
// order of the top level's keys, and "bodies" given twice (the last one counts, as in the
// document), read the same scene.
TEST_F(SceneReader, EveryKeyOrderReadsTheSameScene) {
  Json scene = scatter::testing::baseScene();
  scene["tolerance"] = 1e-3;  // body 2's chain follows from it
  scene["bodies"][2]["geometry"].erase("spheres");
  scene["bodies"][2]["geometry"]["profile"] = {
      {-0.05, 0.0}, {-0.03, 0.01}, {0.03, 0.01}, {0.05, 0.0}};
  // The scene's text with its top-level keys in `order` ("decoy": a first "bodies" of one body).
  const std::string decoy = R"("bodies": [{"name": "z", "geometry": {"type": "sphere",)"
                            R"( "radius": 1}, "mass": 1, "inertia": [1, 1, 1]}])";
  const auto text = [&](const std::vector<std::string>& order) {
    std::string t = "{";
    for (const std::string& key : order) {
      if (t.size() > 1) t += ", ";
      t += key == "decoy" ? decoy : Json(key).dump() + ": " + scene[key].dump();
    }
    return t + "}";
  };
  const std::vector<std::string> rest = {"name", "duration", "time_step", "restitution",
                                         "output_interval"};
  const auto with = [&](std::vector<std::string> before, std::vector<std::string> after) {
    std::vector<std::string> order = rest;
    order.insert(order.begin(), before.begin(), before.end());
    order.insert(order.end(), after.begin(), after.end());
    return readScene(write(text(order)));
  };
  const Scene reference = with({"gravity", "tolerance"}, {"bodies"});
  ASSERT_EQ(reference.bodies.size(), 3u);
  EXPECT_EQ(*reference.tolerance, 1e-3);
  EXPECT_EQ(reference.gravity, Vec3(0, 0, -9.81));
  EXPECT_GT(reference.bodies[2].sphereCount, 8);
  const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> orders = {
      {{"bodies"}, {"gravity", "tolerance"}},        // tolerance after: read again
      {{"tolerance", "bodies"}, {"gravity"}},        // gravity after: the totals wait for it
      {{"decoy", "gravity"}, {"tolerance", "bodies"}},  // "bodies" twice
      {{}, {"bodies", "tolerance", "gravity"}}};
  for (const auto& [before, after] : orders) {
    const Scene s = with(before, after);
    SCOPED_TRACE(text(before) + " ... " + text(after));
    EXPECT_EQ(s.gravity, reference.gravity);
    EXPECT_EQ(s.tolerance, reference.tolerance);
    ASSERT_EQ(s.bodies.size(), reference.bodies.size());
    for (std::size_t i = 0; i < s.bodies.size(); ++i) {
      const SceneBody &a = s.bodies[i], &b = reference.bodies[i];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.sphereCount, b.sphereCount);
      EXPECT_EQ(a.shape->chain.x, b.shape->chain.x);
      EXPECT_EQ(a.shape->chain.radius, b.shape->chain.radius);
      EXPECT_EQ(a.mass.inertiaBody, b.mass.inertiaBody);
      EXPECT_EQ(a.initial.positionInertial, b.initial.positionInertial);
      EXPECT_EQ(a.initial.velocityInertial, b.initial.velocityInertial);
    }
  }
}

// With several defects, the one reported is the first that a reading of the top level and then
// of each body in order meets (each body: its keys, its name against the others', its totals;
// then the totals' sums), wherever "bodies" stands in the file.
TEST_F(SceneReader, TheFirstDefectInReadingOrderIsReported) {
  const std::string good = R"({"name": "g", "geometry": {"type": "sphere", "radius": 0.1},)"
                           R"( "mass": 1, "inertia": [1, 1, 1]})";
  const auto body = [&](const std::string& name, const std::string& extra) {
    std::string b = good;
    b.replace(b.find("\"g\""), 3, "\"" + name + "\"");
    return b.substr(0, b.size() - 1) + extra + "}";
  };
  const auto expectKey = [&](const std::string& text, const std::string& key, const char* what) {
    SCOPED_TRACE(what);
    try {
      readScene(write(text));
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  };
  const std::string badMass = body("b", R"(, "mass": -1)");  // a second "mass": the last counts
  for (const bool bodiesFirst : {true, false}) {
    const auto scene = [&](const std::string& bodies, const std::string& top) {
      return bodiesFirst ? "{\"bodies\": [" + bodies + "], " + top + "}"
                         : "{" + top + ", \"bodies\": [" + bodies + "]}";
    };
    const std::string top = R"("duration": 1, "time_step": 0.1)";
    expectKey(scene(body("a", "") + ", " + badMass, R"("duration": -1, "time_step": 0.1)"),
              "duration", "the top level before the bodies");
    expectKey(scene(body("a", R"(, "velocity": [1e200, 0, 0])") + ", " + badMass, top),
              "bodies[0]", "a body's totals before the next body's keys");
    expectKey(scene(body("a", "") + ", " + body("a", ""), top), "bodies[1].name",
              "a duplicate name");
    // Two energies of 1e308 (finite) whose sum is not, and a bad body after them.
    const std::string big = R"(, "mass": 2, "velocity": [1e154, 0, 0])";
    expectKey(scene(body("a", big) + ", " + body("c", big) + ", " + badMass, top),
              "bodies[2].mass", "a body's keys before the sums");
    expectKey(scene(body("a", big) + ", " + body("c", big), top), "bodies", "the sums");
  }
  // A syntax error after a bad body is the parse error.
  try {
    readScene(write("{\"bodies\": [" + badMass + "], \"duration\": ]"));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 1"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("bodies[0].mass"), std::string::npos) << e.what();
  }
}

TEST_F(SceneReader, AutoTakesTheChainWhileFewSpheresMeetTheToleranceElseTheCanal) {
  Json scene = scatter::testing::baseScene();
  Json& g = scene["bodies"][2]["geometry"];
  g.erase("spheres");
  g["profile"] = capsuleProfile();
  g["model"] = "auto";
  // Bump depth d^2/(8 rho) = t: 2e-3 needs d = 0.013 m, 8 spheres on 0.1 m: the chain.
  g["tolerance"] = 2e-3;
  const SceneBody loose = read(scene).bodies[2];
  EXPECT_EQ(loose.model, "chain");
  EXPECT_EQ(loose.shape->model, ElementModel::kSphereChain);
  EXPECT_LE(loose.sphereCount, 96);
  // 1e-5 needs d = 0.9 mm, about 110 spheres: beyond the 96 where the chain's cost passes
  // the canal's (io/scene.cpp), so the canal.
  g["tolerance"] = 1e-5;
  const SceneBody tight = read(scene).bodies[2];
  EXPECT_EQ(tight.model, "canal");
  EXPECT_EQ(tight.shape->model, ElementModel::kCanal);
  EXPECT_LE(*tight.canalDeviation, 1e-5);
  EXPECT_GT(chainFromProfile({[] {
                               RevolutionProfile p;
                               for (const auto& q : capsuleProfile()) p.points.push_back({q[0], q[1]});
                               return p;
                             }()},
                             96)
                .sideDeviation,
            1e-5);
}

TEST_F(SceneReader, MeshModelsCanalAndAuto) {
  const std::string coarse = SCATTER_SOURCE_DIR "/meshes/submunition-coarse.stl";
  const std::string finned = SCATTER_SOURCE_DIR "/meshes/submunition-finned.stl";
  Json scene = scatter::testing::baseScene();
  scene["bodies"][0]["geometry"] = {{"type", "mesh"}, {"file", coarse}, {"model", "canal"},
                                    {"tolerance", 2e-3}};
  scene["bodies"][1]["geometry"] = {{"type", "mesh"}, {"file", finned}, {"model", "auto"}};
  scene["bodies"][1].erase("density");
  scene["bodies"][1]["mass"] = 0.5;
  scene["bodies"][1]["inertia"] = {1e-4, 1e-3, 1e-3};
  scene["tolerance"] = 2e-3;
  const Scene s = read(scene);
  EXPECT_EQ(s.bodies[0].model, "canal");
  EXPECT_EQ(s.bodies[0].shape->model, ElementModel::kCanal);
  EXPECT_LE(*s.bodies[0].canalDeviation, 2e-3);
  EXPECT_EQ(s.bodies[1].model, "mesh");  // fins: not a body of revolution
  EXPECT_EQ(s.bodies[1].shape->model, ElementModel::kMesh);
}

TEST_F(SceneReader, AMeshFileIsReadOnceAndItsTrianglesShared) {
  const std::string coarse = SCATTER_SOURCE_DIR "/meshes/submunition-coarse.stl";
  Json scene = scatter::testing::baseScene();
  for (int i = 0; i < 3; ++i) {
    scene["bodies"][i].erase("density");
    scene["bodies"][i]["mass"] = 0.5;
    scene["bodies"][i]["inertia"] = {1e-4, 1e-3, 1e-3};
  }
  // Three geometry objects, three texts: the default BVH, another kind, and a scale-1 alias.
  scene["bodies"][0]["geometry"] = {{"type", "mesh"}, {"file", coarse}};
  scene["bodies"][1]["geometry"] = {{"type", "mesh"}, {"file", coarse}, {"bvh", "rss"}};
  scene["bodies"][2]["geometry"] = {{"type", "mesh"}, {"file", coarse}, {"scale", 1.0}};
  const Scene s = read(scene);
  ASSERT_EQ(s.bodies[0].shape->model, ElementModel::kMesh);
  EXPECT_EQ(s.bodies[0].shape->mesh.get(), s.bodies[1].shape->mesh.get());
  EXPECT_EQ(s.bodies[0].shape.get(), s.bodies[2].shape.get());
  EXPECT_NE(s.bodies[0].shape.get(), s.bodies[1].shape.get());
  EXPECT_EQ(s.bodies[1].shape->bvhKind, BvhKind::kRss);
  // Reading builds no BVH: that waits for a pair that passes the prefilters.
  for (const SceneBody& b : s.bodies) EXPECT_FALSE(b.shape->fclGeometryBuilt());
}

// A subnormal mass or inertia would invert to infinity [34]-[36]: each is refused at its own
// key, naming the body.
TEST_F(SceneReader, SubnormalMassOrInertiaIsRefusedAtItsKey) {
  Json scene = scatter::testing::baseScene();
  scene["bodies"][2]["mass"] = 1e-310;
  try {
    read(scene);
    FAIL() << "a subnormal mass was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "bodies[2].mass");
    EXPECT_EQ(e.body(), "c");
    EXPECT_NE(std::string(e.what()).find("subnormal"), std::string::npos) << e.what();
  }
  scene = scatter::testing::baseScene();
  scene["bodies"][0]["inertia"] = {1e-310, 1e-310, 1e-310};
  try {
    read(scene);
    FAIL() << "a subnormal inertia was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "bodies[0].inertia");
    EXPECT_NE(std::string(e.what()).find("subnormal"), std::string::npos) << e.what();
  }
}

TEST_F(SceneReader, ErrorMessageFormat) {
  Json scene = scatter::testing::baseScene();
  scene["bodies"][1]["geometry"]["spheres"][0][1] = 0;
  const fs::path file = write(scene.dump());
  try {
    readScene(file);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() +
                                         ": bodies[1].geometry.spheres[0][1] (body \"b\"): sphere "
                                         "radius must be positive, got 0");
    EXPECT_EQ(e.key(), "bodies[1].geometry.spheres[0][1]");
    EXPECT_EQ(e.body(), "b");
  }
}

}  // namespace
}  // namespace scatter::io
