// Issue 5, first step: the project's grid broadphase (core/broadphase.h) followed by the
// relative distance test, against FCL 0.7's dynamic AABB tree managers doing the same (collide
// with a callback that counts the pairs whose AABBs overlap and runs the same sphere test), on
// one scene of N spheres with about 0.5 touching neighbours per body.
//
// A step moves every body: the scene alternates between two fixed-seed pose sets a few mm
// apart, so FCL's managers refit their trees (setTranslation + computeAABB + update, part of
// their time) and the grid rebuilds from scratch (as it always does). per_body is the time of
// one step divided by N.
#include <benchmark/benchmark.h>

#include <fcl/fcl.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "bench/poses.h"
#include "core/broadphase.h"
#include "geometry/relative_distance_test.h"

namespace scatter::bench {
namespace {

constexpr double kSphereRadius = 0.05;
constexpr double kTouching = 0.5;  // expected touching neighbours per body

struct SphereScene {
  std::vector<Vec3> centers[2];  // two steps' positions
  std::vector<double> radii;
};

// Uniform in a cube sized so that a body has kTouching neighbours within 2r on average:
// (N - 1) (4/3) pi (2r)^3 / side^3 = kTouching. Radii 0.8r..1.2r.
const SphereScene& scene(int n) {
  static std::vector<std::pair<int, std::unique_ptr<SphereScene>>> cache;
  for (auto& [size, s] : cache)
    if (size == n) return *s;
  auto s = std::make_unique<SphereScene>();
  std::mt19937_64 rng(kSeed);
  const double r = kSphereRadius;
  const double side = std::cbrt((n - 1) * (4.0 / 3.0) * M_PI * 8.0 * r * r * r / kTouching);
  std::uniform_real_distribution<double> pos(0.0, side), rad(0.8 * r, 1.2 * r), jit(-0.005, 0.005);
  for (int i = 0; i < n; ++i) {
    const Vec3 c(pos(rng), pos(rng), pos(rng));
    s->centers[0].push_back(c);
    s->centers[1].push_back(c + Vec3(jit(rng), jit(rng), jit(rng)));
    s->radii.push_back(rad(rng));
  }
  cache.emplace_back(n, std::move(s));
  return *cache.back().second;
}

void reportPerBody(benchmark::State& state, int n, long candidates, long touching) {
  state.counters["per_body"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["candidates"] = static_cast<double>(candidates);
  state.counters["touching"] = static_cast<double>(touching);
}

void BM_Broadphase_Grid(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const SphereScene& s = scene(n);
  GridBroadphase grid;
  long candidates = 0, touching = 0;
  int step = 0;
  for (auto _ : state) {
    const std::vector<Vec3>& c = s.centers[step++ & 1];
    const std::vector<BodyPair> pairs = grid.pairs(c, s.radii);
    long pass = 0;
    for (const auto& [a, b] : pairs) pass += relativeDistanceTest(c[a], s.radii[a], c[b], s.radii[b]);
    benchmark::DoNotOptimize(pass);
    candidates = static_cast<long>(pairs.size());
    touching = pass;
  }
  reportPerBody(state, n, candidates, touching);
}

struct CallbackData {
  long aabbPairs = 0;
  long touching = 0;
};

// Called by FCL for every pair whose AABBs overlap; the radius rides in the user data.
bool countPair(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* d = static_cast<CallbackData*>(data);
  ++d->aabbPairs;
  const double r1 = *static_cast<const double*>(o1->getUserData());
  const double r2 = *static_cast<const double*>(o2->getUserData());
  d->touching += relativeDistanceTest(o1->getTranslation(), r1, o2->getTranslation(), r2);
  return false;  // go on
}

template <class Manager>
void BM_Broadphase_Fcl(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const SphereScene& s = scene(n);
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<fcl::CollisionObjectd*> raw;
  for (int i = 0; i < n; ++i) {
    auto sphere = std::make_shared<fcl::Sphered>(s.radii[i]);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = s.centers[0][i];
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(sphere, tf));
    objects.back()->setUserData(const_cast<double*>(&s.radii[i]));
    raw.push_back(objects.back().get());
  }
  Manager manager;
  manager.registerObjects(raw);
  manager.setup();
  CallbackData last;
  int step = 1;
  for (auto _ : state) {
    const std::vector<Vec3>& c = s.centers[step++ & 1];
    for (int i = 0; i < n; ++i) {
      objects[i]->setTranslation(c[i]);
      objects[i]->computeAABB();
    }
    manager.update();
    CallbackData d;
    manager.collide(&d, countPair);
    benchmark::DoNotOptimize(d.touching);
    last = d;
  }
  reportPerBody(state, n, last.aabbPairs, last.touching);
}

#define SCATTER_BROADPHASE_SIZES ->ArgName("bodies")->Arg(1000)->Arg(10000)->Arg(72200)
BENCHMARK(BM_Broadphase_Grid) SCATTER_BROADPHASE_SIZES;
BENCHMARK(BM_Broadphase_Fcl<fcl::DynamicAABBTreeCollisionManagerd>) SCATTER_BROADPHASE_SIZES;
BENCHMARK(BM_Broadphase_Fcl<fcl::DynamicAABBTreeCollisionManager_Arrayd>) SCATTER_BROADPHASE_SIZES;
#undef SCATTER_BROADPHASE_SIZES

}  // namespace
}  // namespace scatter::bench
