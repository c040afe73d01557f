// A progress bar on standard error for `scatter simulate`, drawn only when standard error is a
// terminal and --quiet is not given; redrawn at most ten times a second, so that it costs
// nothing measurable per step.
#pragma once

#include <chrono>
#include <cstdint>

#include "core/simulation.h"

namespace scatter::app {

class ProgressBar final : public SimulationObserver {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  ~ProgressBar() override { finish(); }

  void onProgress(std::int64_t step, std::int64_t steps) override;
  // Ends the bar's line (idempotent).
  void finish();

  // Whether a bar is drawn: stderr is a terminal and not quiet.
  static bool wanted(bool quiet);

 private:
  void draw(std::int64_t step, std::int64_t steps);

  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace scatter::app
