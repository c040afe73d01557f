// A picture of a run: the x-z paths of every body (inertial x to the right, z up, equal scales),
// the bodies' outlines at five evenly spaced instants (each chain sphere drawn as its circle in
// the x-z plane: their union is the chain's silhouette), the points where impulses were
// applied, a legend with the body names, and axes with scale labels. Plain SVG text, no
// dependencies.
//
// Memory is bounded however long the run: each body keeps at most 2 * kMaxPathPoints path
// points (when full, every other point is dropped and only every 2nd, 4th, ... output is
// kept from then on; the latest output is always drawn), at most kMaxMarkers collision points,
// and five sets of poses.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/simulation.h"
#include "io/scene.h"

namespace scatter::io {

class TrajectoryPicture final : public SimulationObserver {
 public:
  static constexpr std::size_t kMaxPathPoints = 2000;
  static constexpr std::size_t kMaxMarkers = 2000;
  static constexpr int kInstants = 5;

  // The outlines are drawn at t = k * duration / 4, k = 0..4 (at the first output at or after
  // each of those times).
  TrajectoryPicture(const Scene& scene, double duration);

  void onOutput(double time, std::span<const BodyState> states) override;
  void onCollisions(double time, const CollisionReport& report) override;

  std::string svg() const;

  // Stored path points per body (for tests of the decimation).
  std::size_t storedPoints() const { return times_.size(); }

 private:
  struct Snapshot {
    double time;
    std::vector<BodyState> states;
  };
  struct Point {
    double x, z;
  };

  const Scene& scene_;
  double duration_;
  // Path: times_[k] and paths_[body][k].
  std::vector<double> times_;
  std::vector<std::vector<Point>> paths_;
  std::size_t stride_ = 1;                                       // keep every stride_-th output
  std::size_t outputs_ = 0;                                      // outputs seen
  std::optional<std::pair<double, std::vector<Point>>> latest_;  // the last output, always drawn
  std::vector<Snapshot> snapshots_;
  int nextInstant_ = 0;
  std::vector<Point> markers_;
  std::size_t markersDropped_ = 0;
};

}  // namespace scatter::io
