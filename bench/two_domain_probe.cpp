// What two threads could gain on a step if they shared no data: the scale benchmark's scene
// (bench/scale_scene.h) cut in two by space (at the median x), each half a service of its own
// on one thread, the two run at once on CPUs 0 and 1, step by step in lockstep, against the
// whole scene's service on one thread. It is an upper bound for a step split into spatial
// domains: the pairs across the cut are not tested, and nothing is merged afterwards.
//
// Two forms of the halves:
// - own arrays: each half's states in an array its thread allocated and writes (no line of one
//   is ever in the other CPU's cache);
// - gathered: the host keeps one array in the generator's numbering (random in space), written
//   before each step (untimed) as a host's integrator would; each thread copies its half's
//   states out of it (prefetching), steps, and writes back the velocities and angular rates its
//   impulses changed, all inside the timing. This is what a service that splits the work by
//   space would do with a host's states. The host's writes come from the main thread (CPU 0),
//   or from each half's own thread for its half's bodies (a host integrating on the service's
//   threads, domain by domain).
//
// On the 2-vCPU VM this separates what the machine does from what the step's sharing costs
// (docs/performance.md, issue 5): in its slow state, where a two-thread step gains nothing,
// the halves ran at 2.1x the whole.
//
// Run: build/bench/scatter_two_domain_probe [bodies=72200] [chains=0] [steps=300] [rounds=3]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <utility>
#include <vector>

#include "bench/core_round_trip.h"
#include "bench/scale_scene.h"
#include "core/collision_service.h"

namespace {

using namespace scatter;
using namespace scatter::bench;
using Clock = std::chrono::steady_clock;

// Two threads meet here once a step (sense-reversing, spinning: a step is a millisecond).
class SpinBarrier {
 public:
  void arriveAndWait() {
    const int sense = sense_.load(std::memory_order_relaxed);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == 1) {
      arrived_.store(0, std::memory_order_relaxed);
      sense_.store(sense ^ 1, std::memory_order_release);
    } else {
      while (sense_.load(std::memory_order_acquire) == sense) {
      }
    }
  }

 private:
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<int> sense_{0};
};

struct Half {
  std::vector<int> ids;  // increasing
};

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

