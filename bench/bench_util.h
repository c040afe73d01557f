#pragma once

#include <benchmark/benchmark.h>

namespace scatter::bench {

// Reports the CPU time per pair (the "per_pair" column, shown as e.g. "1.07ns"; seconds in
// the JSON output) and pairs/s (items_per_second) for a benchmark whose every iteration
// handles `pairs` pairs.
inline void reportPerPair(benchmark::State& state, long pairs) {
  state.SetItemsProcessed(state.iterations() * pairs);
  state.counters["per_pair"] =
      benchmark::Counter(static_cast<double>(pairs),
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace scatter::bench
