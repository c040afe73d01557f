// The scatter executable against docs/interface.md: exit codes and one-line messages for bad
// input with nothing written, the outputs' headers and numbers, determinism, and the paper's
// closed forms and demonstrations (model.md sections 4 and 5) read from the outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <optional>
#include <string>
#include <vector>

#include "io/number_format.h"
#include "tests/io/bad_scenes.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::string kBinary = SCATTER_BINARY;
const fs::path kSource = SCATTER_SOURCE_DIR;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct Outcome {
  int status = -1;
  std::string out, err;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

using Table = std::vector<std::vector<std::string>>;

Table readCsv(const fs::path& p) {
  Table rows;
  for (const std::string& line : split(slurp(p), '\n')) rows.push_back(split(line, ','));
  return rows;
}

double number(const std::string& s) {
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  EXPECT_EQ(*end, '\0') << s;
  return d;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("scatter_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs scatter with `args` (already quoted), stdin from /dev/null, capturing both streams;
  // `shellPrefix` runs first in the same shell (a ulimit, say).
  Outcome scatter(const std::string& args, const std::string& shellPrefix = "") {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command = shellPrefix + quote(kBinary) + " " + args + " </dev/null >" +
                                quote(out) + " 2>" + quote(err);
    const int raw = std::system(command.c_str());
    Outcome r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
  }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  Outcome simulate(const fs::path& scene, const fs::path& out, const std::string& extra = "") {
    return scatter("simulate " + quote(scene) + " --out " + quote(out) + " " + extra);
  }
  Json summary(const fs::path& out) { return Json::parse(slurp(out / "summary.json")); }
  void expectBothRefuse(const fs::path& file, const std::vector<std::string>& parts);

  fs::path dir_;
};

void expectOneLine(const Outcome& r) {
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.back(), '\n') << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST_F(Cli, EveryBadInputRuleExitsTwoWithOneLineAndWritesNothing) {
  for (const auto& c : scatter::testing::badScenes()) {
    SCOPED_TRACE(c.label);
    const fs::path scene = write(c.label + ".json", c.text);
    const fs::path out = dir_ / ("out-" + c.label);
    const Outcome r = simulate(scene, out);
    EXPECT_EQ(r.status, 2) << r.err;
    expectOneLine(r);
    EXPECT_NE(r.err.find(scene.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.key), std::string::npos) << r.err;
    if (!c.body.empty()) EXPECT_NE(r.err.find("\"" + c.body + "\""), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
    EXPECT_FALSE(fs::exists(out));

    const Outcome col = scatter("collide " + quote(scene));
    EXPECT_EQ(col.status, 2) << col.err;
    expectOneLine(col);
    EXPECT_TRUE(col.out.empty()) << col.out;
  }
  // Only the scene files and no temporaries are left behind.
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().extension(), ".json") << entry.path();
}

// A scene of `count` spheres of 1 cm: body i named "s<i>", at position(i) if that has a value.
Json sphereScene(int count, const std::function<std::optional<Json>(int)>& position) {
  Json scene = {{"duration", 0.001}, {"time_step", 1e-4}, {"bodies", Json::array()}};
  for (int i = 0; i < count; ++i) {
    Json body = {{"name", "s" + std::to_string(i)},
                 {"geometry", {{"type", "sphere"}, {"radius", 0.01}}},
                 {"mass", 0.01},
                 {"inertia", {4e-7, 4e-7, 4e-7}}};
    if (const std::optional<Json> p = position(i)) body["position"] = *p;
    scene["bodies"].push_back(body);
  }
  return scene;
}

// Both commands refuse `file` as bad input: exit 2, one line on stderr holding every one of
// `parts`, nothing on standard output and no --out directory.
void Cli::expectBothRefuse(const fs::path& file, const std::vector<std::string>& parts) {
  const fs::path out = dir_ / "out";
  for (const bool simulating : {true, false}) {
    SCOPED_TRACE(simulating ? "simulate" : "collide");
    const Outcome r = simulating ? simulate(file, out) : scatter("collide " + quote(file));
    EXPECT_EQ(r.status, 2) << r.err;
    expectOneLine(r);
    for (const std::string& part : parts)
      EXPECT_NE(r.err.find(part), std::string::npos) << part << " in " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(fs::exists(out));
  }
}

// Bodies left on top of one another (here 100 spheres given no position, so all at the
// origin, beside one placed body) would make every pair of them a contact: refused at once,
// naming the crowd's first body at its position and a second one.
TEST_F(Cli, ACrowdOfBodiesAtOnePlaceExitsTwo) {
  const Json scene = sphereScene(101, [](int i) -> std::optional<Json> {
    if (i == 0) return Json{5, 0, 0};
    return std::nullopt;
  });
  const fs::path file = write("crowd.json", scene.dump());
  expectBothRefuse(file, {file.string(), "bodies[1].position", "\"s1\"", "\"s2\"",
                          "100 bodies"});
}

// Spread pseudo-randomly over a cube of side `side` (metres).
std::optional<Json> inCube(int i, double side) {
  return Json{side * ((i * 37) % 1000) / 1000.0, side * ((i * 91) % 1000) / 1000.0,
              side * ((i * 53) % 997) / 997.0};
}

// A scene crowded beyond any packing, as one in millimetres read as metres: 17,000 spheres of
// 1 cm within a millimetre. Refused at once, naming `bodies`.
TEST_F(Cli, ASceneCrowdedBeyondAnyPackingExitsTwo) {
  const fs::path file =
      write("crowded.json", sphereScene(17000, [](int i) { return inCube(i, 1e-3); }).dump());
  expectBothRefuse(file, {file.string() + ": bodies: ", "17000 bodies",
                          "are the positions in metres?"});
}

// Bodies inside one another, at distinct centres and too few to crowd the grid: 1,500
// spheres of 1 cm within a micrometre would make 1.1e6 contacts, past the bound of 2^20.
TEST_F(Cli, MoreContactsThanAnyPackingExitTwo) {
  const fs::path file =
      write("inside.json", sphereScene(1500, [](int i) { return inCube(i, 1e-6); }).dump());
  expectBothRefuse(file, {file.string() + ": bodies: ", "1500 bodies",
                          "placed inside one another"});
}

TEST_F(Cli, MissingAndUnreadableFilesExitTwo) {
  const Outcome missing = scatter("collide " + quote(dir_ / "none.json"));
  EXPECT_EQ(missing.status, 2);
  expectOneLine(missing);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;

  const Outcome directory = simulate(dir_, dir_ / "out");
  EXPECT_EQ(directory.status, 2);
  expectOneLine(directory);

  if (::geteuid() != 0) {  // root reads anything
    const fs::path locked = write("locked.json", "{}");
    fs::permissions(locked, fs::perms::none);
    const Outcome r = scatter("collide " + quote(locked));
    EXPECT_EQ(r.status, 2);
    expectOneLine(r);
  }
}

TEST_F(Cli, UsageErrorsExitTwoWithOneLine) {
  const fs::path scene = kSource / "examples/head-on.json";
  for (const std::string& args :
       {std::string(""), std::string("frobnicate"), "simulate " + quote(scene),
        "simulate " + quote(scene) + " --out " + quote(dir_ / "o") + " --bogus",
        "simulate " + quote(scene) + " --out " + quote(dir_ / "o") + " --max-sweeps 0",
        "simulate " + quote(scene) + " --out " + quote(dir_ / "o") + " --max-sweeps many",
        "simulate " + quote(scene) + " --out " + quote(dir_ / "o") + " --threads -1",
        "collide " + quote(scene) + " --threads two",
        std::string("collide"), std::string("import")}) {
    SCOPED_TRACE(args);
    const Outcome r = scatter(args);
    EXPECT_EQ(r.status, 2) << r.err;
    expectOneLine(r);
    EXPECT_FALSE(fs::exists(dir_ / "o"));
  }
  const Outcome help = scatter("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("simulate"), std::string::npos);
}

// --threads (docs/interface.md, issue 5 addition): any count gives the same bytes.
TEST_F(Cli, ThreadCountDoesNotChangeTheAnswer) {
  const fs::path scene = kSource / "examples/fig5-three-bodies.json";
  const Outcome one = scatter("collide " + quote(scene) + " --threads 1");
  ASSERT_EQ(one.status, 0) << one.err;
  for (const char* threads : {"0", "2", "7"}) {
    const Outcome other = scatter("collide " + quote(scene) + " --threads " + threads);
    ASSERT_EQ(other.status, 0) << other.err;
    EXPECT_EQ(other.out, one.out) << threads;
  }
}

// summary.json names the element model each body ended up with, and the canal's deviation.
TEST_F(Cli, SummaryNamesEachBodysElementModel) {
  const Outcome canal = simulate(kSource / "examples/fig5-canal.json", dir_ / "canal");
  ASSERT_EQ(canal.status, 0) << canal.err;
  const Json c = Json::parse(slurp(dir_ / "canal" / "summary.json"));
  int canals = 0;
  for (const Json& body : c["bodies"]) {
    ASSERT_TRUE(body.contains("model")) << body.dump();
    if (body["model"] == "canal") {
      ++canals;
      ASSERT_TRUE(body.contains("canal_deviation")) << body.dump();
      EXPECT_GE(body["canal_deviation"].get<double>(), 0.0);
    }
  }
  EXPECT_GT(canals, 0);
  const Outcome chain = simulate(kSource / "examples/fig5-three-bodies.json", dir_ / "chain");
  ASSERT_EQ(chain.status, 0) << chain.err;
  for (const Json& body : Json::parse(slurp(dir_ / "chain" / "summary.json"))["bodies"]) {
    EXPECT_EQ(body["model"], "chain") << body.dump();
    EXPECT_FALSE(body.contains("canal_deviation"));
  }
}

TEST_F(Cli, OutIsAFileExitsTwo) {
  const fs::path file = write("occupied", "not a directory");
  const Outcome r = simulate(kSource / "examples/head-on.json", file);
  EXPECT_EQ(r.status, 2);
  expectOneLine(r);
  EXPECT_EQ(slurp(file), "not a directory");
}

TEST_F(Cli, ImportOfAMissingMeshExitsTwo) {
  const Outcome r = scatter("import " + quote(dir_ / "x.stl") + " --scale 2 --density 1000");
  EXPECT_EQ(r.status, 2);
  expectOneLine(r);
  EXPECT_NE(r.err.find("x.stl"), std::string::npos) << r.err;
}

// A mesh whose header declares more elements than its file holds (assimp's own
// invalid/OutOfMemory.off; a PLY declaring 10^9 vertices) is bad input: exit 2 with one line,
// from `import` and from a scene that uses it, and no outputs. Run under a 4 GiB address-space
// limit, so that a regression fails here instead of filling the machine's memory (assimp 5.2
// fills 16 GB for the OFF file).
TEST_F(Cli, MeshHeadersDeclaringMoreThanTheFileHoldsExitTwo) {
  const std::string cap = "ulimit -v 4194304 && ";
  const fs::path off = "/usr/share/assimp/models/invalid/OutOfMemory.off";
  if (fs::exists(off)) {
    const Outcome r = scatter("import " + quote(off) + " --density 1000", cap);
    EXPECT_EQ(r.status, 2) << r.err;
    expectOneLine(r);
    EXPECT_NE(r.err.find("header declares"), std::string::npos) << r.err;
  }
  write("bomb.ply",
        "ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const fs::path scene = write("bomb.json", R"({"duration": 0.001, "time_step": 0.001, "bodies": [
    {"name": "a", "geometry": {"type": "mesh", "file": "bomb.ply"}, "density": 1000}]})");
  const fs::path out = dir_ / "out";
  const Outcome r = scatter("simulate " + quote(scene) + " --out " + quote(out), cap);
  EXPECT_EQ(r.status, 2) << r.err;
  expectOneLine(r);
  EXPECT_NE(r.err.find("bomb.ply"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("header declares"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

// A scale that puts the mesh's mass properties beyond double precision is bad input, exit 2
// with one line that says so, never an answer with null (NaN) moments; one just inside the
// range gives finite numbers only.
TEST_F(Cli, ImportAtExtremeScalesIsExactOrRefused) {
  const std::string mesh = quote(kSource / "meshes/submunition-coarse.stl");
  for (const char* scale : {"1e-100", "1e-61", "1e70", "1e100"}) {
    const Outcome r = scatter("import " + mesh + " --scale " + scale + " --density 1000");
    EXPECT_EQ(r.status, 2) << scale << ": " << r.err;
    expectOneLine(r);
    EXPECT_NE(r.err.find("scale it nearer to metres"), std::string::npos) << r.err;
  }
  // A density that takes the mass or the moments out of range at a size that is in it.
  for (const char* args : {" --scale 100 --density 1e308", " --scale 1e-3 --density 1e-300"}) {
    const Outcome r = scatter("import " + mesh + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    expectOneLine(r);
    EXPECT_NE(r.err.find("beyond double precision"), std::string::npos) << r.err;
  }
  for (const char* scale : {"1e-50", "1e50"}) {
    const Outcome r = scatter("import " + mesh + " --scale " + scale + " --density 1000");
    ASSERT_EQ(r.status, 0) << scale << ": " << r.err;
    EXPECT_EQ(r.out.find("null"), std::string::npos) << scale;
    EXPECT_GT(Json::parse(r.out)["principal_moments"][0].get<double>(), 0.0) << scale;
  }
}

// docs/interface.md, `scatter import`: every contract key, and mass = density * volume with
// the inertia scaling with density and with scale^5.
TEST_F(Cli, ImportDescribesTheMeshAsABody) {
  const fs::path mesh = kSource / "meshes/submunition-coarse.stl";
  const Outcome one = scatter("import " + quote(mesh) + " --density 1000");
  ASSERT_EQ(one.status, 0) << one.err;
  const Json a = Json::parse(one.out);
  for (const char* key : {"volume", "centroid", "mass", "inertia", "principal_moments",
                          "bounding_sphere", "bounding_cylinder", "triangles", "watertight"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_TRUE(a["watertight"].get<bool>());
  EXPECT_EQ(a["triangles"].get<int>(), 512);
  EXPECT_NEAR(a["mass"].get<double>(), 1000 * a["volume"].get<double>(), 1e-15);
  EXPECT_NEAR(a["bounding_cylinder"]["length"].get<double>(), 0.30, 1e-6);
  EXPECT_NEAR(a["bounding_cylinder"]["radius"].get<double>(), 0.03, 1e-6);
  const Outcome two = scatter("import " + quote(mesh) + " --density 1000 --scale 2");
  ASSERT_EQ(two.status, 0) << two.err;
  const Json b = Json::parse(two.out);
  EXPECT_NEAR(b["volume"].get<double>() / a["volume"].get<double>(), 8.0, 1e-12);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(b["principal_moments"][i].get<double>() / a["principal_moments"][i].get<double>(),
                32.0, 1e-10);
}

TEST_F(Cli, ImportWritesTheDerivedChain) {
  const fs::path chain = dir_ / "chain.json";
  const Outcome r = scatter("import " + quote(kSource / "meshes/submunition-coarse.stl") +
                            " --chain-tolerance 5e-4 --chain-out " + quote(chain));
  ASSERT_EQ(r.status, 0) << r.err;
  const Json g = Json::parse(slurp(chain));
  EXPECT_EQ(g["type"], "sphere_chain");
  EXPECT_LE(g["side_deviation"].get<double>(), 5e-4);
  EXPECT_GT(g["spheres"].size(), 10u);
  const Outcome finned = scatter("import " + quote(kSource / "meshes/submunition-finned.stl") +
                                 " --chain-tolerance 5e-4");
  EXPECT_EQ(finned.status, 2);
  expectOneLine(finned);
}

TEST_F(Cli, ImportOfAnOpenMeshSaysSo) {
  const Outcome r = scatter("import /usr/share/assimp/models/STL/Wuson.stl");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_FALSE(j["watertight"].get<bool>());
  EXPECT_TRUE(j["mass"].is_null());
}

TEST_F(Cli, FailureInFlightExitsOneNamingBodyAndTime) {
  // An asymmetric body spinning at 1e150 rad/s: Euler's equations overflow in the first step.
  // (Its energy, about 1e295 J, is finite at t = 0, so the scene reads; at 1e200 rad/s it is
  // not, and the scene is refused as bad input.)
  Json scene = scatter::testing::baseScene();
  scene["bodies"][2]["inertia"] = {1e-5, 2e-5, 2.5e-5};
  scene["bodies"][2]["angular_velocity"] = {1e150, 1e150, 1e150};
  const fs::path out = dir_ / "out";
  const Outcome r = simulate(write("spin.json", scene.dump()), out);
  EXPECT_EQ(r.status, 1) << r.err;
  expectOneLine(r);
  EXPECT_NE(r.err.find("\"c\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("t = " + scatter::io::formatDouble(1e-4) + " s"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename(), "spin.json") << "left behind: " << entry.path();
}

TEST_F(Cli, OutputsHaveTheContractHeadersAndRoundTripNumbers) {
  const fs::path out = dir_ / "fig4";
  const Outcome r = simulate(kSource / "examples/fig4-spheres.json", out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << "stderr is not a terminal: no progress bar";
  EXPECT_TRUE(r.out.empty());
  for (const char* name : {"trajectory.csv", "collisions.csv"}) {
    SCOPED_TRACE(name);
    const Table rows = readCsv(out / name);
    ASSERT_GE(rows.size(), 2u);
    const std::string header = slurp(out / name).substr(0, slurp(out / name).find('\n'));
    EXPECT_EQ(header, std::string(name) == "trajectory.csv"
                          ? "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,p,q,r"
                          : "t,body_a,body_b,px,py,pz,nx,ny,nz,impulse");
    const std::size_t names = std::string(name) == "trajectory.csv" ? 1 : 2;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      ASSERT_EQ(rows[i].size(), rows[0].size()) << "row " << i;
      for (std::size_t k = 0; k < rows[i].size(); ++k) {
        if (k >= 1 && k <= names) continue;  // body names
        // Shortest round trip: parsing and formatting again gives the same text.
        EXPECT_EQ(scatter::io::formatDouble(number(rows[i][k])), rows[i][k]);
      }
    }
  }
  // One trajectory row per body per output time, the first at t = 0.
  const Table traj = readCsv(out / "trajectory.csv");
  EXPECT_EQ(traj[1][0], "0");
  EXPECT_EQ(traj[1][1], "heavy");
  EXPECT_EQ((traj.size() - 1) % 3, 0u);
  EXPECT_EQ(traj.back()[0], scatter::io::formatDouble(2500 * 1e-5));  // the last step
  const Json s = summary(out);
  for (const char* key : {"bodies", "collisions", "steps", "energy", "linear_momentum",
                          "angular_momentum", "kinetic_energy", "hierarchy", "sweep_limit_hits"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["steps"], 2500);
  // The final states in summary.json are the last trajectory rows, to the bit.
  for (std::size_t b = 0; b < 3; ++b) {
    const auto& row = traj[traj.size() - 3 + b];
    const Json& body = s["bodies"][b];
    EXPECT_EQ(body["name"], row[1]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(body["position"][k].get<double>(), number(row[2 + k]));
      EXPECT_EQ(body["velocity"][k].get<double>(), number(row[9 + k]));
      EXPECT_EQ(body["angular_velocity"][k].get<double>(), number(row[12 + k]));
    }
    for (int k = 0; k < 4; ++k) EXPECT_EQ(body["orientation"][k].get<double>(), number(row[5 + k]));
  }
}

TEST_F(Cli, Fig5IsDeterministic) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  const fs::path scene = kSource / "examples/fig5-three-bodies.json";
  ASSERT_EQ(simulate(scene, a).status, 0);
  ASSERT_EQ(simulate(scene, b, "--quiet").status, 0);
  for (const char* name : {"trajectory.csv", "collisions.csv", "summary.json"}) {
    SCOPED_TRACE(name);
    const std::string first = slurp(a / name);
    EXPECT_FALSE(first.empty());
    EXPECT_TRUE(first == slurp(b / name));
  }
}

TEST_F(Cli, Fig5CentreHitsUpperThenLower) {
  const fs::path out = dir_ / "fig5";
  const fs::path picture = out / "trajectories.svg";
  const Outcome r =
      simulate(kSource / "examples/fig5-three-bodies.json", out, "--picture " + quote(picture));
  ASSERT_EQ(r.status, 0) << r.err;
  const Table rows = readCsv(out / "collisions.csv");
  ASSERT_GE(rows.size(), 3u);
  // First impulse: the centre body's tail (positive pitch rate: tail up) on the upper body.
  EXPECT_EQ(rows[1][1], "upper");
  EXPECT_EQ(rows[1][2], "centre");
  EXPECT_GT(number(rows[1][8]), 0.99);  // normal from centre (B) up to upper (A)
  bool lowerLater = false;
  for (std::size_t i = 2; i < rows.size(); ++i)
    if (rows[i][1] == "centre" && rows[i][2] == "lower" && number(rows[i][0]) > number(rows[1][0]))
      lowerLater = true;
  EXPECT_TRUE(lowerLater);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_GT(number(rows[i][9]), 0.0);  // G > 0
  // Force-free: linear and angular momentum hold to round-off.
  const Json s = summary(out);
  EXPECT_GE(s["collisions"].get<int>(), 2);
  for (const char* key : {"linear_momentum", "angular_momentum"})
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(s[key]["final"][k].get<double>(), s[key]["initial"][k].get<double>(), 1e-12)
          << key;
  EXPECT_LT(s["energy"]["final"].get<double>(), s["energy"]["initial"].get<double>());  // CR < 1
  const std::string svg = slurp(picture);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  for (const char* name : {"upper", "centre", "lower"})
    EXPECT_NE(svg.find(std::string(">") + name + "<"), std::string::npos) << name;
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST_F(Cli, Fig4SpecularReboundsConserveMomentumAndEnergy) {
  const fs::path out = dir_ / "fig4";
  ASSERT_EQ(simulate(kSource / "examples/fig4-spheres.json", out).status, 0);
  const Table rows = readCsv(out / "collisions.csv");
  ASSERT_EQ(rows.size(), 3u);  // one impulse per light sphere
  const Json s = summary(out);
  const double M = 10.0, m = 0.1, V = 10.0;
  for (std::size_t i = 1; i <= 2; ++i) {
    const std::string light = rows[i][2];
    EXPECT_EQ(rows[i][1], "heavy");
    const double nx = number(rows[i][6]), nz = number(rows[i][8]);
    // Lines of centres at about 30 degrees to x.
    EXPECT_NEAR(std::abs(std::atan2(nz, -nx)), 30.0 * M_PI / 180.0, 0.02);
    // The light sphere (B) leaves along -n, the line of centres: specular, no tangential part.
    const Json* body = nullptr;
    for (const Json& b : s["bodies"])
      if (b["name"] == light) body = &b;
    ASSERT_NE(body, nullptr);
    const double vx = (*body)["velocity"][0], vy = (*body)["velocity"][1],
                 vz = (*body)["velocity"][2];
    const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
    EXPECT_NEAR((vx * nz - vz * nx) / speed, 0.0, 1e-12);
    EXPECT_EQ(vy, 0.0);
    EXPECT_LT(vx * nx + vz * nz, 0.0);
    // Its speed is G / m.
    EXPECT_NEAR(speed, number(rows[i][9]) / m, 1e-12 * speed);
  }
  // The first contact meets the heavy sphere still at (V, 0, 0): G = 2 V cos(phi) / (1/M + 1/m).
  const double cosPhi = -number(rows[1][6]);
  EXPECT_NEAR(number(rows[1][9]), 2.0 * V * cosPhi / (1.0 / M + 1.0 / m), 1e-12);
  for (const char* key : {"linear_momentum", "angular_momentum"})
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(s[key]["final"][k].get<double>(), s[key]["initial"][k].get<double>(), 1e-12)
          << key;
  EXPECT_NEAR(s["energy"]["final"].get<double>(), s["energy"]["initial"].get<double>(),
              1e-12 * 500);
  EXPECT_EQ(s["energy"]["initial"].get<double>(), 0.5 * M * V * V);
}

TEST_F(Cli, CollideHeadOnCrZeroEqualMassesGivesHalfV) {
  Json scene = Json::parse(R"({"duration": 0.001, "time_step": 1e-5, "restitution": 0.0,
    "bodies": [
      {"name": "a", "geometry": {"type": "sphere", "radius": 0.05}, "mass": 2.0,
       "inertia": [0.002, 0.002, 0.002], "position": [0, 0, 0], "velocity": [4, 0, 0]},
      {"name": "b", "geometry": {"type": "sphere", "radius": 0.05}, "mass": 2.0,
       "inertia": [0.002, 0.002, 0.002], "position": [0.0999, 0, 0]}]})");
  const Outcome r = scatter("collide " + quote(write("headon.json", scene.dump())));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty());
  const Json out = Json::parse(r.out);
  ASSERT_EQ(out["bodies"].size(), 2u);
  for (const Json& b : out["bodies"]) {
    EXPECT_EQ(b["velocity"][0].get<double>(), 2.0) << b["name"];
    EXPECT_EQ(b["velocity"][1].get<double>(), 0.0);
    EXPECT_EQ(b["velocity"][2].get<double>(), 0.0);
  }
  ASSERT_EQ(out["contacts"].size(), 1u);
  const Json& c = out["contacts"][0];
  EXPECT_EQ(c["body_a"], "a");
  EXPECT_EQ(c["body_b"], "b");
  EXPECT_EQ(c["impulse"].get<double>(), 4.0);  // m V / 2
  EXPECT_EQ(c["normal"][0].get<double>(), -1.0);
  EXPECT_NEAR(c["depth"].get<double>(), 1e-4, 1e-15);
  EXPECT_NEAR(c["point"][0].get<double>(), 0.04995, 1e-15);

  // Separating pairs overlap but get no impulse: the contact is listed with impulse 0.
  scene["bodies"][0]["velocity"] = {-1, 0, 0};
  const Json apart =
      Json::parse(scatter("collide " + quote(write("apart.json", scene.dump()))).out);
  ASSERT_EQ(apart["contacts"].size(), 1u);
  EXPECT_EQ(apart["contacts"][0]["impulse"].get<double>(), 0.0);
  EXPECT_EQ(apart["bodies"][0]["velocity"][0].get<double>(), -1.0);
}

TEST_F(Cli, HeadOnExampleExchangesVelocities) {
  const fs::path out = dir_ / "head-on";
  ASSERT_EQ(simulate(kSource / "examples/head-on.json", out).status, 0);
  const Json s = summary(out);
  EXPECT_EQ(s["collisions"], 1);
  EXPECT_NEAR(s["bodies"][0]["velocity"][0].get<double>(), 0.0, 1e-15);
  EXPECT_NEAR(s["bodies"][1]["velocity"][0].get<double>(), 1.0, 1e-15);
}

TEST_F(Cli, RerunReplacesOutputsAndKeepsOtherFiles) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(simulate(kSource / "examples/head-on.json", out).status, 0);
  std::ofstream(out / "notes.txt") << "mine";
  ASSERT_EQ(simulate(kSource / "examples/fig4-spheres.json", out).status, 0);
  EXPECT_EQ(summary(out)["scene"], "fig4-spheres");
  EXPECT_EQ(readCsv(out / "trajectory.csv")[1][1], "heavy");
  EXPECT_EQ(slurp(out / "notes.txt"), "mine");
  // A bad scene leaves the previous run's outputs alone.
  const Outcome bad = simulate(write("bad.json", "{"), out);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(summary(out)["scene"], "fig4-spheres");
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_TRUE(entry.path().filename() == "out" || entry.path().filename() == "bad.json")
        << "left behind: " << entry.path();
}

}  // namespace
