// Issue 5: a whole collision step at N = 10^3, 10^4, 72,200 and 10^6 bodies (spheres and
// 12-sphere chains, ~0.5 bounding-sphere neighbours per body; bench/scale_scene.h), scatter's
// service on 1 and 2 threads against FCL 0.7's DynamicAABBTree managers and Bullet 3.24's
// btCollisionWorld (btDbvtBroadphase; a btCompoundShape of the 12 spheres for a chain), all in
// one binary, so that ratios are taken in the same run.
//
// What a step is for each method: bench/scale_peers.h. Between steps every method moves all
// bodies between two pose sets a few mm apart (the state copy is outside the timing). Times
// are wall clock (UseRealTime), as the service's threads work while the main thread waits.
// per_body: a step's time over N. heap_per_body: the heap growth (glibc mallinfo2) of building
// the method's world and running one step, over N, without the scene's own states.
// service_bytes_per_body: what CollisionService::memory() counts (records, interned tables,
// kept scratch). BM_Paired_Step runs the methods side by side, step by step, for the ratios.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "bench/core_round_trip.h"
#include "bench/scale_peers.h"
#include "bench/scale_scene.h"
#include "core/collision_service.h"
#include "core/host_integrator.h"
#include "core/thread_pool.h"

namespace scatter::bench {
namespace {

ScaleBody bodyOf(const benchmark::State& state) { return static_cast<ScaleBody>(state.range(0)); }

void reportStep(benchmark::State& state, int n, std::size_t heapBytes, long contacts) {
  state.counters["per_body"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["heap_per_body"] = static_cast<double>(heapBytes) / n;
  state.counters["contacts"] = static_cast<double>(contacts);
}

// round_trip_ns, round_trip_after_ns: a cache line's round trip between CPUs 0 and 1 just
// before the timed steps and just after (bench/core_round_trip.h), which on the 2-vCPU VM says
// which of its states the figures come from. Taken once the pool's threads have stopped polling
// for work (ThreadPool::kDefaultSpin), so that none competes for a CPU with the probe.
double idleRoundTripNs() {
  std::this_thread::sleep_for(ThreadPool::kDefaultSpin * 3);
  return coreRoundTripNs(0, 1, 20000);
}

long minorPageFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

// faults_per_step: minor page faults in the steps (first touches of fresh memory), which the
// VM charged about 2.7 us each.
template <class Method>
void runSteps(benchmark::State& state, Method& method) {
  int poseSet = 1;
  long faults = 0;
  for (auto _ : state) {
    state.PauseTiming();
    method.pose(poseSet);
    poseSet ^= 1;
    const long faultsBefore = minorPageFaults();
    state.ResumeTiming();
    method.step();
    state.PauseTiming();
    faults += minorPageFaults() - faultsBefore;
    state.ResumeTiming();
  }
  state.counters["faults_per_step"] =
      static_cast<double>(faults) / static_cast<double>(state.iterations());
}

// One scatter step family: `scene`'s bodies on state.range(2) threads, the host's writes
// between steps on the calling thread or on the service's (ScatterStep::setHostOnServiceThreads).
void stepScatter(benchmark::State& state, const ScaleScene& scene, bool hostOnServiceThreads) {
  const int n = static_cast<int>(state.range(1));
  CollisionSettings settings;
  settings.threads = static_cast<int>(state.range(2));
  ScatterStep method(scene, n, settings);
  method.setHostOnServiceThreads(hostOnServiceThreads);
  const std::int64_t rebuildsBefore = method.service().pairListRebuilds();
  state.counters["round_trip_ns"] = idleRoundTripNs();
  runSteps(state, method);
  state.counters["round_trip_after_ns"] = idleRoundTripNs();
  reportStep(state, n, method.heapBytes(), method.contacts());
  state.counters["impulses"] = static_cast<double>(method.impulses());
  state.counters["rebuilds_per_step"] =
      static_cast<double>(method.service().pairListRebuilds() - rebuildsBefore) /
      static_cast<double>(state.iterations());
  state.counters["service_bytes_per_body"] =
      static_cast<double>(method.service().memory().total()) / n;
}

void BM_Step_Scatter(benchmark::State& state) {
  stepScatter(state, scaleScene(bodyOf(state), static_cast<int>(state.range(1))), false);
}

// BM_Step_Scatter on the same bodies numbered in space order (scaleSceneInSpaceOrder): what a
// host that renumbers its bodies (geometry/spatial_order.h) gets, against the generator's
// random numbering above. The contacts are the same pairs under other ids.
void BM_StepSpaceOrdered_Scatter(benchmark::State& state) {
  stepScatter(state, scaleSceneInSpaceOrder(bodyOf(state), static_cast<int>(state.range(1))),
              false);
}

// BM_Step_Scatter with the host's per-body writes (the pose copy between steps, untimed) run on
// the service's threads (CollisionService::parallelForBodies), as a host whose integrator runs
// there would: each thread then finds in its own cache the states it wrote. order 0: the
// generator's numbering; 1: space order (scaleSceneInSpaceOrder).
void BM_StepHostOnThreads_Scatter(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  stepScatter(state,
              state.range(3) == 0 ? scaleScene(bodyOf(state), n)
                                  : scaleSceneInSpaceOrder(bodyOf(state), n),
              true);
}
BENCHMARK(BM_StepHostOnThreads_Scatter)
    ->ArgNames({"body", "bodies", "threads", "order"})
    ->ArgsProduct({{0, 1}, {72200, 1000000}, {1, 2}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The same step under other motions, to show what the kept pair list (core/pair_list.h) is
// worth and what it costs: motion 0, the two pose sets of BM_Step_Scatter with the list rebuilt
// every step (pairListSkin = 0, no coherence used: what the grid alone costs); motion 1, a
// host's motion, every body moved by 1 ms of its velocity (0.6-1.7 mm) before each step, so the
// list expires every few steps and its rebuilds are averaged in. rebuilds_per_step: how often.
void BM_StepMotion_Scatter(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const ScaleScene& scene = scaleScene(bodyOf(state), n);
  const int motion = static_cast<int>(state.range(3));
  CollisionSettings settings;
  settings.threads = static_cast<int>(state.range(2));
  if (motion == 0) settings.pairListSkin = 0.0;
  ScatterStep method(scene, n, settings);
  CollisionService& service = method.service();
  const std::int64_t rebuildsBefore = service.pairListRebuilds();
  int poseSet = 1;
  for (auto _ : state) {
    state.PauseTiming();
    if (motion == 0) {
      method.pose(poseSet);
      poseSet ^= 1;
    } else {
      for (BodyState& b : method.states()) b.positionInertial += 1e-3 * b.velocityInertial;
    }
    state.ResumeTiming();
    method.step();
  }
  state.counters["per_body"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["rebuilds_per_step"] =
      static_cast<double>(service.pairListRebuilds() - rebuildsBefore) /
      static_cast<double>(state.iterations());
}
BENCHMARK(BM_StepMotion_Scatter)
    ->ArgNames({"body", "bodies", "threads", "motion"})
    ->ArgsProduct({{0, 1}, {72200, 1000000}, {1, 2}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

template <class Manager>
void BM_Step_Fcl(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  FclStep<Manager> method(scaleScene(bodyOf(state), n), n);
  runSteps(state, method);
  reportStep(state, n, method.heapBytes(), method.contacts());
}

#ifdef SCATTER_HAVE_BULLET
void BM_Step_Bullet(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  BulletStep method(scaleScene(bodyOf(state), n), n);
  runSteps(state, method);
  reportStep(state, n, method.heapBytes(), method.contacts());
}
#endif

// The targets' ratios from one run, step by step: each iteration steps every method once
// (scatter on 1 and 2 threads, FCL's DynamicAABBTree_Array, Bullet), the order rotated from one
// iteration to the next, each on the same pose set, and times each step (steady clock, the
// state copies outside). A ratio counter is the median over the iterations of that iteration's
// ratio, so a slow phase of the machine moves both sides of it. Each method's steps run
// between the others' (as in a host, whose integrator runs between two collision steps), so
// no method finds its data in cache from its own previous step.
void BM_Paired_Step(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const ScaleScene& scene = scaleScene(bodyOf(state), n);
  CollisionSettings one, two;
  one.threads = 1;
  two.threads = 2;
  ScatterStep scatter1(scene, n, one), scatter2(scene, n, two);
  FclArrayStep fcl(scene, n);
  std::vector<std::function<void(int)>> poses = {[&](int k) { scatter1.pose(k); },
                                                 [&](int k) { scatter2.pose(k); },
                                                 [&](int k) { fcl.pose(k); }};
  std::vector<std::function<void()>> steps = {[&] { scatter1.step(); }, [&] { scatter2.step(); },
                                              [&] { fcl.step(); }};
#ifdef SCATTER_HAVE_BULLET
  BulletStep bullet(scene, n);
  poses.push_back([&](int k) { bullet.pose(k); });
  steps.push_back([&] { bullet.step(); });
#endif
  const std::size_t methods = steps.size();
  std::vector<std::vector<double>> seconds(methods);
  using Clock = std::chrono::steady_clock;
  int poseSet = 1, first = 0;
  state.counters["round_trip_ns"] = idleRoundTripNs();
  for (auto _ : state) {
    for (std::size_t m = 0; m < methods; ++m) {
      const std::size_t k = (first + m) % methods;
      poses[k](poseSet);
      const auto t0 = Clock::now();
      steps[k]();
      seconds[k].push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    poseSet ^= 1;
    first = (first + 1) % static_cast<int>(methods);
  }
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const auto medianRatio = [&](std::size_t top, std::size_t bottom) {
    std::vector<double> r(seconds[top].size());
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = seconds[top][i] / seconds[bottom][i];
    return median(r);
  };
  state.counters["scatter_1t_ms"] = 1e3 * median(seconds[0]);
  state.counters["scatter_2t_ms"] = 1e3 * median(seconds[1]);
  state.counters["fcl_array_ms"] = 1e3 * median(seconds[2]);
  state.counters["fcl_array_over_1t"] = medianRatio(2, 0);
  state.counters["speedup_2t"] = medianRatio(0, 1);
  state.counters["round_trip_after_ns"] = idleRoundTripNs();
#ifdef SCATTER_HAVE_BULLET
  state.counters["bullet_ms"] = 1e3 * median(seconds[3]);
  state.counters["bullet_over_1t"] = medianRatio(3, 0);
#endif
  state.counters["contacts"] = static_cast<double>(scatter1.contacts());
}

// The overhead claim: the share of a step the service takes next to the host integrator
// (core/host_integrator.h, RK4 attitude, exact translation) at 72,200 chains, sparse (0.05
// neighbours) and dense (4 neighbours). Each iteration integrates every body by 1 ms, then
// calls collide(); both are timed and collision_share = collide / (integrate + collide).
void BM_Overhead_HostStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const double neighbours = static_cast<double>(state.range(2)) / 100.0;
  const ScaleScene& scene = scaleScene(bodyOf(state), n, neighbours);
  CollisionService service;
  service.reserveBodies(n);
  for (int i = 0; i < n; ++i) service.addBody(scene.shape, scene.mass);
  std::vector<BodyState> states = scene.states[0];
  const Vec3 gravity(0, 0, -9.81);
  double integrateSeconds = 0, collideSeconds = 0;
  long contacts = 0;
  CollisionReport report;
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) integrateBody(states[i], scene.mass, gravity, 1e-3);
    const auto t1 = Clock::now();
    service.collide(states, report);
    const auto t2 = Clock::now();
    integrateSeconds += std::chrono::duration<double>(t1 - t0).count();
    collideSeconds += std::chrono::duration<double>(t2 - t1).count();
    contacts = static_cast<long>(report.contacts.size());
  }
  const double steps = static_cast<double>(state.iterations());
  state.counters["integrate_ms"] = 1e3 * integrateSeconds / steps;
  state.counters["collide_ms"] = 1e3 * collideSeconds / steps;
  state.counters["collision_share"] = collideSeconds / (integrateSeconds + collideSeconds);
  state.counters["contacts"] = static_cast<double>(contacts);
}

// Bullet's world holds about 10 kB per sphere here (its fat AABBs, 5 cm of DBVT margin and
// 2 cm of contact threshold around 5 cm spheres, make many pair-cache entries, each with a
// collision algorithm), 10 GB at 10^6: that one case is left out of the shared machine's run.
void scaleArgs(benchmark::internal::Benchmark* b, bool threads, bool bullet = false) {
  b->ArgNames({"body", "bodies", "threads"});
  for (int body : {0, 1})
    for (int n : {1000, 10000, 72200, 1000000})
      for (int t : {1, 2})
        if ((threads || t == 1) && !(bullet && body == 0 && n == 1000000)) b->Args({body, n, t});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_Step_Scatter)->Apply([](auto* b) { scaleArgs(b, true); });
BENCHMARK(BM_StepSpaceOrdered_Scatter)->Apply([](auto* b) { scaleArgs(b, true); });
BENCHMARK(BM_Step_Fcl<fcl::DynamicAABBTreeCollisionManagerd>)
    ->Apply([](auto* b) { scaleArgs(b, false); });
BENCHMARK(BM_Step_Fcl<fcl::DynamicAABBTreeCollisionManager_Arrayd>)
    ->Apply([](auto* b) { scaleArgs(b, false); });
#ifdef SCATTER_HAVE_BULLET
BENCHMARK(BM_Step_Bullet)->Apply([](auto* b) { scaleArgs(b, false, true); });
#endif
BENCHMARK(BM_Paired_Step)
    ->ArgNames({"body", "bodies"})
    ->ArgsProduct({{0, 1}, {72200}})
    ->Iterations(40)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Overhead_HostStep)
    ->ArgNames({"body", "bodies", "neighbours_x100"})
    ->Args({1, 72200, 5})
    ->Args({1, 72200, 400})
    ->Args({0, 72200, 5})
    ->Args({0, 72200, 400})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace scatter::bench
