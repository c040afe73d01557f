// What moving data between the two CPUs costs, the figures behind docs/performance.md's two
// states of the 2-vCPU VM: a cache line's round trip (bench/core_round_trip.h), then 2 MB of
// sequential stores by CPU 0 to lines it alone holds, to lines CPU 1 has read since CPU 0 wrote
// them (each store must take the line back from CPU 1's cache), and to lines CPU 1 wrote (they
// move over modified). A two-thread step does all three: a chunk's contacts, levers and
// spheres written by one thread are read by the other, and written again next step.
// Run: build/bench/scatter_cache_line_probe   (about a second; prints one line per figure)
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <functional>
#include <thread>
#include <vector>

#include "bench/core_round_trip.h"

namespace {

using Clock = std::chrono::steady_clock;

void onCpu(int cpu, const std::function<void()>& fn) {
  std::thread t([&] {
    scatter::bench::pinThisThreadTo(cpu);
    fn();
  });
  t.join();
}

double storeMicroseconds(std::vector<double>& lines) {
  const auto start = Clock::now();
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i] = static_cast<double>(i) * 0.5;
  return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

double sum(const std::vector<double>& lines) {
  double total = 0.0;
  for (std::size_t i = 0; i < lines.size(); i += 8) total += lines[i];  // a load a line
  return total;
}

}  // namespace

int main() {
  std::printf("round trip CPU 0 <-> 1: %.0f ns\n",
              scatter::bench::coreRoundTripNs(0, 1, 100000));
  std::vector<double> lines((2u << 20) / sizeof(double), 1.0);
  volatile double sink = 0.0;
  std::array<double, 5> own{}, readByOther{}, writtenByOther{};
  for (int run = 0; run < 5; ++run) {
    onCpu(0, [&] {
      storeMicroseconds(lines);
      own[run] = storeMicroseconds(lines);
    });
    onCpu(1, [&] { sink = sum(lines); });
    onCpu(0, [&] { readByOther[run] = storeMicroseconds(lines); });
    onCpu(1, [&] { storeMicroseconds(lines); });
    onCpu(0, [&] { writtenByOther[run] = storeMicroseconds(lines); });
  }
  const auto median = [](std::array<double, 5> v) {
    std::sort(v.begin(), v.end());
    return v[2];
  };
  std::printf("2 MB of stores on CPU 0 (medians of 5): %.0f us to its own lines, %.0f us to "
              "lines CPU 1 has read, %.0f us to lines CPU 1 wrote\n",
              median(own), median(readByOther), median(writtenByOther));
  return 0;
}
