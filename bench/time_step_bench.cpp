// Time-step safety (issue 4 item 5): what the tunnelling check costs a step, and what the
// continuous check saves, each against its peer in the same run.
//
// Cost, sparse scene (N = 1000 submunition-sized chains, mean spacing ~1 m, few contacts):
//   BM_Risks_Slow     tunnellingRisks with every body slow (10 m/s, dt = 1 ms): the O(N) exit;
//   BM_Risks_Fast     the same with 1 body in 10 at 300 m/s: the swept-sphere grid runs;
//   BM_Collide_Sparse the end-of-step CollisionService::collide of the same states: the peer.
// Saving, 50 pairs of 1 cm spheres closing at 200 m/s (thickness 2 cm), 0.02 s simulated:
//   BM_Run_SmallSteps dt = 5e-5 s, the largest step whose travel stays under half the
//                     thickness (no pair at risk, nothing tunnels), plain host loop;
//   BM_Run_Continuous dt = 1e-3 s (20 x larger, 0.2 m a step) with continuousCollision on;
//   BM_Run_LargeSteps dt = 1e-3 s without the check: the pairs pass through (impulses = 0).
// Price of the extremes fixes in the host integrator: BM_Integrate_Plain / _Refined / _HighSpin.
// Rerun: build/bench/scatter_time_step_bench --benchmark_repetitions=9
//   --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench/poses.h"
#include "core/host_integrator.h"
#include "core/simulation.h"
#include "core/time_step_safety.h"

namespace scatter::bench {
namespace {

struct Sparse {
  CollisionService service;
  std::vector<BodyState> states;
};

Sparse sparseScene(int n, bool someFast) {
  Sparse s;
  const auto& shape = cylinderShapePtr();
  const MassProperties mass = makeMassProperties(1.7, Vec3(0.0008, 0.013, 0.013).asDiagonal().toDenseMatrix());
  std::mt19937_64 rng(kSeed);
  const double side = 1.0 * std::cbrt(static_cast<double>(n));
  std::uniform_real_distribution<double> pos(0.0, side), u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) {
    s.service.addBody(shape, mass);
    BodyState b;
    b.positionInertial = Vec3(pos(rng), pos(rng), pos(rng));
    b.orientation = Quat(randomRotation(rng));
    const Vec3 direction = Vec3(u(rng), u(rng), u(rng)).normalized();
    b.velocityInertial = direction * (someFast && i % 10 == 0 ? 300.0 : 10.0);
    b.omegaBody = 10.0 * Vec3(u(rng), u(rng), u(rng));
    s.states.push_back(b);
  }
  return s;
}

void risks(benchmark::State& state, bool someFast) {
  const Sparse s = sparseScene(static_cast<int>(state.range(0)), someFast);
  std::size_t found = 0;
  for (auto _ : state) {
    const auto r = tunnellingRisks(s.service, s.states, 1e-3);
    found = r.size();
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["pairs_at_risk"] = static_cast<double>(found);
}
void BM_Risks_Slow(benchmark::State& state) { risks(state, false); }
void BM_Risks_Fast(benchmark::State& state) { risks(state, true); }

void BM_Collide_Sparse(benchmark::State& state) {
  Sparse s = sparseScene(static_cast<int>(state.range(0)), false);
  const std::vector<BodyState> initial = s.states;
  std::size_t contacts = 0;
  for (auto _ : state) {
    s.states = initial;
    const CollisionReport r = s.service.collide(s.states);
    contacts = r.contacts.size();
    benchmark::DoNotOptimize(r.impulses.data());
  }
  state.counters["contacts"] = static_cast<double>(contacts);
}
BENCHMARK(BM_Risks_Slow)->ArgName("bodies")->Arg(1000);
BENCHMARK(BM_Risks_Fast)->ArgName("bodies")->Arg(1000);
BENCHMARK(BM_Collide_Sparse)->ArgName("bodies")->Arg(1000);

// 50 head-on pairs of 1 cm spheres along x, 1 m apart in y and z, each pair 0.5 m apart and
// closing at 200 m/s: they meet at t = 2.4 ms and are 2 m apart again by t = 0.02 s.
Sparse fastPairs() {
  Sparse s;
  const auto ball = makeChainShape(makeSingleSphere(0.01));
  const MassProperties mass = makeMassProperties(1.0, Mat3::Identity() * 4e-5);
  for (int p = 0; p < 50; ++p) {
    const Vec3 lane(0.0, 1.0 * (p % 7), 1.0 * (p / 7));
    for (double side : {-1.0, 1.0}) {
      s.service.addBody(ball, mass);
      BodyState b;
      b.positionInertial = lane + Vec3(0.25 * side, 0, 0);
      b.velocityInertial = Vec3(-100.0 * side, 0, 0);
      s.states.push_back(b);
    }
  }
  return s;
}

void run(benchmark::State& state, double dt, bool continuous) {
  Sparse s = fastPairs();
  SimulationSettings settings;
  settings.duration = 0.02;
  settings.timeStep = dt;
  settings.continuousCollision = continuous;
  SimulationObserver none;
  SimulationResult r;
  for (auto _ : state) {
    r = runSimulation(s.service, s.states, settings, none);
    benchmark::DoNotOptimize(r.finalStates.data());
  }
  state.counters["impulses"] = static_cast<double>(r.impulses);
  state.counters["steps"] = static_cast<double>(r.steps);
  state.counters["steps_at_risk"] = static_cast<double>(r.timeStepSafety.stepsAtRisk);
}
void BM_Run_SmallSteps(benchmark::State& state) { run(state, 5e-5, false); }
void BM_Run_Continuous(benchmark::State& state) { run(state, 1e-3, true); }
void BM_Run_LargeSteps(benchmark::State& state) { run(state, 1e-3, false); }
BENCHMARK(BM_Run_SmallSteps)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Run_Continuous)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Run_LargeSteps)->Unit(benchmark::kMicrosecond);

// The host integrator's price for the extremes fixes, one body-step each: a well-conditioned
// body at |w| dt = 0.01 (one RK4 step, plain J), a rod tensor of cond 1e6 (w = J H refined in
// every stage), and |w| dt = 0.5 (25 substeps).
void integrate(benchmark::State& state, double condition, double rotationPerStep) {
  const MassProperties mass = makeMassProperties(1.0, Vec3(1.0 / condition, 1.0, 1.0 + 0.5 / condition).asDiagonal().toDenseMatrix());
  BodyState s;
  s.omegaBody = Vec3(0.3, 5.0, 0.4);
  const double dt = rotationPerStep / s.omegaBody.norm();
  const BodyState initial = s;
  int k = 0;
  for (auto _ : state) {
    if (++k == 1000) {  // keep the motion near its start
      s = initial;
      k = 0;
    }
    integrateBody(s, mass, Vec3::Zero(), dt);
    benchmark::DoNotOptimize(s.omegaBody.data());
  }
}
void BM_Integrate_Plain(benchmark::State& state) { integrate(state, 2.0, 0.01); }
void BM_Integrate_Refined(benchmark::State& state) { integrate(state, 1e6, 0.01); }
void BM_Integrate_HighSpin(benchmark::State& state) { integrate(state, 2.0, 0.5); }
BENCHMARK(BM_Integrate_Plain);
BENCHMARK(BM_Integrate_Refined);
BENCHMARK(BM_Integrate_HighSpin);

}  // namespace
}  // namespace scatter::bench
