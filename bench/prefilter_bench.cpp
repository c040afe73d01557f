// Stages 1 and 2 of the hierarchy (model.md [1]-[7]) and FCL's cylinder-cylinder collide as
// the peer of stage 2.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench/bench_util.h"
#include "bench/fcl_peers.h"
#include "bench/poses.h"
#include "geometry/orientation_test.h"
#include "geometry/prefilter_batch.h"
#include "geometry/relative_distance_test.h"

namespace scatter::bench {
namespace {

// Centres uniform in a 1 m cube, radii uniform in [0, 0.6] m: about 40% of the pairs
// pass, in no order, so a branchy implementation would pay for mispredictions.
struct SphereBatch {
  std::vector<Vec3> centerA, centerB;
  std::vector<double> ax, ay, az, ar, bx, by, bz, br;
  SphereBatch() {
    std::mt19937_64 rng(kSeed);
    std::uniform_real_distribution<double> pos(0.0, 1.0), rad(0.0, 0.6);
    for (int i = 0; i < kBatch; ++i) {
      centerA.emplace_back(pos(rng), pos(rng), pos(rng));
      centerB.emplace_back(pos(rng), pos(rng), pos(rng));
      ar.push_back(rad(rng));
      br.push_back(rad(rng));
      ax.push_back(centerA.back().x()), ay.push_back(centerA.back().y());
      az.push_back(centerA.back().z());
      bx.push_back(centerB.back().x()), by.push_back(centerB.back().y());
      bz.push_back(centerB.back().z());
    }
  }
};

const SphereBatch& sphereBatch() {
  static const SphereBatch batch;
  return batch;
}

void BM_RelativeDistance_Scalar(benchmark::State& state) {
  const SphereBatch& s = sphereBatch();
  long passed = 0;
  for (auto _ : state) {
    int count = 0;
    for (int i = 0; i < kBatch; ++i)
      count += relativeDistanceTest(s.centerA[i], s.ar[i], s.centerB[i], s.br[i]) ? 1 : 0;
    benchmark::DoNotOptimize(count);
    passed = count;
  }
  state.counters["pass_fraction"] = static_cast<double>(passed) / kBatch;
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_RelativeDistance_Scalar);

void BM_RelativeDistance_BatchSoA(benchmark::State& state) {
  const SphereBatch& s = sphereBatch();
  std::vector<unsigned char> pass(kBatch);
  relativeDistanceTestBatch(kBatch, s.ax.data(), s.ay.data(), s.az.data(), s.ar.data(),
                            s.bx.data(), s.by.data(), s.bz.data(), s.br.data(), pass.data());
  for (int i = 0; i < kBatch; ++i)
    if ((pass[i] != 0) != relativeDistanceTest(s.centerA[i], s.ar[i], s.centerB[i], s.br[i]))
      state.SkipWithError("batch and scalar tests disagree");
  for (auto _ : state) {
    relativeDistanceTestBatch(kBatch, s.ax.data(), s.ay.data(), s.az.data(), s.ar.data(),
                              s.bx.data(), s.by.data(), s.bz.data(), s.br.data(), pass.data());
    benchmark::DoNotOptimize(pass.data());
    benchmark::ClobberMemory();
  }
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_RelativeDistance_BatchSoA);

// Bounding spheres overlap (the pairs stage 1 hands to stage 2).
struct CylinderBatch {
  std::vector<PosePair> poses = overlappingSpherePairs(kBatch);
  std::vector<CylinderInertial> a, b;
  CylinderBatch() {
    for (const PosePair& p : poses) {
      a.push_back(placedCylinder(p.a));
      b.push_back(placedCylinder(p.b));
    }
  }
};

const CylinderBatch& cylinderBatch() {
  static const CylinderBatch batch;
  return batch;
}

void BM_OrientationTest(benchmark::State& state) {
  const CylinderBatch& c = cylinderBatch();
  int passed = 0;
  for (auto _ : state) {
    int count = 0;
    for (int i = 0; i < kBatch; ++i) count += orientationTest(c.a[i], c.b[i]) ? 1 : 0;
    benchmark::DoNotOptimize(count);
    passed = count;
  }
  state.counters["pass_fraction"] = static_cast<double>(passed) / kBatch;
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_OrientationTest);

// Peer: FCL's collide of two Cylinderd collision objects (the public API a user would call).
void BM_OrientationPeer_FclCollide_Cylinder(benchmark::State& state) {
  const std::vector<FclPair> objects = fclPairs(cylinderBatch().poses, fclCylinder());
  const fcl::CollisionRequestd request;  // one contact, no contact data: a yes/no query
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
  state.counters["pass_fraction"] = static_cast<double>(hits) / kBatch;
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_OrientationPeer_FclCollide_Cylinder);

// Peer without the dispatch: the libccd narrowphase (what collide() ends in) called directly.
void BM_OrientationPeer_FclNarrowphase_Cylinder(benchmark::State& state) {
  const CylinderBatch& c = cylinderBatch();
  const fcl::Cylinderd cylinder(kRadius, kLength);
  std::vector<fcl::Transform3d> ta, tb;
  for (const PosePair& p : c.poses) ta.push_back(fclTransform(p.a)), tb.push_back(fclTransform(p.b));
  const fcl::detail::GJKSolver_libccd<double> solver;
  int hits = 0;
  for (auto _ : state) {
    int count = 0;
    for (int i = 0; i < kBatch; ++i)
      count += solver.shapeIntersect(cylinder, ta[i], cylinder, tb[i], nullptr) ? 1 : 0;
    benchmark::DoNotOptimize(count);
    hits = count;
  }
  state.counters["pass_fraction"] = static_cast<double>(hits) / kBatch;
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_OrientationPeer_FclNarrowphase_Cylinder);

}  // namespace
}  // namespace scatter::bench
