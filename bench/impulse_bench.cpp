// Momentum exchange of one contact (model.md [24], [33]-[36]).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench/bench_util.h"
#include "bench/poses.h"
#include "core/impulse.h"

namespace scatter::bench {
namespace {

// Asymmetric full inertia tensors (every product of inertia non-zero).
MassProperties massA() {
  Mat3 inertia;
  inertia << 0.012, 0.0011, -0.0007, 0.0011, 0.031, 0.0013, -0.0007, 0.0013, 0.035;
  return makeMassProperties(1.7, inertia);
}
MassProperties massB() {
  Mat3 inertia;
  inertia << 0.020, -0.0021, 0.0009, -0.0021, 0.026, -0.0017, 0.0009, -0.0017, 0.041;
  return makeMassProperties(2.3, inertia);
}

// kContacts independent contacts, each between its own spinning pair of bodies, dcm b
// precomputed (as CollisionService::collide does). With CR = 1 an impulse reverses the normal
// relative velocity, so the same contact with its normal reversed approaches again: the loop
// flips the normal on each pass, every call applies an impulse, and the states stay bounded.
constexpr int kContacts = 64;

struct ContactBatch {
  MassProperties ma = massA(), mb = massB();
  std::vector<BodyState> a, b;
  std::vector<Mat3> dcmA, dcmB;
  std::vector<Vec3> point, normal;
  ContactBatch() {
    std::mt19937_64 rng(kSeed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto vec = [&](double s) { return Vec3(s * u(rng), s * u(rng), s * u(rng)); };
    while (static_cast<int>(a.size()) < kContacts) {
      BodyState sa, sb;
      sa.orientation = Quat(randomRotation(rng));
      sb.orientation = Quat(randomRotation(rng));
      sb.positionInertial = Vec3(0.0, 0.0, -0.05) + vec(0.01);
      sa.velocityInertial = vec(10.0), sb.velocityInertial = vec(10.0);
      sa.omegaBody = vec(50.0), sb.omegaBody = vec(50.0);
      const Vec3 p = 0.5 * (sa.positionInertial + sb.positionInertial) + vec(0.02);
      Vec3 n = (sa.positionInertial - sb.positionInertial) + vec(0.01);
      n.normalize();
      const Mat3 da = rotationBodyToInertial(sa).transpose();
      const Mat3 db = rotationBodyToInertial(sb).transpose();
      BodyState ta = sa, tb = sb;  // keep only contacts that approach
      if (!resolveContact(ta, ma, da, tb, mb, db, p, n, 1.0).applied) continue;
      a.push_back(sa), b.push_back(sb), dcmA.push_back(da), dcmB.push_back(db);
      point.push_back(p), normal.push_back(n);
    }
  }
};

void BM_Impulse_ResolveContact(benchmark::State& state) {
  ContactBatch c;
  double sign = 1.0;
  int applied = 0;
  for (auto _ : state) {
    for (int i = 0; i < kContacts; ++i) {
      const ContactImpulse r = resolveContact(c.a[i], c.ma, c.dcmA[i], c.b[i], c.mb, c.dcmB[i],
                                              c.point[i], sign * c.normal[i], 1.0);
      applied += r.applied ? 1 : 0;
    }
    sign = -sign;
  }
  benchmark::DoNotOptimize(applied);
  state.counters["applied_fraction"] =
      static_cast<double>(applied) / (static_cast<double>(state.iterations()) * kContacts);
  reportPerPair(state, kContacts);
}
BENCHMARK(BM_Impulse_ResolveContact);

}  // namespace
}  // namespace scatter::bench
