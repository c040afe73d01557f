// How long a cache line takes to go from one CPU to another and back: two threads pinned to
// CPUs a and b pass a counter `roundTrips` times. On the 2-vCPU VM of docs/performance.md it
// tells which of its two states a run fell in (about 105 ns in the one where two threads gain
// 1.6x on spheres, 320-440 ns in the one where they gain nothing), so the scale benchmark
// records it beside every step it times.
#pragma once

namespace scatter::bench {

// Nanoseconds a round trip (median of five runs of roundTrips / 5); NaN where either CPU cannot
// be pinned (fewer CPUs, or an affinity mask that leaves them out).
double coreRoundTripNs(int cpuA, int cpuB, int roundTrips);

// Pins the calling thread to `cpu`; false where it cannot be.
bool pinThisThreadTo(int cpu);

}  // namespace scatter::bench
