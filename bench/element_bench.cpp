// Stage 3 for two 12-sphere chains (model.md [8]-[11]) on pairs that passed both prefilters,
// against the plain all-pairs loop and FCL's primitives on the same poses.
#include <benchmark/benchmark.h>

#include <vector>

#include "bench/bench_util.h"
#include "bench/fcl_peers.h"
#include "bench/poses.h"
#include "geometry/chain_contact.h"

namespace scatter::bench {
namespace {

// Near contact: B at d0 (1 + u), u in [-0.1, 0.1], d0 the first-touch distance (poses.h).
// mix:-1 both kinds as they come (67% touch), mix:1 touching only, mix:0 near misses only.
enum Mix { kMixed = -1, kNearMiss = 0, kTouching = 1 };

struct ChainBatch {
  std::vector<PosePair> poses;
  std::vector<ChainPlacement> a, b;
  double touching = 0.0;
  explicit ChainBatch(int mix) : poses(nearContactPairs(kBatch, 0.1, mix)) {
    for (const PosePair& p : poses) a.push_back(placedChain(p.a)), b.push_back(placedChain(p.b));
    touching = touchingFraction(poses);
  }
};

const ChainBatch& chainBatch(int mix) {
  static const ChainBatch mixed(kMixed), nearMiss(kNearMiss), touching(kTouching);
  return mix == kMixed ? mixed : mix == kNearMiss ? nearMiss : touching;
}

template <auto Test>
void BM_Element(benchmark::State& state) {
  const ChainBatch& c = chainBatch(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    int pairs = 0;
    for (int i = 0; i < kBatch; ++i) {
      const auto contact = Test(c.a[i], c.b[i]);
      if (contact) pairs += contact->touchingPairs;
      benchmark::DoNotOptimize(contact);
    }
    benchmark::DoNotOptimize(pairs);
  }
  state.counters["touching_fraction"] = c.touching;
  reportPerPair(state, kBatch);
}

void BM_ElementTest_ChainContact(benchmark::State& state) { BM_Element<chainContact>(state); }
void BM_ElementTest_ChainContactAllPairs(benchmark::State& state) {
  BM_Element<chainContactAllPairs>(state);
}
BENCHMARK(BM_ElementTest_ChainContact)->ArgName("mix")->Arg(kMixed)->Arg(kTouching)->Arg(kNearMiss);
BENCHMARK(BM_ElementTest_ChainContactAllPairs)->ArgName("mix")->Arg(kMixed)->Arg(kTouching)->Arg(kNearMiss);

// FCL collide on the mixed batch's poses with `geometry` on both sides.
void fclCollide(benchmark::State& state, const std::shared_ptr<fcl::CollisionGeometryd>& geometry,
                bool contacts) {
  const std::vector<FclPair> objects = fclPairs(chainBatch(kMixed).poses, geometry);
  fcl::CollisionRequestd request;
  request.enable_contact = contacts;  // normal, point and depth, as chainContact returns
  int hits = 0;
  for (auto _ : state) {
    int count = 0;
    for (const FclPair& p : objects) {
      fcl::CollisionResultd result;
      count += fcl::collide(p.a.get(), p.b.get(), request, result) > 0 ? 1 : 0;
    }
    benchmark::DoNotOptimize(count);
    hits = count;
  }
  state.counters["hit_fraction"] = static_cast<double>(hits) / kBatch;
  reportPerPair(state, kBatch);
}

void BM_ElementPeer_FclCollide_Cylinder(benchmark::State& state) {
  fclCollide(state, fclCylinder(), false);
}
void BM_ElementPeer_FclCollide_CylinderWithContact(benchmark::State& state) {
  fclCollide(state, fclCylinder(), true);
}
void BM_ElementPeer_FclCollide_Capsule(benchmark::State& state) {
  fclCollide(state, fclCapsule(), false);
}
void BM_ElementPeer_FclCollide_BoundingSphere(benchmark::State& state) {
  fclCollide(state, fclBoundingSphere(), false);
}
BENCHMARK(BM_ElementPeer_FclCollide_Cylinder);
BENCHMARK(BM_ElementPeer_FclCollide_CylinderWithContact);
BENCHMARK(BM_ElementPeer_FclCollide_Capsule);
BENCHMARK(BM_ElementPeer_FclCollide_BoundingSphere);

}  // namespace
}  // namespace scatter::bench
