// A whole CollisionService::collide on a small scene, for reference.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench/bench_util.h"
#include "bench/poses.h"
#include "core/collision_service.h"
#include "core/mass_properties.h"

namespace scatter::bench {
namespace {

// N copies of the benchmark body, uniform in a cube sized for about one contact per ten
// bodies, random attitudes, velocities and spins. Every iteration restores the states (the
// copy of N states is part of the time, a few ns per body) and calls collide().
void BM_Service_Collide(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& shape = cylinderShapePtr();
  const MassProperties mass = makeMassProperties(
      1.7, Vec3(0.0008, 0.013, 0.013).asDiagonal().toDenseMatrix());
  CollisionService service;
  std::mt19937_64 rng(kSeed);
  const double side = 0.45 * std::cbrt(static_cast<double>(n));
  std::uniform_real_distribution<double> pos(0.0, side), u(-1.0, 1.0);
  std::vector<BodyState> initial(n);
  for (BodyState& s : initial) {
    service.addBody(shape, mass);
    s.positionInertial = Vec3(pos(rng), pos(rng), pos(rng));
    s.orientation = Quat(randomRotation(rng));
    s.velocityInertial = Vec3(u(rng), u(rng), u(rng));
    s.omegaBody = 10.0 * Vec3(u(rng), u(rng), u(rng));
  }
  std::vector<BodyState> states = initial;
  CollisionReport report;
  for (auto _ : state) {
    states = initial;
    report = service.collide(states);
    benchmark::DoNotOptimize(report.impulses.data());
  }
  state.counters["candidate_pairs"] = static_cast<double>(report.counters.broadphase.pairsPassed);
  state.counters["element_tests"] = static_cast<double>(report.counters.element.pairsIn);
  state.counters["contacts"] = static_cast<double>(report.contacts.size());
  state.counters["per_body"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Service_Collide)->ArgName("bodies")->Arg(100)->Arg(1000);

}  // namespace
}  // namespace scatter::bench
