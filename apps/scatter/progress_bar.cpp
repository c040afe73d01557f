#include "apps/scatter/progress_bar.h"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace scatter::app {

bool ProgressBar::wanted(bool quiet) { return !quiet && ::isatty(STDERR_FILENO) == 1; }

void ProgressBar::onProgress(std::int64_t step, std::int64_t steps) {
  if (!enabled_) return;
  // Look at the clock only every 64 steps (and at the end).
  if (step % 64 != 0 && step != steps) return;
  const auto now = std::chrono::steady_clock::now();
  if (step != steps && drawn_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  draw(step, steps);
}

void ProgressBar::draw(std::int64_t step, std::int64_t steps) {
  constexpr int kWidth = 40;
  const double fraction = steps > 0 ? static_cast<double>(step) / static_cast<double>(steps) : 1.0;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, ' ');
  std::fprintf(stderr, "\r[%s] %5.1f%%  step %lld/%lld", bar.c_str(), 100.0 * fraction,
               static_cast<long long>(step), static_cast<long long>(steps));
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (!drawn_) return;
  std::fputc('\n', stderr);
  drawn_ = false;
}

}  // namespace scatter::app
