// Issue 5: a whole collision step at N = 10^3, 10^4, 72,200 and 10^6 bodies (spheres and
// 12-sphere chains, ~0.5 bounding-sphere neighbours per body; bench/scale_scene.h), scatter's
// service on 1 and 2 threads against FCL 0.7's DynamicAABBTree managers and Bullet 3.24's
// btCollisionWorld (btDbvtBroadphase; a btCompoundShape of the 12 spheres for a chain), all in
// one binary, so that ratios are taken in the same run.
//
// What a step is, for each:
// - scatter: CollisionService::collide(): bounding spheres, grid broadphase, relative distance
//   test [1]-[2], orientation test [3]-[7], element test [8]-[11] and impulse resolution [36].
// - FCL: every object's transform and AABB set, manager.update(), manager.collide() whose
//   callback runs scatter's own hierarchy after the AABB test (relative distance test,
//   orientation test, element test), so FCL is measured as a broadphase in front of the same
//   narrowphase, at its strongest. No impulses.
// - Bullet: every object's world transform set, performDiscreteCollisionDetection() (AABB
//   update, broadphase, Bullet's own sphere and compound narrowphase, contact manifolds). No
//   impulses. Double-precision Bullet (the -float64 libraries), as scatter is double.
// Between steps every method moves all bodies between two pose sets a few mm apart (the state
// copy is outside the timing). Times are wall clock (UseRealTime), as the service's threads
// work while the main thread waits. per_body: a step's time over N. heap_per_body: the heap
// growth (glibc mallinfo2) of building the method's world and running one step, over N,
// without the scene's own states. service_bytes_per_body: what CollisionService::memory()
// counts (records, interned tables, kept scratch).
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <fcl/fcl.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "bench/poses.h"
#include "bench/scale_scene.h"
#include "core/collision_service.h"
#include "core/element_test.h"
#include "core/host_integrator.h"
#include "core/placement.h"
#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"

#ifdef SCATTER_HAVE_BULLET
#include <btBulletCollisionCommon.h>
#endif

