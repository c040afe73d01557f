// io::RunOutputs (nothing under DIR until commit, temporaries removed on failure, rows streamed)
// and io::TrajectoryPicture (bounded memory, the drawing's parts).
#include "io/output_writers.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/scene.h"
#include "io/trajectory_svg.h"

namespace scatter::io {
namespace {

namespace fs = std::filesystem;

Scene twoSpheres() {
  return parseScene(R"({"name": "pair", "duration": 1, "time_step": 0.01, "bodies": [
      {"name": "a&b", "geometry": {"type": "sphere", "radius": 0.1}, "mass": 1, "inertia": [1, 1, 1]},
      {"name": "c", "geometry": {"type": "sphere_chain", "spheres": [[-0.1, 0.05], [0.1, 0.05]]},
       "mass": 1, "inertia": [1, 1, 1], "position": [1, 0, 0]}]})",
                    "pair.json");
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class OutputWriters : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("scatter_writers_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  std::size_t entries(const fs::path& dir) {
    std::size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
  }
  fs::path root_;
};

TEST_F(OutputWriters, NothingUnderDirUntilCommit) {
  const Scene scene = twoSpheres();
  const fs::path dir = root_ / "nested" / "out";
  std::vector<BodyState> states = initialStates(scene);
  {
    RunOutputs outputs(scene, dir);
    EXPECT_FALSE(fs::exists(dir));
    EXPECT_TRUE(fs::is_directory(outputs.temporaryDirectory()));
    EXPECT_EQ(outputs.temporaryDirectory().parent_path(), dir.parent_path());
    outputs.onOutput(0.0, states);
    outputs.onOutput(0.5, states);
    EXPECT_FALSE(fs::exists(dir));
    SimulationResult result;
    result.finalStates = states;
    result.steps = 100;
    outputs.commit(result);
  }
  ASSERT_TRUE(fs::is_directory(dir));
  EXPECT_EQ(entries(dir.parent_path()), 1u);  // the temporary directory became DIR
  const std::string trajectory = slurp(dir / "trajectory.csv");
  EXPECT_EQ(trajectory,
            "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,p,q,r\n"
            "0,a&b,0,0,0,1,0,0,0,0,0,0,0,0,0\n"
            "0,c,1,0,0,1,0,0,0,0,0,0,0,0,0\n"
            "0.5,a&b,0,0,0,1,0,0,0,0,0,0,0,0,0\n"
            "0.5,c,1,0,0,1,0,0,0,0,0,0,0,0,0\n");
  EXPECT_EQ(slurp(dir / "collisions.csv"), "t,body_a,body_b,px,py,pz,nx,ny,nz,impulse\n");
  EXPECT_NE(slurp(dir / "summary.json").find("\"steps\": 100"), std::string::npos);
}

TEST_F(OutputWriters, UncommittedRunLeavesNothing) {
  const Scene scene = twoSpheres();
  const fs::path dir = root_ / "out";
  {
    RunOutputs outputs(scene, dir);
    outputs.onOutput(0.0, initialStates(scene));
  }
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_EQ(entries(root_), 0u);
}

TEST_F(OutputWriters, CommitIntoExistingDirReplacesOutputsOnly) {
  const Scene scene = twoSpheres();
  const fs::path dir = root_ / "out";
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << "old";
  std::ofstream(dir / "trajectory.csv") << "old";
  std::ofstream(dir / "picture.svg") << "keep";
  {
    RunOutputs outputs(scene, dir);
    EXPECT_EQ(slurp(dir / "summary.json"), "old");
    SimulationResult result;
    result.finalStates = initialStates(scene);
    outputs.commit(result);
  }
  EXPECT_NE(slurp(dir / "summary.json"), "old");
  EXPECT_EQ(slurp(dir / "trajectory.csv"), "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,p,q,r\n");
  EXPECT_EQ(slurp(dir / "picture.svg"), "keep");
  EXPECT_EQ(entries(root_), 1u);
}

TEST_F(OutputWriters, DirThatIsAFileIsRefused) {
  fs::create_directories(root_);
  std::ofstream(root_ / "file") << "x";
  const Scene scene = twoSpheres();
  EXPECT_THROW(RunOutputs(scene, root_ / "file"), OutputError);
  EXPECT_EQ(entries(root_), 1u);
}

TEST_F(OutputWriters, WriteFileAtomically) {
  writeFileAtomically(root_ / "a" / "b.svg", "<svg/>");
  EXPECT_EQ(slurp(root_ / "a" / "b.svg"), "<svg/>");
  EXPECT_EQ(entries(root_ / "a"), 1u);
  EXPECT_THROW(writeFileAtomically(root_ / "a", "x"), OutputError);
}

TEST(TrajectoryPicture, MemoryStaysBoundedAndTheLatestPointIsDrawn) {
  const Scene scene = twoSpheres();
  TrajectoryPicture picture(scene, 1.0);
  std::vector<BodyState> states = initialStates(scene);
  const int outputs = 100001;
  for (int k = 0; k < outputs; ++k) {
    states[1].positionInertial.x() = 1.0 + k * 1e-5;
    picture.onOutput(k * 1e-5, states);
    ASSERT_LT(picture.storedPoints(), 2 * TrajectoryPicture::kMaxPathPoints);
  }
  EXPECT_GE(picture.storedPoints(), TrajectoryPicture::kMaxPathPoints / 2);
  const std::string svg = picture.svg();
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find(">a&amp;b<"), std::string::npos);  // names are escaped
  EXPECT_EQ(svg.find("a&b"), std::string::npos);
  EXPECT_NE(svg.find("x (m)"), std::string::npos);
  EXPECT_NE(svg.find("z (m)"), std::string::npos);
}

TEST(TrajectoryPicture, OutlinesAtFiveInstantsAndCollisionMarkers) {
  const Scene scene = twoSpheres();
  TrajectoryPicture picture(scene, 1.0);
  const std::vector<BodyState> states = initialStates(scene);
  for (int k = 0; k <= 100; ++k) picture.onOutput(k * 0.01, states);
  CollisionReport report;
  report.contacts.push_back({0, 1, Vec3(0.5, 0, 0.25), Vec3::UnitZ(), 0.0, 1});
  report.impulses.push_back({0, 0, 1, 1.0, 2.0, 0});
  report.impulses.push_back({0, 0, 1, 1.0, 2.0, 1});  // same contact: one marker
  picture.onCollisions(0.3, report);
  const std::string svg = picture.svg();
  EXPECT_NE(svg.find("outlines at t = 0, 0.25, 0.5, 0.75, 1 s"), std::string::npos) << svg;
  EXPECT_NE(svg.find("impulses were applied (1)"), std::string::npos);
  // Each instant draws one circle for body a and two for the chain c: 15, plus the marker and
  // the legend's marker.
  std::size_t circles = 0;
  for (auto at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1))
    ++circles;
  EXPECT_EQ(circles, 5u * 3u + 2u);
}

}  // namespace
}  // namespace scatter::io
