// The files of `scatter simulate SCENE --out DIR` (docs/interface.md, "Commands"):
//   trajectory.csv  t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,p,q,r   one row per body per output time
//   collisions.csv  t,body_a,body_b,px,py,pz,nx,ny,nz,impulse  one row per impulse applied
//   summary.json    final bodies, counts, conservation totals, hierarchy counters
//
// Rows are streamed to disk as the run goes (memory stays bounded however long it is), into a
// temporary directory beside DIR (`.<DIR name>.tmp-XXXXXX`). Nothing appears under DIR until
// commit(): if DIR does not exist the temporary directory is renamed to it in one step;
// otherwise DIR's old summary.json is removed first, then trajectory.csv, collisions.csv and
// summary.json are renamed in, summary.json last. So a summary.json in DIR always belongs to
// complete CSVs beside it. A run that fails (exception, SimulationError) never commits, and the
// destructor removes the temporaries.
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "core/simulation.h"
#include "io/scene.h"

namespace scatter::io {

// A file could not be created, written or moved; the message names the path and the reason.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kTrajectoryHeader = "t,body,x,y,z,qw,qx,qy,qz,vx,vy,vz,p,q,r";
inline constexpr const char* kCollisionsHeader = "t,body_a,body_b,px,py,pz,nx,ny,nz,impulse";

class RunOutputs final : public SimulationObserver {
 public:
  // Creates DIR's parent directories and the temporary directory; throws OutputError if DIR
  // exists and is not a directory, or if nothing can be created there.
  RunOutputs(const Scene& scene, std::filesystem::path dir);
  ~RunOutputs() override;
  RunOutputs(const RunOutputs&) = delete;
  RunOutputs& operator=(const RunOutputs&) = delete;

  void onOutput(double time, std::span<const BodyState> states) override;
  void onCollisions(double time, const CollisionReport& report) override;

  // Writes summary.json and moves the outputs into DIR (see above); throws OutputError.
  void commit(const SimulationResult& result);

  const std::filesystem::path& temporaryDirectory() const { return temporary_; }

 private:
  void check(std::ofstream& stream, const char* name);

  const Scene& scene_;
  std::filesystem::path dir_;
  std::filesystem::path temporary_;
  std::ofstream trajectory_;
  std::ofstream collisions_;
  std::unique_ptr<char[]> trajectoryBuffer_, collisionsBuffer_;
  std::string line_;
  bool committed_ = false;
};

// The summary.json object of a finished run: scene, bodies (final states), collisions (the
// number of impulses), steps, time, energy / kinetic_energy / linear_momentum /
// angular_momentum with initial and final, sweep_limit_hits and the hierarchy counters.
std::string summaryText(const Scene& scene, const SimulationResult& result);

// Writes `text` to `path` through a temporary file beside it and a rename, creating missing
// parent directories; throws OutputError.
void writeFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace scatter::io
