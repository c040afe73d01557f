#include "bench/core_round_trip.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

namespace scatter::bench {
namespace {

// The counter on a line of its own: the other thread waits for odd values, this one for even.
double oneRun(int cpuA, int cpuB, int roundTrips) {
  alignas(64) std::atomic<int> counter{0};
  std::atomic<bool> pinnedB{false}, failedB{false}, stop{false};
  std::thread other([&] {
    if (!pinThisThreadTo(cpuB)) {
      failedB = true;
      return;
    }
    pinnedB = true;
    for (int i = 0; i < roundTrips; ++i) {
      while (counter.load(std::memory_order_acquire) != 2 * i + 1)
        if (stop.load(std::memory_order_relaxed)) return;
      counter.store(2 * i + 2, std::memory_order_release);
    }
  });
  while (!pinnedB && !failedB) std::this_thread::yield();
  if (failedB) {
    other.join();
    return std::nan("");
  }
  cpu_set_t before;
  pthread_getaffinity_np(pthread_self(), sizeof before, &before);
  if (!pinThisThreadTo(cpuA)) {
    stop = true;
    other.join();
    return std::nan("");
  }
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < roundTrips; ++i) {
    counter.store(2 * i + 1, std::memory_order_release);
    while (counter.load(std::memory_order_acquire) != 2 * i + 2) {
    }
  }
  const double ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() /
      roundTrips;
  other.join();
  pthread_setaffinity_np(pthread_self(), sizeof before, &before);  // the caller's as it was
  return ns;
}

}  // namespace

bool pinThisThreadTo(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

double coreRoundTripNs(int cpuA, int cpuB, int roundTrips) {
  if (cpuA == cpuB || roundTrips < 5) return std::nan("");
  std::array<double, 5> runs;
  for (double& run : runs) {
    run = oneRun(cpuA, cpuB, roundTrips / 5);
    if (std::isnan(run)) return run;
  }
  std::sort(runs.begin(), runs.end());
  return runs[2];
}

}  // namespace scatter::bench