// Milliseconds a step, median: the whole scene on one thread, stepping the host's array.
double wholeStep(const ScaleScene& scene, int steps) {
  const int n = static_cast<int>(scene.states[0].size());
  CollisionService service;
  service.reserveBodies(n);
  for (int i = 0; i < n; ++i) service.addBody(scene.shape, scene.mass);
  std::vector<BodyState> host = scene.states[1];
  CollisionReport report;
  service.collide(host, report);
  std::vector<double> times;
  for (int s = 0; s < steps; ++s) {
    const std::vector<BodyState>& pose = scene.states[s & 1];
    std::copy(pose.begin(), pose.end(), host.begin());
    const auto start = Clock::now();
    service.collide(host, report);
    times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return median(times);
}

// Milliseconds a step, median, of the two halves at once (a step ends when both have).
enum class HostWrites { kNone, kMainThread, kHalfThread };
double halvesStep(const ScaleScene& scene, const Half (&halves)[2], HostWrites hostWrites,
                  int steps) {
  const bool gathered = hostWrites != HostWrites::kNone;
  std::vector<BodyState> host = scene.states[1];  // written by this (the main) thread
  SpinBarrier barrier;
  std::vector<double> times;
  const auto run = [&](int t) {
    pinThisThreadTo(t);
    const Half& half = halves[t];
    const std::size_t m = half.ids.size();
    CollisionService service;
    service.reserveBodies(static_cast<int>(m));
    for (std::size_t k = 0; k < m; ++k) service.addBody(scene.shape, scene.mass);
    std::vector<BodyState> states(m), poses[2];
    for (int p = 0; p < 2; ++p)
      for (int id : half.ids) poses[p].push_back(scene.states[p][id]);
    CollisionReport report;
    states = poses[1];
    service.collide(states, report);
    for (int s = 0; s < steps; ++s) {
      const std::vector<BodyState>& pose = scene.states[s & 1];
      if (hostWrites == HostWrites::kMainThread && t == 0)
        std::copy(pose.begin(), pose.end(), host.begin());
      if (hostWrites == HostWrites::kHalfThread)
        for (int id : half.ids) host[id] = pose[id];
      if (!gathered) std::copy(poses[s & 1].begin(), poses[s & 1].end(), states.begin());
      barrier.arriveAndWait();
      const auto start = Clock::now();
      if (gathered) {
        for (std::size_t k = 0; k < m; ++k) {
          if (k + 8 < m) {
            const char* ahead = reinterpret_cast<const char*>(&host[half.ids[k + 8]]);
            __builtin_prefetch(ahead);
            __builtin_prefetch(ahead + sizeof(BodyState) - 1);
          }
          states[k] = host[half.ids[k]];
        }
      }
      service.collide(states, report);
      if (gathered)
        for (const AppliedImpulse& a : report.impulses)
          for (const BodyId local : {a.bodyA, a.bodyB}) {
            BodyState& to = host[half.ids[local]];
            to.velocityInertial = states[local].velocityInertial;
            to.omegaBody = states[local].omegaBody;
          }
      barrier.arriveAndWait();
      if (t == 0)
        times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }
  };
  std::thread other(run, 1);
  run(0);
  other.join();
  return median(times);
}

// The halves' contacts on pose set 0, in the scene's ids, against the whole's: they must be
// the whole's contacts between two bodies of one half (the probe's check of its own split; a
// pair's contact depends only on its two bodies).
bool halvesFindTheWholesContacts(const ScaleScene& scene, const Half (&halves)[2],
                                 const std::vector<char>& inFirst) {
  const auto contactsOf = [&](const std::vector<int>& ids) {
    CollisionService service;
    for (std::size_t k = 0; k < ids.size(); ++k) service.addBody(scene.shape, scene.mass);
    std::vector<BodyState> states;
    for (int id : ids) states.push_back(scene.states[0][id]);
    std::vector<std::pair<int, int>> pairs;
    for (const Contact& c : service.findContacts(states))
      pairs.emplace_back(ids[c.bodyA], ids[c.bodyB]);
    return pairs;
  };
  std::vector<int> all(scene.states[0].size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<std::pair<int, int>> expected;
  for (const auto& [a, b] : contactsOf(all))
    if (inFirst[a] == inFirst[b]) expected.emplace_back(a, b);
  std::vector<std::pair<int, int>> found = contactsOf(halves[0].ids);
  for (const auto& pair : contactsOf(halves[1].ids)) found.push_back(pair);
  std::sort(found.begin(), found.end());
  std::printf("contacts within a half: %zu (whole scene %s)\n", expected.size(),
              found == expected ? "the same" : "DIFFERENT");
  return found == expected;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 72200;
  const ScaleBody body =
      argc > 2 && std::atoi(argv[2]) != 0 ? ScaleBody::kChain : ScaleBody::kSphere;
  const int steps = argc > 3 ? std::atoi(argv[3]) : 300;
  const int rounds = argc > 4 ? std::atoi(argv[4]) : 3;
  if (n < 2 || steps < 1 || rounds < 1) {
    std::fprintf(stderr, "usage: %s [bodies >= 2] [chains 0|1] [steps >= 1] [rounds >= 1]\n",
                 argv[0]);
    return 2;
  }
  const ScaleScene& scene = scaleScene(body, n);
  // The cut: the median x, ties broken by id, so that the halves are a function of the scene.
  std::vector<int> byX(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) byX[i] = i;
  const auto xLess = [&](int a, int b) {
    const double xa = scene.states[0][a].positionInertial.x();
    const double xb = scene.states[0][b].positionInertial.x();
    return xa < xb || (xa == xb && a < b);
  };
  std::nth_element(byX.begin(), byX.begin() + n / 2, byX.end(), xLess);
  std::vector<char> inFirst(static_cast<std::size_t>(n), 0);
  for (int k = 0; k < n / 2; ++k) inFirst[byX[k]] = 1;
  Half halves[2];
  for (int i = 0; i < n; ++i) halves[inFirst[i] ? 0 : 1].ids.push_back(i);

  if (!halvesFindTheWholesContacts(scene, halves, inFirst)) return 1;
  pinThisThreadTo(0);
  std::printf("%d %s, halves of %zu and %zu bodies, %d steps a figure (medians, ms)\n", n,
              body == ScaleBody::kSphere ? "spheres" : "12-sphere chains", halves[0].ids.size(),
              halves[1].ids.size(), steps);
  for (int round = 0; round < rounds; ++round) {
    const double before = coreRoundTripNs(0, 1, 20000);
    const double whole = wholeStep(scene, steps);
    const double own = halvesStep(scene, halves, HostWrites::kNone, steps);
    const double byMain = halvesStep(scene, halves, HostWrites::kMainThread, steps);
    const double byHalf = halvesStep(scene, halves, HostWrites::kHalfThread, steps);
    const double after = coreRoundTripNs(0, 1, 20000);
    std::printf(
        "round trip %.0f / %.0f ns | whole, 1 thread %.3f | halves at once: own arrays %.3f "
        "(%.2fx); gathered from the host's array written by CPU 0 %.3f (%.2fx), by each "
        "half's thread %.3f (%.2fx)\n",
        before, after, whole, own, whole / own, byMain, whole / byMain, byHalf, whole / byHalf);
  }
  return 0;
}
