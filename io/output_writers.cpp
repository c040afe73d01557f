#include "io/output_writers.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <vector>

#include "io/json_output.h"
#include "io/number_format.h"

namespace scatter::io {
namespace fs = std::filesystem;
namespace {

constexpr std::size_t kStreamBuffer = std::size_t{1} << 20;

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw OutputError(path.string() + ": " + what);
}

// DIR as an absolute path without a trailing separator, so that it has a file name to put the
// temporary directory beside.
fs::path normalisedDir(const fs::path& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();
  return p;
}

void openStream(std::ofstream& stream, std::unique_ptr<char[]>& buffer, const fs::path& path) {
  buffer = std::make_unique<char[]>(kStreamBuffer);
  stream.rdbuf()->pubsetbuf(buffer.get(), static_cast<std::streamsize>(kStreamBuffer));
  stream.open(path, std::ios::binary | std::ios::trunc);
  if (!stream) fail(path, std::string("cannot create: ") + std::strerror(errno));
}

void renameOrFail(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) fail(to, "cannot move the output into place: " + ec.message());
}

void addVector(std::string& line, const Vec3& v) {
  for (int k = 0; k < 3; ++k) {
    line += ',';
    appendDouble(line, v(k));
  }
}

}  // namespace

RunOutputs::RunOutputs(const Scene& scene, fs::path dir) : scene_(scene), dir_(std::move(dir)) {
  const fs::path target = normalisedDir(dir_);
  std::error_code ec;
  if (fs::exists(target, ec) && !fs::is_directory(target, ec))
    fail(dir_, "exists and is not a directory");
  const fs::path parent = target.parent_path();
  fs::create_directories(parent, ec);
  if (ec) fail(parent, "cannot create the directory: " + ec.message());
  std::string pattern = (parent / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (!::mkdtemp(buffer.data()))
    fail(parent, std::string("cannot create a temporary directory: ") + std::strerror(errno));
  temporary_ = buffer.data();
  // mkdtemp makes it private (0700); DIR gets the usual permissions instead.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::chmod(temporary_.c_str(), static_cast<mode_t>(0777 & ~mask));

  openStream(trajectory_, trajectoryBuffer_, temporary_ / "trajectory.csv");
  openStream(collisions_, collisionsBuffer_, temporary_ / "collisions.csv");
  trajectory_ << kTrajectoryHeader << '\n';
  collisions_ << kCollisionsHeader << '\n';
  check(trajectory_, "trajectory.csv");
  check(collisions_, "collisions.csv");
}

RunOutputs::~RunOutputs() {
  if (committed_ || temporary_.empty()) return;
  trajectory_.close();
  collisions_.close();
  std::error_code ec;
  fs::remove_all(temporary_, ec);
}

void RunOutputs::check(std::ofstream& stream, const char* name) {
  if (!stream) fail(temporary_ / name, std::string("write failed: ") + std::strerror(errno));
}

void RunOutputs::onOutput(double time, std::span<const BodyState> states) {
  for (std::size_t i = 0; i < states.size(); ++i) {
    const BodyState& s = states[i];
    line_.clear();
    appendDouble(line_, time);
    line_ += ',';
    line_ += scene_.bodies[i].name;
    addVector(line_, s.positionInertial);
    for (double c : {s.orientation.w(), s.orientation.x(), s.orientation.y(), s.orientation.z()}) {
      line_ += ',';
      appendDouble(line_, c);
    }
    addVector(line_, s.velocityInertial);
    addVector(line_, s.omegaBody);
    line_ += '\n';
    trajectory_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  }
  check(trajectory_, "trajectory.csv");
}

void RunOutputs::onCollisions(double time, const CollisionReport& report) {
  for (const AppliedImpulse& imp : report.impulses) {
    const Contact& c = report.contacts[imp.contactIndex];
    line_.clear();
    appendDouble(line_, time);
    line_ += ',';
    line_ += scene_.bodies[imp.bodyA].name;
    line_ += ',';
    line_ += scene_.bodies[imp.bodyB].name;
    addVector(line_, c.pointInertial);
    addVector(line_, c.normalInertial);
    line_ += ',';
    appendDouble(line_, imp.impulse);
    line_ += '\n';
    collisions_.write(line_.data(), static_cast<std::streamsize>(line_.size()));
  }
  check(collisions_, "collisions.csv");
}

std::string summaryText(const Scene& scene, const SimulationResult& result) {
  std::string text;
  PrettyObjectWriter out(text);
  out.field("scene", scene.name);
  writeBodies(out, scene, result.finalStates);
  out.field("collisions", result.impulses);
  out.field("steps", result.steps);
  out.field("time", static_cast<double>(result.steps) * scene.timeStep);
  writeTotals(out, result.initial, result.final);
  out.field("sweep_limit_hits", result.sweepLimitHits);
  out.field("hierarchy", countersJson(result.counters));
  out.field("time_step_safety", timeStepSafetyJson(scene, result.timeStepSafety));
  out.finish();
  return text;
}

void RunOutputs::commit(const SimulationResult& result) {
  if (committed_) return;
  trajectory_.close();
  check(trajectory_, "trajectory.csv");
  collisions_.close();
  check(collisions_, "collisions.csv");
  {
    const fs::path summaryPath = temporary_ / "summary.json";
    std::ofstream summary(summaryPath, std::ios::binary | std::ios::trunc);
    summary << summaryText(scene_, result);
    summary.close();
    if (!summary) fail(summaryPath, std::string("write failed: ") + std::strerror(errno));
  }

  const fs::path target = normalisedDir(dir_);
  std::error_code ec;
  if (!fs::exists(target, ec)) {
    fs::rename(temporary_, target, ec);
    if (!ec) {
      committed_ = true;
      return;
    }
    // Someone created DIR meanwhile: fall through to moving the files one by one.
    fs::create_directories(target, ec);
  }
  if (!fs::is_directory(target, ec)) fail(dir_, "exists and is not a directory");
  fs::remove(target / "summary.json", ec);  // stale summary must not outlive its CSVs
  if (ec) fail(target / "summary.json", "cannot remove the old summary: " + ec.message());
  for (const char* name : {"trajectory.csv", "collisions.csv", "summary.json"})
    renameOrFail(temporary_ / name, target / name);
  fs::remove(temporary_, ec);
  committed_ = true;
}

void writeFileAtomically(const fs::path& path, const std::string& text) {
  const fs::path target = fs::absolute(path).lexically_normal();
  std::error_code ec;
  if (fs::is_directory(target, ec)) fail(path, "is a directory");
  fs::create_directories(target.parent_path(), ec);
  if (ec) fail(target.parent_path(), "cannot create the directory: " + ec.message());
  const fs::path temporary = target.parent_path() / ("." + target.filename().string() + ".tmp-" +
                                                     std::to_string(::getpid()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) fail(temporary, std::string("cannot create: ") + std::strerror(errno));
    out << text;
    out.close();
    if (!out) {
      fs::remove(temporary, ec);
      fail(temporary, std::string("write failed: ") + std::strerror(errno));
    }
  }
  fs::rename(temporary, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    fail(path, "cannot move into place: " + ec.message());
  }
}

}  // namespace scatter::io
