// Issue 4: the canal surface's element test (geometry/canal_surface.h) against the sphere
// chain (chainContact, 4 to 128 spheres, 12x12 the paper's usual count) and FCL mesh-mesh
// (16 around x 18 stations, the coarse submunition; 64 around x 50 stations), all on the
// same near-contact poses of the Fig. 2 submunition (ogive-cylinder-boattail, 0.30 m x
// 0.03 m), in one run. The chain costs against N are the numbers model "auto" uses
// (io/scene.cpp). Rerun:
//   build/bench/scatter_canal_bench --benchmark_repetitions=9
//     --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "bench/bench_util.h"
#include "bench/poses.h"
#include "geometry/canal_surface.h"
#include "geometry/chain_contact.h"
#include "geometry/fcl_geometry.h"
#include "geometry/triangle_mesh.h"

namespace scatter::bench {
namespace {

// The submunition of meshes/README.md, its origin moved to the middle of its length (the
// poses are for a body centred on its origin): boattail from r = 0.022 at the base, cylinder
// r = 0.03 to 0.21 m, tangent ogive (radius 0.15 m) to the tip at 0.30 m.
double submunitionRadius(double x) {
  if (x <= 0.04) return 0.022 + 0.008 * x / 0.04;
  if (x <= 0.21) return 0.03;
  const double u = x - 0.21;
  return std::max(0.0, std::sqrt(0.15 * 0.15 - u * u) - 0.12);
}

RevolutionProfile submunitionProfile() {
  RevolutionProfile profile{{{-0.15, 0.022}, {0.04 - 0.15, 0.03}, {0.21 - 0.15, 0.03}}};
  for (int k = 1; k <= 32; ++k) {
    const double x = 0.21 + 0.09 * k / 32.0;
    profile.points.push_back({x - 0.15, submunitionRadius(x)});
  }
  profile.points.back().r = 0.0;
  return profile;
}

// Rings of `around` vertices at `stations` stations (cosine-spaced on the ogive), a fan at
// the base and a point at the tip: watertight and outward, as meshes/generator does it.
TriangleMesh loftedSubmunition(int around, int stations) {
  std::vector<double> xs;
  for (int i = 0; i < stations; ++i) {
    const double u = static_cast<double>(i) / (stations - 1);
    xs.push_back(u < 0.5 ? 0.21 * (2 * u) : 0.21 + 0.09 * (1 - std::cos(M_PI * (u - 0.5))));
  }
  TriangleMesh mesh;
  mesh.vertices.push_back(Vec3(-0.15, 0, 0));  // base centre
  for (int i = 0; i + 1 < stations; ++i) {
    const double r = submunitionRadius(xs[i]);
    for (int j = 0; j < around; ++j) {
      const double a = 2 * M_PI * j / around;
      mesh.vertices.push_back(Vec3(xs[i] - 0.15, r * std::cos(a), r * std::sin(a)));
    }
  }
  mesh.vertices.push_back(Vec3(0.15, 0, 0));  // tip
  const int tip = static_cast<int>(mesh.vertices.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + i * around + (j % around); };
  for (int j = 0; j < around; ++j) mesh.triangles.push_back({0, ring(0, j + 1), ring(0, j)});
  for (int i = 0; i + 2 < stations; ++i)
    for (int j = 0; j < around; ++j) {
      mesh.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
      mesh.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
    }
  for (int j = 0; j < around; ++j)
    mesh.triangles.push_back({ring(stations - 2, j), ring(stations - 2, j + 1), tip});
  return mesh;
}

const CanalSurface& canal() {
  static const CanalSurface c = canalFromProfile(submunitionProfile(), 1e-3);
  return c;
}

const std::vector<PosePair>& poses() {
  static const std::vector<PosePair> p = nearContactPairs(kBatch, 0.1, -1);
  return p;
}

void BM_Canal_CanalContact(benchmark::State& state) {
  std::vector<CanalPlacement> a, b;
  for (const PosePair& p : poses()) {
    a.push_back({&canal(), p.a.position, p.a.axis()});
    b.push_back({&canal(), p.b.position, p.b.axis()});
  }
  int hits = 0;
  for (auto _ : state) {
    int count = 0;
    for (int i = 0; i < kBatch; ++i) {
      const auto c = canalContact(a[i], b[i]);
      count += c ? 1 : 0;
      benchmark::DoNotOptimize(c);
    }
    hits = count;
  }
  state.counters["hit_fraction"] = static_cast<double>(hits) / kBatch;
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_Canal_CanalContact);

void BM_Canal_ChainContact(benchmark::State& state) {
  const SphereChain chain = canalChain(canal(), static_cast<int>(state.range(0)));
  std::vector<ChainPlacement> a, b;
  for (const PosePair& p : poses()) {
    a.push_back({&chain, p.a.position, p.a.axis()});
    b.push_back({&chain, p.b.position, p.b.axis()});
  }
  int hits = 0;
  for (auto _ : state) {
    int count = 0;
    for (int i = 0; i < kBatch; ++i) {
      const auto c = chainContact(a[i], b[i]);
      count += c ? 1 : 0;
      benchmark::DoNotOptimize(c);
    }
    hits = count;
  }
  state.counters["hit_fraction"] = static_cast<double>(hits) / kBatch;
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_Canal_ChainContact)->ArgName("spheres")->Arg(4)->Arg(12)->Arg(32)->Arg(64)->Arg(128);

void BM_Canal_FclMeshMesh(benchmark::State& state) {
  const FclGeometry mesh =
      FclGeometry::fromMesh(loftedSubmunition(static_cast<int>(state.range(0)),
                                              static_cast<int>(state.range(1))));
  int hits = 0;
  for (auto _ : state) {
    int count = 0;
    for (const PosePair& p : poses()) {
      const auto c = fclContact(mesh, {p.a.position, p.a.rotation}, mesh,
                                {p.b.position, p.b.rotation});
      count += c ? 1 : 0;
      benchmark::DoNotOptimize(c);
    }
    hits = count;
  }
  state.counters["hit_fraction"] = static_cast<double>(hits) / kBatch;
  reportPerPair(state, kBatch);
}
BENCHMARK(BM_Canal_FclMeshMesh)->ArgNames({"around", "stations"})->Args({16, 18})->Args({64, 50});

}  // namespace
}  // namespace scatter::bench