namespace scatter::bench {
namespace {

std::size_t heapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

ScaleBody bodyOf(const benchmark::State& state) { return static_cast<ScaleBody>(state.range(0)); }

void reportStep(benchmark::State& state, int n, std::size_t heapBytes, long contacts) {
  state.counters["per_body"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["heap_per_body"] = static_cast<double>(heapBytes) / n;
  state.counters["contacts"] = static_cast<double>(contacts);
}

// A service with the scene's bodies, warmed by a step on each pose set (ending on set 0, in
// `states`): the scratch is sized, and the heap has once held a step's report (the first
// report of 10^6 spheres, 30 MB of contacts, is mapped fresh, a page fault per 4 kB: 110 ms on
// the VM, which a host pays once, not every step).
std::unique_ptr<CollisionService> warmedService(const ScaleScene& scene, int n,
                                                const CollisionSettings& settings,
                                                std::vector<BodyState>& states) {
  auto service = std::make_unique<CollisionService>(settings);
  service->reserveBodies(n);
  for (int i = 0; i < n; ++i) service->addBody(scene.shape, scene.mass);
  states = scene.states[1];
  service->collide(states);
  states = scene.states[0];
  service->collide(states);
  return service;
}

void BM_Step_Scatter(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const ScaleScene& scene = scaleScene(bodyOf(state), n);
  const std::size_t heapBefore = heapInUse();
  CollisionSettings settings;
  settings.threads = static_cast<int>(state.range(2));
  std::vector<BodyState> states;
  states.reserve(static_cast<std::size_t>(n));
  const std::size_t statesBytes = static_cast<std::size_t>(n) * sizeof(BodyState);
  const std::unique_ptr<CollisionService> owner = warmedService(scene, n, settings, states);
  CollisionService& service = *owner;
  const std::size_t heapBytes = heapInUse() - heapBefore - statesBytes;
  long contacts = 0, impulses = 0;
  int step = 1;
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(scene.states[step & 1].begin(), scene.states[step & 1].end(), states.begin());
    ++step;
    state.ResumeTiming();
    const CollisionReport report = service.collide(states);
    contacts = static_cast<long>(report.contacts.size());
    impulses = static_cast<long>(report.impulses.size());
  }
  reportStep(state, n, heapBytes, contacts);
  state.counters["impulses"] = static_cast<double>(impulses);
  state.counters["service_bytes_per_body"] =
      static_cast<double>(service.memory().total()) / n;
}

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
  std::vector<BodyState> states;
  const std::unique_ptr<CollisionService> owner = warmedService(scene, n, settings, states);
  CollisionService& service = *owner;
  const std::int64_t rebuildsBefore = service.pairListRebuilds();
  int step = 1;
  for (auto _ : state) {
    state.PauseTiming();
    if (motion == 0) {
      std::copy(scene.states[step & 1].begin(), scene.states[step & 1].end(), states.begin());
    } else {
      for (BodyState& b : states) b.positionInertial += 1e-3 * b.velocityInertial;
    }
    ++step;
    state.ResumeTiming();
    benchmark::DoNotOptimize(service.collide(states));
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

// The pair work FCL's callback does once its manager reports an AABB pair: scatter's hierarchy
// after the broadphase, on bounding spheres formed in the update loop.
struct PeerPairs {
  const ScaleScene* scene = nullptr;
  const std::vector<BodyState>* states = nullptr;
  std::vector<Vec3> centers;
  long contacts = 0;

  void test(int i, int j) {
    if (i > j) std::swap(i, j);
    const Shape& shape = *scene->shape;
    const double r = shape.boundingSphere.radius;
    if (!relativeDistanceTest(centers[i], r, centers[j], r)) return;
    const BodyState& si = (*states)[i];
    const BodyState& sj = (*states)[j];
    const Placement a = placeBody(shape, si), b = placeBody(shape, sj);
    if (!shape.isCentredSphere && !orientationTest(a.cylinder, b.cylinder)) return;
    contacts += elementTest(shape, a, si, shape, b, sj).has_value();
  }
};

bool fclPairCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* pairs = static_cast<PeerPairs*>(data);
  pairs->test(static_cast<int>(reinterpret_cast<std::intptr_t>(o1->getUserData())),
              static_cast<int>(reinterpret_cast<std::intptr_t>(o2->getUserData())));
  return false;  // go on
}

template <class Manager>
void BM_Step_Fcl(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const ScaleScene& scene = scaleScene(bodyOf(state), n);
  const bool sphere = scene.shape->isCentredSphere;
  const std::size_t heapBefore = heapInUse();
  // A sphere, or the chain's bounding cylinder (FCL's cylinders lie along z, the body axis is
  // x: the pose is b^T M with M e_z = e_x), whose AABB holds the chain.
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  if (sphere)
    geometry = std::make_shared<fcl::Sphered>(scene.shape->boundingSphere.radius);
  else
    geometry = std::make_shared<fcl::Cylinderd>(scene.shape->boundingCylinder.radius,
                                                scene.shape->boundingCylinder.length);
  Mat3 zToX;
  zToX << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<fcl::CollisionObjectd*> raw;
  objects.reserve(n);
  raw.reserve(n);
  for (int i = 0; i < n; ++i) {
    objects.push_back(std::make_unique<fcl::CollisionObjectd>(geometry));
    objects.back()->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
    raw.push_back(objects.back().get());
  }
  PeerPairs pairs;
  pairs.scene = &scene;
  pairs.centers.resize(n);
  std::vector<BodyState> states = scene.states[0];
  const auto placeAll = [&] {
    for (int i = 0; i < n; ++i) {
      const Mat3 rotation = rotationBodyToInertial(states[i]);
      fcl::Transform3d tf = fcl::Transform3d::Identity();
      tf.linear() = sphere ? Mat3::Identity() : Mat3(rotation * zToX);
      tf.translation() = states[i].positionInertial;
      objects[i]->setTransform(tf);
      objects[i]->computeAABB();
      pairs.centers[i] = states[i].positionInertial + rotation * scene.shape->boundingSphere.centerBody;
    }
  };
  placeAll();
  Manager manager;
  manager.registerObjects(raw);
  manager.setup();
  pairs.states = &states;
  manager.collide(&pairs, fclPairCallback);
  const std::size_t heapBytes =
      heapInUse() - heapBefore - states.capacity() * sizeof(BodyState);
  long contacts = 0;
  int step = 1;
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(scene.states[step & 1].begin(), scene.states[step & 1].end(), states.begin());
    ++step;
    state.ResumeTiming();
    placeAll();
    manager.update();
    pairs.contacts = 0;
    manager.collide(&pairs, fclPairCallback);
    contacts = pairs.contacts;
  }
  reportStep(state, n, heapBytes, contacts);
}

#ifdef SCATTER_HAVE_BULLET
void BM_Step_Bullet(benchmark::State& state) {
  const int n = static_cast<int>(state.range(1));
  const ScaleScene& scene = scaleScene(bodyOf(state), n);
  const std::size_t heapBefore = heapInUse();
  {
    btDefaultCollisionConfiguration configuration;
    btCollisionDispatcher dispatcher(&configuration);
    btDbvtBroadphase broadphase;
    btCollisionWorld world(&dispatcher, &broadphase, &configuration);
    // The body: one sphere, or a compound of the chain's spheres on the body x axis.
    std::vector<std::unique_ptr<btCollisionShape>> children;
    std::unique_ptr<btCollisionShape> shape;
    const SphereChain& chain = scene.shape->chain;
    if (scene.shape->isCentredSphere) {
      shape = std::make_unique<btSphereShape>(chain.radius[0]);
    } else {
      auto compound = std::make_unique<btCompoundShape>(true, chain.size());
      for (int k = 0; k < chain.size(); ++k) {
        children.push_back(std::make_unique<btSphereShape>(chain.radius[k]));
        btTransform local;
        local.setIdentity();
        local.setOrigin(btVector3(chain.x[k], 0, 0));
        compound->addChildShape(local, children.back().get());
      }
      shape = std::move(compound);
    }
    std::vector<BodyState> states = scene.states[0];
    std::vector<std::unique_ptr<btCollisionObject>> objects;
    objects.reserve(n);
    const auto placeAll = [&] {
      for (int i = 0; i < n; ++i) {
        const BodyState& s = states[i];
        const btTransform tf(
            btQuaternion(s.orientation.x(), s.orientation.y(), s.orientation.z(), s.orientation.w()),
            btVector3(s.positionInertial.x(), s.positionInertial.y(), s.positionInertial.z()));
        objects[i]->setWorldTransform(tf);
      }
    };
    for (int i = 0; i < n; ++i) {
      objects.push_back(std::make_unique<btCollisionObject>());
      objects.back()->setCollisionShape(shape.get());
      objects.back()->setCollisionFlags(0);  // dynamic: every pair is considered
      objects.back()->setActivationState(DISABLE_DEACTIVATION);
    }
    placeAll();
    for (auto& o : objects) world.addCollisionObject(o.get());
    world.performDiscreteCollisionDetection();
    const std::size_t heapBytes =
        heapInUse() - heapBefore - states.capacity() * sizeof(BodyState);
    long contacts = 0;
    int step = 1;
    for (auto _ : state) {
      state.PauseTiming();
      std::copy(scene.states[step & 1].begin(), scene.states[step & 1].end(), states.begin());
      ++step;
      state.ResumeTiming();
      placeAll();
      world.performDiscreteCollisionDetection();
    }
    // Contacts, counted after the timing: body pairs with a manifold point at distance <= 0
    // (Bullet keeps points up to its contact breaking threshold, 2 cm, apart, and a compound
    // pair may hold several manifolds).
    std::vector<std::pair<const void*, const void*>> touching;
    for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
      const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
      bool touches = false;
      for (int k = 0; k < manifold->getNumContacts(); ++k)
        touches |= manifold->getContactPoint(k).getDistance() <= 0;
      if (touches) touching.emplace_back(manifold->getBody0(), manifold->getBody1());
    }
    std::sort(touching.begin(), touching.end());
    contacts = std::unique(touching.begin(), touching.end()) - touching.begin();
    reportStep(state, n, heapBytes, contacts);
    for (auto& o : objects) world.removeCollisionObject(o.get());
  }
}
#endif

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
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) integrateBody(states[i], scene.mass, gravity, 1e-3);
    const auto t1 = Clock::now();
    const CollisionReport report = service.collide(states);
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
BENCHMARK(BM_Step_Fcl<fcl::DynamicAABBTreeCollisionManagerd>)
    ->Apply([](auto* b) { scaleArgs(b, false); });
BENCHMARK(BM_Step_Fcl<fcl::DynamicAABBTreeCollisionManager_Arrayd>)
    ->Apply([](auto* b) { scaleArgs(b, false); });
#ifdef SCATTER_HAVE_BULLET
BENCHMARK(BM_Step_Bullet)->Apply([](auto* b) { scaleArgs(b, false, true); });
#endif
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
