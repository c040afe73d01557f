// The time-step warnings of `scatter simulate` (docs/interface.md): a pair at risk of
// tunnelling is named on standard error and in summary.json's "time_step_safety"; with
// "continuous_collision": true the pair bounces at its time of impact instead and the warning
// is not needed; a resolution loop that hits its bound is warned about too.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Outcome {
  int status = -1;
  std::string err;
};

class TimeStepCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scatter_tscli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Outcome simulate(const std::string& sceneText, const std::string& extra = "") {
    const fs::path scene = dir_ / "scene.json";
    std::ofstream(scene) << sceneText;
    const fs::path err = dir_ / "stderr.txt";
    const std::string command = std::string(SCATTER_BINARY) + " simulate " + scene.string() + " --out " +
                                (dir_ / "out").string() + " " + extra + " </dev/null >/dev/null 2>" + err.string();
    const int raw = std::system(command.c_str());
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(err)};
  }
  Json summary() { return Json::parse(slurp(dir_ / "out" / "summary.json")); }

  fs::path dir_;
};

// Two 1 cm spheres closing at 200 m/s, dt = 1 ms: 0.2 m a step against a 2 cm thickness.
std::string fastPair(bool continuous) {
  const std::string ball = R"("geometry": {"type": "sphere", "radius": 0.01}, "mass": 1,
      "inertia": [4e-5, 4e-5, 4e-5])";
  return std::string(R"({"duration": 0.012, "time_step": 0.001, )") +
         (continuous ? R"("continuous_collision": true, )" : "") + R"("bodies": [
    {"name": "left", )" + ball + R"(, "position": [-0.53, 0, 0], "velocity": [100, 0, 0]},
    {"name": "right", )" + ball + R"(, "position": [0.53, 0, 0], "velocity": [-100, 0, 0]}]})";
}

TEST_F(TimeStepCli, TunnellingRiskIsWarnedAndSummarised) {
  const Outcome r = simulate(fastPair(false));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tunnelling"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"left\" and \"right\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("continuous_collision"), std::string::npos) << r.err;
  const Json s = summary();
  EXPECT_EQ(s["collisions"], 0);  // they passed through each other
  const Json& t = s["time_step_safety"];
  EXPECT_EQ(t["continuous_collision"], false);
  EXPECT_GE(t["steps_at_risk"].get<int>(), 1);
  EXPECT_EQ(t["first_risk"]["body_a"], "left");
  EXPECT_EQ(t["first_risk"]["body_b"], "right");
  EXPECT_NEAR(t["first_risk"]["travel"].get<double>(), 0.2, 1e-12);
  EXPECT_NEAR(t["first_risk"]["thickness"].get<double>(), 0.02, 1e-12);
}

TEST_F(TimeStepCli, ContinuousCollisionBouncesWithoutAWarning) {
  const Outcome r = simulate(fastPair(true));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("tunnelling"), std::string::npos) << r.err;
  const Json s = summary();
  EXPECT_EQ(s["collisions"], 1);
  EXPECT_EQ(s["time_step_safety"]["continuous_collision"], true);
  EXPECT_EQ(s["time_step_safety"]["impacts_resolved"], 1);
  EXPECT_NEAR(s["bodies"][0]["velocity"][0].get<double>(), -100.0, 1e-9);
  EXPECT_NEAR(s["bodies"][1]["velocity"][0].get<double>(), 100.0, 1e-9);
  // The collision row is there, at the time of impact (5.2 ms, within 1e-7 s).
  const std::string rows = slurp(dir_ / "out" / "collisions.csv");
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 2) << rows;
  EXPECT_NEAR(std::stod(rows.substr(rows.find('\n') + 1)), 5.2e-3, 2e-7);
}

TEST_F(TimeStepCli, SlowSceneHasNoWarningAndANullFirstRisk) {
  std::string scene = fastPair(false);
  for (const char* v : {"[100, 0, 0]", "[-100, 0, 0]"}) {
    const auto at = scene.find(v);
    scene.replace(at, std::string(v).size(), v[1] == '-' ? "[-1, 0, 0]" : "[1, 0, 0]");
  }
  const Outcome r = simulate(scene);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_TRUE(summary()["time_step_safety"]["first_risk"].is_null());
}

// Three spheres in a touching row struck at both ends, one sweep allowed: the bound is hit.
TEST_F(TimeStepCli, SweepBoundIsWarned) {
  const std::string ball = R"("geometry": {"type": "sphere", "radius": 0.5}, "mass": 1,
      "inertia": [0.1, 0.1, 0.1])";
  const std::string scene = R"({"duration": 0.001, "time_step": 0.001, "bodies": [
    {"name": "a", )" + ball + R"(, "position": [0, 0, 0], "velocity": [1, 0, 0]},
    {"name": "b", )" + ball + R"(, "position": [1, 0, 0]},
    {"name": "c", )" + ball + R"(, "position": [2, 0, 0], "velocity": [-1, 0, 0]}]})";
  const Outcome r = simulate(scene, "--max-sweeps 1 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("resolution loop's bound (1 sweeps)"), std::string::npos) << r.err;
}

// A sphere spinning at 1e5 rad/s with dt = 1 ms (100 rad a step): beyond the attitude
// integrator's substeps, warned about, and counted in the summary.
TEST_F(TimeStepCli, SpinTooFastForTheStepIsWarned) {
  const std::string scene = R"({"duration": 0.002, "time_step": 0.001, "bodies": [
    {"name": "top", "geometry": {"type": "sphere", "radius": 0.1}, "mass": 1,
     "inertia": [0.004, 0.004, 0.004], "angular_velocity": [0, 0, 100000]}]})";
  const Outcome r = simulate(scene, "--quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("spin too fast for the time step"), std::string::npos) << r.err;
  const Json s = summary();
  EXPECT_EQ(s["time_step_safety"]["substep_limit_hits"], 2);
  EXPECT_NEAR(s["time_step_safety"]["max_rotation_per_step"].get<double>(), 100.0, 1e-9);
}

}  // namespace
