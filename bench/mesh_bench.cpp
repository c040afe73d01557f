// Benchmarks of issue 3 (mesh bodies), each against its peer in the same run:
//   1. FCL's BVH kinds (OBBRSS, RSS, kIOS): collide with contacts between two fine
//      submunition meshes on near-contact poses, and the BVH build; the OBBRSS build with
//      FCL's fitter against the adapter's fused one (the same tree), build time and collide;
//   2. the overhead of the service on a mesh pair (findContacts on a 2-body service) against
//      fcl::collide called directly on the same BVH with the same request;
//   3. the prefilters' worth for elongated meshes: how many non-touching pairs of overlapping
//      bounding spheres the orientation test rejects, and what the prefilters cost against the
//      FCL query they save;
//   4. memory of 72,200 bodies sharing one mesh shape (reported once, as counters);
//   5. import of a 100,000-triangle binary STL, written at start-up into a temporary
//      directory, against assimp's own read of the same file.
// Every batch is built once from kSeed before any timing loop. Per-pair figures are CPU time
// (the per_pair column); import figures are CPU time per call. See docs/performance.md.
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <benchmark/benchmark.h>
#include <fcl/fcl.h>
#include <malloc.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <new>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "bench/poses.h"
#include "core/broadphase.h"
#include "core/collision_service.h"
#include "core/mesh_body.h"
#include "core/near_pairs.h"
#include "core/orientation_block.h"
#include "core/placement.h"
#include "geometry/fcl_geometry.h"
#include "geometry/orientation_test.h"
#include "geometry/prefilter_batch.h"
#include "geometry/relative_distance_test.h"
#include "io/mesh_import.h"

#ifndef SCATTER_MESH_DIR
#error "SCATTER_MESH_DIR must name the bundled meshes/ directory"
#endif

namespace scatter::bench {
namespace {

constexpr int kMeshBatch = 256;  // pairs per FCL batch (a mesh query is tens of microseconds)

// ----------------------------------------------------------------------------------------
// Bodies

const char* const kMeshFiles[] = {"submunition-fine.stl", "submunition-coarse.stl",
                                  "submunition-finned.stl"};
const char* const kMeshNames[] = {"fine", "coarse", "finned"};

const MeshBody& meshBody(int which) {
  static const std::array<MeshBody, 3> bodies = [] {
    std::array<MeshBody, 3> out;
    for (int k = 0; k < 3; ++k) {
      io::ImportedMesh imported =
          io::importMesh(std::filesystem::path(SCATTER_MESH_DIR) / kMeshFiles[k], 1.0);
      if (!imported.watertight()) throw std::runtime_error("bundled mesh is not closed");
      out[k] = makeMeshBody(std::move(imported.mesh));
    }
    return out;
  }();
  return bodies[which];
}
const MeshBody& fineBody() { return meshBody(0); }

// A BVH of FCL built here with FCL's own fitter and splitter, from the same vertices and
// triangles as geometry/fcl_geometry.cpp: the peer of the adapter, whose models are private.
// The adapter's fused OBBRSS fitter gives this tree to the bit (BM_Paired_BvhFitCollide checks
// it before timing; tests/geometry/fcl_geometry_test.cpp tests it).
template <class BV>
std::shared_ptr<fcl::CollisionGeometryd> buildBvh(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<BV>>();
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles)
    triangles.emplace_back(static_cast<std::size_t>(t(0)), static_cast<std::size_t>(t(1)),
                           static_cast<std::size_t>(t(2)));
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
  model->addSubModel(mesh.vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

std::shared_ptr<fcl::CollisionGeometryd> buildBvh(const TriangleMesh& mesh, BvhKind kind) {
  switch (kind) {
    case BvhKind::kObbRss: return buildBvh<fcl::OBBRSSd>(mesh);
    case BvhKind::kRss: return buildBvh<fcl::RSSd>(mesh);
    case BvhKind::kIos: return buildBvh<fcl::kIOSd>(mesh);
  }
  return nullptr;
}

const char* const kBvhNames[] = {"OBBRSS", "RSS", "kIOS"};

const std::shared_ptr<fcl::CollisionGeometryd>& fineBvh(BvhKind kind) {
  static const std::array<std::shared_ptr<fcl::CollisionGeometryd>, 3> models = {
      buildBvh(*fineBody().shape->mesh, BvhKind::kObbRss),
      buildBvh(*fineBody().shape->mesh, BvhKind::kRss),
      buildBvh(*fineBody().shape->mesh, BvhKind::kIos)};
  return models[static_cast<int>(kind)];
}

// ----------------------------------------------------------------------------------------
// Poses of two mesh bodies. The rotation is the quaternion's own matrix, as the service forms
// it from BodyState, so the service and its peers see bit-identical transforms.

struct MeshPose {
  Vec3 position = Vec3::Zero();  // c.g., inertial
  Quat orientation = Quat::Identity();
  Mat3 rotation = Mat3::Identity();
  fcl::Transform3d transform() const {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = rotation;
    tf.translation() = position;
    return tf;
  }
};
struct MeshPair {
  MeshPose a, b;
};

MeshPose randomAttitude(std::mt19937_64& rng) {
  MeshPose p;
  p.orientation = Quat(randomRotation(rng));
  p.orientation.normalize();
  p.rotation = p.orientation.toRotationMatrix();
  return p;
}

Vec3 randomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  Vec3 d(gauss(rng), gauss(rng), gauss(rng));
  return d / d.norm();
}

// B placed so that its bounding sphere's centre lies at `offset` from A's.
void placeB(const Shape& shape, MeshPair& p, const Vec3& offset) {
  const Vec3 centerA = p.a.position + p.a.rotation * shape.boundingSphere.centerBody;
  p.b.position = centerA + offset - p.b.rotation * shape.boundingSphere.centerBody;
}

bool meshesTouch(const fcl::CollisionGeometryd* model, const MeshPair& p) {
  const fcl::CollisionRequestd request;  // one contact, no contact data: a yes/no query
  fcl::CollisionResultd result;
  fcl::collide(model, p.a.transform(), model, p.b.transform(), request, result);
  return result.isCollision();
}

bool passesPrefilters(const Shape& shape, const MeshPair& p) {
  const Vec3 ca = p.a.position + p.a.rotation * shape.boundingSphere.centerBody;
  const Vec3 cb = p.b.position + p.b.rotation * shape.boundingSphere.centerBody;
  return relativeDistanceTest(ca, shape.boundingSphere.radius, cb, shape.boundingSphere.radius) &&
         orientationTest(placeCylinder(shape.boundingCylinder, p.a.position, p.a.rotation),
                         placeCylinder(shape.boundingCylinder, p.b.position, p.b.rotation));
}

// Random attitudes; B's bounding-sphere centre uniform in the ball where the two bounding
// spheres overlap (the pairs that reach the orientation test).
std::vector<MeshPair> overlappingMeshPairs(const Shape& shape, int count) {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double reach = 2.0 * shape.boundingSphere.radius;
  std::vector<MeshPair> pairs(count);
  for (MeshPair& p : pairs) {
    p.a = randomAttitude(rng);
    p.b = randomAttitude(rng);
    placeB(shape, p, reach * std::cbrt(unit(rng)) * randomDirection(rng));
  }
  return pairs;
}

// Near contact, as bench/poses.h's nearContactPairs for chains: along a random direction the
// first-touch distance d0 of the two meshes (FCL, OBBRSS) is found by bisection, and B is put at
// d0 (1 + u), u uniform in [-0.1, 0.1]; pairs that fail a prefilter are drawn again.
// `touching`: only touching pairs (1), only near misses (0), both as they come (-1).
std::vector<MeshPair> nearMeshPairs(int count, int touching) {
  const Shape& shape = *fineBody().shape;
  const fcl::CollisionGeometryd* model = fineBvh(BvhKind::kObbRss).get();
  std::mt19937_64 rng(kSeed + 3);
  std::uniform_real_distribution<double> offset(-0.1, 0.1);
  const double reach = 2.0 * shape.boundingSphere.radius;
  std::vector<MeshPair> pairs;
  pairs.reserve(count);
  while (static_cast<int>(pairs.size()) < count) {
    MeshPair p;
    p.a = randomAttitude(rng);
    p.b = randomAttitude(rng);
    const Vec3 direction = randomDirection(rng);
    double lo = 0.0, hi = reach;
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      placeB(shape, p, mid * direction);
      (meshesTouch(model, p) ? lo : hi) = mid;
    }
    placeB(shape, p, hi * (1.0 + offset(rng)) * direction);
    if (!passesPrefilters(shape, p)) continue;
    if (touching >= 0 && meshesTouch(model, p) != (touching == 1)) continue;
    pairs.push_back(p);
  }
  return pairs;
}

const std::vector<MeshPair>& nearBatch(int touching) {
  static const std::array<std::vector<MeshPair>, 3> batches = {
      nearMeshPairs(kMeshBatch, -1), nearMeshPairs(kMeshBatch, 0), nearMeshPairs(kMeshBatch, 1)};
  return batches[touching + 1];
}

double touchFraction(const std::vector<MeshPair>& pairs) {
  int n = 0;
  for (const MeshPair& p : pairs) n += meshesTouch(fineBvh(BvhKind::kObbRss).get(), p) ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(pairs.size());
}

// The request fclContact makes.
fcl::CollisionRequestd contactRequest() {
  return fcl::CollisionRequestd(kMaxFclContacts, /*enable_contact=*/true);
}

// ----------------------------------------------------------------------------------------
// 1. BVH kinds: fcl::collide with contacts, fine mesh against fine mesh.

// pairs: the first that many of the batch. FCL 0.7 has no oriented mesh-mesh traversal for
// RSS: its generic path deep-copies both models, moves every vertex to the world frame and
// refits both BVHs on every call (about 0.1 s a pair here), so RSS runs on 16 pairs, one
// iteration, next to OBBRSS on the same 16.
void BM_Mesh_BvhCollide(benchmark::State& state) {
  const auto kind = static_cast<BvhKind>(state.range(0));
  const int touching = static_cast<int>(state.range(1));
  const std::vector<MeshPair> pairs(nearBatch(touching).begin(),
                                    nearBatch(touching).begin() + state.range(2));
  const fcl::CollisionGeometryd* model = fineBvh(kind).get();
  std::vector<std::array<fcl::Transform3d, 2>> tfs;
  for (const MeshPair& p : pairs) tfs.push_back({p.a.transform(), p.b.transform()});
  const fcl::CollisionRequestd request = contactRequest();
  std::size_t contacts = 0;
  for (auto _ : state) {
    contacts = 0;
    for (const auto& tf : tfs) {
      fcl::CollisionResultd result;
      fcl::collide(model, tf[0], model, tf[1], request, result);
      contacts += result.numContacts();
    }
    benchmark::DoNotOptimize(contacts);
  }
  state.SetLabel(kBvhNames[state.range(0)]);
  state.counters["touching"] = touchFraction(pairs);
  state.counters["contacts_per_pair"] = static_cast<double>(contacts) / static_cast<double>(pairs.size());
  reportPerPair(state, static_cast<long>(pairs.size()));
}
BENCHMARK(BM_Mesh_BvhCollide)
    ->ArgNames({"bvh", "mix", "pairs"})
    ->ArgsProduct({{0, 2}, {-1, 0, 1}, {kMeshBatch}})
    ->Args({0, -1, 16})
    ->MinTime(0.2);
BENCHMARK(BM_Mesh_BvhCollide)->ArgNames({"bvh", "mix", "pairs"})->Args({1, -1, 16})->Iterations(1);

// BVH build of the fine mesh (24,576 triangles), as Shape::fclGeometry() builds it.
void BM_Mesh_BvhBuild(benchmark::State& state) {
  const auto kind = static_cast<BvhKind>(state.range(0));
  const TriangleMesh& mesh = *fineBody().shape->mesh;
  for (auto _ : state) {
    FclGeometry g = FclGeometry::fromMesh(mesh, kind);
    benchmark::DoNotOptimize(&g);
  }
  state.SetLabel(kBvhNames[state.range(0)]);
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
}
BENCHMARK(BM_Mesh_BvhBuild)->ArgName("bvh")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// ----------------------------------------------------------------------------------------
// 2. Service overhead on a mesh pair that passes both prefilters.

MassProperties fineMass() {
  const MeshMassProperties& u = fineBody().unitDensity;
  constexpr double kDensity = 2700.0;  // aluminium; any value will do
  return makeMassProperties(kDensity * u.volume, kDensity * u.inertiaAboutCentroid);
}

std::vector<std::array<BodyState, 2>> statesOf(const std::vector<MeshPair>& pairs) {
  std::vector<std::array<BodyState, 2>> out;
  for (const MeshPair& p : pairs) {
    std::array<BodyState, 2> s;
    s[0].positionInertial = p.a.position;
    s[0].orientation = p.a.orientation;
    s[1].positionInertial = p.b.position;
    s[1].orientation = p.b.orientation;
    out.push_back(s);
  }
  return out;
}

// Before timing: the service must reach FCL on every pair and find what fcl::collide finds.
bool serviceAgreesWithFcl(const CollisionService& service, const std::vector<MeshPair>& pairs) {
  const auto states = statesOf(pairs);
  const fcl::CollisionGeometryd* model = fineBvh(BvhKind::kObbRss).get();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    HierarchyCounters counters;
    const auto contacts = service.findContacts(states[k], &counters);
    fcl::CollisionResultd result;
    fcl::collide(model, pairs[k].a.transform(), model, pairs[k].b.transform(), contactRequest(),
                 result);
    if (counters.element.pairsIn != 1) return false;
    if (contacts.size() != (result.numContacts() > 0 ? 1u : 0u)) return false;
    if (!contacts.empty() &&
        contacts[0].touchingElementPairs != static_cast<int>(result.numContacts()))
      return false;
  }
  return true;
}

// peer: 0 = CollisionService::findContacts on a 2-body service, 1 = fclContact (the adapter
// alone), 2 = fcl::collide on the same BVH with fclContact's request.
void BM_Mesh_ServiceOverhead(benchmark::State& state) {
  const int path = static_cast<int>(state.range(0));
  const std::vector<MeshPair>& pairs = nearBatch(static_cast<int>(state.range(1)));
  CollisionService service;
  service.addBody(fineBody().shape, fineMass());
  service.addBody(fineBody().shape, fineMass());
  if (!serviceAgreesWithFcl(service, pairs)) {
    state.SkipWithError("service and fcl::collide disagree");
    return;
  }
  const auto states = statesOf(pairs);
  const FclGeometry& geometry = fineBody().shape->fclGeometry();
  const fcl::CollisionGeometryd* model = fineBvh(BvhKind::kObbRss).get();
  std::vector<std::array<fcl::Transform3d, 2>> tfs;
  std::vector<std::array<FclPose, 2>> poses;
  for (const MeshPair& p : pairs) {
    tfs.push_back({p.a.transform(), p.b.transform()});
    poses.push_back({FclPose{p.a.position, p.a.rotation}, FclPose{p.b.position, p.b.rotation}});
  }
  const fcl::CollisionRequestd request = contactRequest();
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    switch (path) {
      case 0:
        for (const auto& s : states) found += service.findContacts(s).size();
        break;
      case 1:
        for (const auto& p : poses) found += fclContact(geometry, p[0], geometry, p[1]) ? 1 : 0;
        break;
      default:
        for (const auto& tf : tfs) {
          fcl::CollisionResultd result;
          fcl::collide(model, tf[0], model, tf[1], request, result);
          found += result.isCollision() ? 1 : 0;
        }
    }
    benchmark::DoNotOptimize(found);
  }
  static const char* const labels[] = {"service findContacts", "fclContact", "fcl::collide"};
  state.SetLabel(labels[path]);
  state.counters["touching"] = static_cast<double>(found) / static_cast<double>(pairs.size());
  reportPerPair(state, static_cast<long>(pairs.size()));
}
BENCHMARK(BM_Mesh_ServiceOverhead)
    ->ArgNames({"path", "mix"})
    ->ArgsProduct({{0, 1, 2}, {-1, 1}})
    ->MinTime(0.2);

// ----------------------------------------------------------------------------------------
// 3. Prefilters on pairs whose bounding spheres overlap.

struct OverlapBatch {
  std::vector<MeshPair> pairs;
  std::vector<char> touches, passesOrientation;
  int nonTouching = 0, rejected = 0, touchingRejected = 0;
  std::vector<MeshPair> saved;  // the non-touching pairs the prefilters reject
};

const OverlapBatch& overlapBatch(int mesh) {
  static std::array<std::unique_ptr<OverlapBatch>, 3> batches;
  if (!batches[mesh]) {
    auto b = std::make_unique<OverlapBatch>();
    const Shape& shape = *meshBody(mesh).shape;
    const auto model = buildBvh(*shape.mesh, BvhKind::kObbRss);
    b->pairs = overlappingMeshPairs(shape, kBatch);
    for (const MeshPair& p : b->pairs) {
      const bool touch = meshesTouch(model.get(), p);
      const bool pass = passesPrefilters(shape, p);
      b->touches.push_back(touch);
      b->passesOrientation.push_back(pass);
      if (!touch) ++b->nonTouching;
      if (!touch && !pass) {
        ++b->rejected;
        b->saved.push_back(p);
      }
      if (touch && !pass) ++b->touchingRejected;
    }
    batches[mesh] = std::move(b);
  }
  return *batches[mesh];
}

// The two prefilters per pair. placement:0 on placements made once per body (as the service
// does, per call), placement:1 with both bodies' placement done per pair (a 2-body service).
void BM_Mesh_Prefilters(benchmark::State& state) {
  const int mesh = static_cast<int>(state.range(0));
  const bool placePerPair = state.range(1) != 0;
  const OverlapBatch& batch = overlapBatch(mesh);
  const Shape& shape = *meshBody(mesh).shape;
  struct Placed {
    Vec3 center;
    CylinderInertial cylinder;
  };
  auto place = [&](const MeshPose& p) {
    return Placed{p.position + p.rotation * shape.boundingSphere.centerBody,
                  placeCylinder(shape.boundingCylinder, p.position, p.rotation)};
  };
  std::vector<std::array<Placed, 2>> placed;
  for (const MeshPair& p : batch.pairs) placed.push_back({place(p.a), place(p.b)});
  const double r = shape.boundingSphere.radius;
  int passed = 0;
  for (auto _ : state) {
    passed = 0;
    if (placePerPair) {
      for (const MeshPair& p : batch.pairs) {
        const Placed a = place(p.a), b = place(p.b);
        passed += relativeDistanceTest(a.center, r, b.center, r) &&
                  orientationTest(a.cylinder, b.cylinder);
      }
    } else {
      for (const auto& pl : placed)
        passed += relativeDistanceTest(pl[0].center, r, pl[1].center, r) &&
                  orientationTest(pl[0].cylinder, pl[1].cylinder);
    }
    benchmark::DoNotOptimize(passed);
  }
  state.SetLabel(kMeshNames[mesh]);
  state.counters["pass"] = static_cast<double>(passed) / static_cast<double>(batch.pairs.size());
  state.counters["touching"] =
      1.0 - static_cast<double>(batch.nonTouching) / static_cast<double>(batch.pairs.size());
  state.counters["rejected_of_nontouching"] =
      static_cast<double>(batch.rejected) / static_cast<double>(batch.nonTouching);
  state.counters["touching_rejected"] = batch.touchingRejected;  // must be 0
  reportPerPair(state, static_cast<long>(batch.pairs.size()));
}
BENCHMARK(BM_Mesh_Prefilters)->ArgNames({"mesh", "placement"})->ArgsProduct({{0, 1, 2}, {0, 1}});

// The FCL query the prefilters save: fclContact's request on the non-touching pairs they
// reject (fine mesh, OBBRSS).
void BM_Mesh_SavedQuery(benchmark::State& state) {
  const OverlapBatch& batch = overlapBatch(0);
  const fcl::CollisionGeometryd* model = fineBvh(BvhKind::kObbRss).get();
  std::vector<std::array<fcl::Transform3d, 2>> tfs;
  for (const MeshPair& p : batch.saved) tfs.push_back({p.a.transform(), p.b.transform()});
  const fcl::CollisionRequestd request = contactRequest();
  std::size_t contacts = 0;
  for (auto _ : state) {
    contacts = 0;
    for (const auto& tf : tfs) {
      fcl::CollisionResultd result;
      fcl::collide(model, tf[0], model, tf[1], request, result);
      contacts += result.numContacts();
    }
    benchmark::DoNotOptimize(contacts);
  }
  state.counters["contacts"] = static_cast<double>(contacts);  // 0: they do not touch
  reportPerPair(state, static_cast<long>(tfs.size()));
}
BENCHMARK(BM_Mesh_SavedQuery)->MinTime(0.2);

// End to end on the same overlapping-sphere pairs: findContacts of a 2-body service with the
// orientation test on (1) or off (0). The relative-distance test is on in both.
void BM_Mesh_ServiceOrientation(benchmark::State& state) {
  const OverlapBatch& batch = overlapBatch(0);
  CollisionService service;
  service.addBody(fineBody().shape, fineMass());
  service.addBody(fineBody().shape, fineMass());
  HierarchySwitches on;
  on.orientationTest = state.range(0) != 0;
  service.setSwitches(on);
  const auto states = statesOf(batch.pairs);
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    for (const auto& s : states) found += service.findContacts(s).size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["touching"] = static_cast<double>(found) / static_cast<double>(batch.pairs.size());
  reportPerPair(state, static_cast<long>(batch.pairs.size()));
}
BENCHMARK(BM_Mesh_ServiceOrientation)->ArgName("orientation")->Arg(1)->Arg(0)->MinTime(0.2);

// ----------------------------------------------------------------------------------------
// 4. Memory: 72,200 bodies sharing one fine mesh shape. Heap in use (arena plus mmapped
// blocks) from mallinfo2(), before and after; one iteration, one repetition.

std::size_t heapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

void BM_Mesh_Memory(benchmark::State& state) {
  constexpr int kBodies = 72'200;
  const std::filesystem::path fine = std::filesystem::path(SCATTER_MESH_DIR) / kMeshFiles[0];
  double meshBytes = 0, bvhBytes[3] = {0, 0, 0}, serviceBytes = 0, statesBytes = 0, total = 0;
  double stepBytes = 0, stepContacts = 0;
  std::size_t triangles = 0, vertices = 0;
  for (auto _ : state) {
    const std::size_t h0 = heapInUse();
    std::shared_ptr<const Shape> shape;
    {
      io::ImportedMesh imported = io::importMesh(fine, 1.0);
      shape = makeMeshBody(std::move(imported.mesh)).shape;
    }
    const std::size_t h1 = heapInUse();
    shape->fclGeometry();  // the BVH (OBBRSS, the default), built once for the shape
    const std::size_t h2 = heapInUse();
    const MassProperties mass = fineMass();
    CollisionService service;
    for (int i = 0; i < kBodies; ++i) service.addBody(shape, mass);
    const std::size_t h3 = heapInUse();
    std::vector<BodyState> states(kBodies);
    const std::size_t h4 = heapInUse();
    benchmark::DoNotOptimize(states.data());
    // Then one collide() of the bodies spread as in bench/scale_scene.h (bounding spheres
    // overlapping 0.5 others on average, random attitudes): what the step's kept scratch adds.
    {
      std::mt19937_64 rng(kSeed + 11);
      const double r = shape->boundingSphere.radius;
      const double side = std::cbrt((kBodies - 1) * (4.0 / 3.0) * M_PI * 8.0 * r * r * r / 0.5);
      std::uniform_real_distribution<double> pos(0.0, side);
      for (BodyState& b : states) {
        b.positionInertial = Vec3(pos(rng), pos(rng), pos(rng));
        b.orientation = Quat(randomRotation(rng));
      }
    }
    const CollisionReport report = service.collide(states);
    const std::size_t h5 = heapInUse();
    stepContacts = static_cast<double>(report.contacts.size());
    stepBytes = static_cast<double>(h5 - h4) - static_cast<double>(
        report.contacts.capacity() * sizeof(Contact) + report.impulses.capacity() * sizeof(AppliedImpulse));
    meshBytes = static_cast<double>(h1 - h0);
    bvhBytes[0] = static_cast<double>(h2 - h1);
    serviceBytes = static_cast<double>(h3 - h2);
    statesBytes = static_cast<double>(h4 - h3);
    total = static_cast<double>(h4 - h0);
    triangles = shape->mesh->triangles.size();
    vertices = shape->mesh->vertices.size();
    for (int k = 1; k < 3; ++k) {
      const std::size_t b0 = heapInUse();
      FclGeometry g = FclGeometry::fromMesh(*shape->mesh, static_cast<BvhKind>(k));
      bvhBytes[k] = static_cast<double>(heapInUse() - b0);
      benchmark::DoNotOptimize(&g);
    }
  }
  state.counters["bodies"] = kBodies;
  state.counters["mesh_shape_bytes"] = meshBytes;
  state.counters["mesh_triangles"] = static_cast<double>(triangles);
  state.counters["mesh_vertices"] = static_cast<double>(vertices);
  state.counters["bvh_OBBRSS_bytes"] = bvhBytes[0];
  state.counters["bvh_RSS_bytes"] = bvhBytes[1];
  state.counters["bvh_kIOS_bytes"] = bvhBytes[2];
  state.counters["service_bytes_per_body"] = serviceBytes / kBodies;
  state.counters["states_bytes_per_body"] = statesBytes / kBodies;
  state.counters["per_body_bytes"] = (serviceBytes + statesBytes) / kBodies;
  // The kept scratch of one step (the report itself excluded), and all three together.
  state.counters["step_scratch_bytes_per_body"] = stepBytes / kBodies;
  state.counters["step_contacts"] = stepContacts;
  state.counters["per_body_bytes_after_a_step"] = (serviceBytes + statesBytes + stepBytes) / kBodies;
  state.counters["total_bytes"] = total;
  struct ServiceBodyRecord {  // CollisionService::Body: {shared_ptr<const Shape>, MassProperties}
    std::shared_ptr<const Shape> shape;
    MassProperties mass;
  };
  state.counters["sizeof_body_record"] = sizeof(ServiceBodyRecord);
  state.counters["sizeof_BodyState"] = sizeof(BodyState);
  state.counters["sizeof_Shape"] = sizeof(Shape);
}
BENCHMARK(BM_Mesh_Memory)->Iterations(1)->Repetitions(1)->Unit(benchmark::kMillisecond);

// ----------------------------------------------------------------------------------------
// 5. Import of a 100,000-triangle binary STL.

// The submunition of meshes/generator at 250 vertices around and 201 stations: a base fan
// (250), 199 rings of quads (99,500) and a nose fan (250): 100,000 triangles, closed. As STL
// does, every triangle carries its own copy of its three vertices (float32).
std::string writeLargeStl() {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double L = 0.30, R = 0.03, boattail = 0.04, baseR = 0.022, ogive = 0.09;
  auto radius = [&](double x) {
    if (x <= boattail) return baseR + (R - baseR) * x / boattail;
    const double start = L - ogive;
    if (x <= start) return R;
    const double rho = (R * R + ogive * ogive) / (2.0 * R), u = x - start;
    return std::max(0.0, std::sqrt(rho * rho - u * u) - (rho - R));
  };
  std::vector<double> xs = {0.0};
  for (int i = 1; i <= 20; ++i) xs.push_back(boattail * i / 20);
  for (int i = 1; i <= 80; ++i) xs.push_back(boattail + (L - ogive - boattail) * i / 80);
  for (int i = 1; i <= 100; ++i) xs.push_back(L - ogive + ogive * std::sin(0.5 * kPi * i / 100));
  xs.back() = L;
  constexpr int around = 250;
  struct P {
    float x, y, z;
  };
  auto ring = [&](std::size_t i, int j) {
    const double theta = 2.0 * kPi * (j % around) / around;
    const double r = i + 1 == xs.size() ? 0.0 : radius(xs[i]);
    return P{static_cast<float>(xs[i]), static_cast<float>(r * std::cos(theta)),
             static_cast<float>(r * std::sin(theta))};
  };
  std::vector<std::array<P, 3>> tris;
  const P base{0.0f, 0.0f, 0.0f};
  for (int j = 0; j < around; ++j) tris.push_back({base, ring(0, j + 1), ring(0, j)});
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    for (int j = 0; j < around; ++j) {
      const P a = ring(i, j), b = ring(i, j + 1);
      if (i + 2 == xs.size()) {
        tris.push_back({a, b, ring(i + 1, 0)});
        continue;
      }
      tris.push_back({a, b, ring(i + 1, j + 1)});
      tris.push_back({a, ring(i + 1, j + 1), ring(i + 1, j)});
    }
  }
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("scatter_mesh_bench." + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "submunition-100k.stl").string();
  std::ofstream out(path, std::ios::binary);
  char header[80] = {};
  std::snprintf(header, sizeof header, "scatter_mesh_bench: submunition 250x201");
  out.write(header, 80);
  const auto count = static_cast<std::uint32_t>(tris.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : tris) {
    const Vec3 a(t[0].x, t[0].y, t[0].z), b(t[1].x, t[1].y, t[1].z), c(t[2].x, t[2].y, t[2].z);
    const Vec3 n = (b - a).cross(c - a).normalized();
    const float normal[3] = {static_cast<float>(n.x()), static_cast<float>(n.y()),
                             static_cast<float>(n.z())};
    out.write(reinterpret_cast<const char*>(normal), sizeof normal);
    out.write(reinterpret_cast<const char*>(t.data()), sizeof t);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
  return path;
}

void removeLargeStl();

const std::string& largeStl() {
  static const std::string path = [] {
    const std::string p = writeLargeStl();
    const io::ImportedMesh check = io::importMesh(p, 1.0);
    if (check.mesh.triangles.size() != 100'000 || !check.watertight() || check.flipped ||
        check.droppedDegenerateTriangles != 0)
      throw std::runtime_error("the 100k STL is not the closed outward mesh intended");
    return p;
  }();
  // Registered after `path` is built, so it runs before `path` is destroyed.
  static const bool removeAtExit = (std::atexit(removeLargeStl), true);
  (void)removeAtExit;
  return path;
}

const TriangleMesh& largeMesh() {
  static const TriangleMesh mesh = *makeMeshBody(io::importMesh(largeStl(), 1.0).mesh).shape->mesh;
  return mesh;
}

void removeLargeStl() {
  std::error_code ec;
  std::filesystem::remove_all(std::filesystem::path(largeStl()).parent_path(), ec);
}

// stage: 0 = io::importMesh + makeMeshBody + shape->fclGeometry() (the whole pipeline),
// 1 = io::importMesh alone, 2 = makeMeshBody alone (on a copy of the imported mesh, copy not
// timed), 3 = the BVH alone (FclGeometry::fromMesh, OBBRSS).
void BM_Import_Pipeline(benchmark::State& state) {
  const int stage = static_cast<int>(state.range(0));
  const std::string& path = largeStl();
  const TriangleMesh imported = io::importMesh(path, 1.0).mesh;
  const TriangleMesh body = *makeMeshBody(imported).shape->mesh;
  for (auto _ : state) {
    switch (stage) {
      case 0: {
        MeshBody b = makeMeshBody(io::importMesh(path, 1.0).mesh);
        benchmark::DoNotOptimize(&b.shape->fclGeometry());
        break;
      }
      case 1: {
        io::ImportedMesh m = io::importMesh(path, 1.0);
        benchmark::DoNotOptimize(m.mesh.vertices.data());
        break;
      }
      case 2: {
        state.PauseTiming();
        TriangleMesh copy = imported;
        state.ResumeTiming();
        MeshBody b = makeMeshBody(std::move(copy));
        benchmark::DoNotOptimize(b.shape.get());
        break;
      }
      default: {
        FclGeometry g = FclGeometry::fromMesh(body);
        benchmark::DoNotOptimize(&g);
      }
    }
  }
  static const char* const labels[] = {"importMesh+makeMeshBody+BVH", "importMesh",
                                       "makeMeshBody", "BVH OBBRSS"};
  state.SetLabel(labels[stage]);
  state.counters["triangles"] = static_cast<double>(imported.triangles.size());
}
BENCHMARK(BM_Import_Pipeline)->ArgName("stage")->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

// Assimp's own read of the same file, with the post-processing flags of kAssimpReads[pp]:
// 0 none; 1 the usual importer's (Triangulate | JoinIdenticalVertices | SortByPType, points
// and lines removed), the peer quoted before; 2 what io/mesh_import.cpp asks for; 3 and 4 its
// steps one at a time.
struct AssimpRead {
  unsigned flags;
  const char* label;
};
const AssimpRead kAssimpReads[] = {
    {0, "ReadFile(0)"},
    {aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType,
     "ReadFile(Triangulate|JoinIdenticalVertices|SortByPType)"},
    {io::kAssimpImportFlags, "ReadFile(io::kAssimpImportFlags)"},
    {aiProcess_ValidateDataStructure, "ReadFile(ValidateDataStructure)"},
    {aiProcess_Triangulate | aiProcess_SortByPType, "ReadFile(Triangulate|SortByPType)"},
};

std::size_t readWithAssimp(const std::string& path, unsigned flags) {
  Assimp::Importer importer;
  if (flags & aiProcess_SortByPType)
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, flags);
  return scene ? scene->mMeshes[0]->mNumFaces : 0;
}

void BM_Import_Assimp(benchmark::State& state) {
  const AssimpRead& read = kAssimpReads[state.range(0)];
  const std::string& path = largeStl();
  std::size_t faces = 0;
  for (auto _ : state) {
    faces = readWithAssimp(path, read.flags);
    if (faces == 0) {
      state.SkipWithError("assimp cannot read the file");
      return;
    }
  }
  state.SetLabel(read.label);
  state.counters["triangles"] = static_cast<double>(faces);
}
BENCHMARK(BM_Import_Assimp)->ArgName("pp")->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

// ----------------------------------------------------------------------------------------
// Paired runs: on this shared 2-core VM the load moves by 20% between benchmarks, more than the
// differences measured above. Here every iteration times each path once on the same batch
// (thread CPU time), in an order that rotates from one iteration to the next, so the paths
// share the load; the ratio counters are the totals divided, and the medians of those over
// repetitions are the figures docs/performance.md gives.

double threadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Runs paths[(k + i) % n] for i = 0..n-1 in iteration k, adding each one's time to seconds[].
template <std::size_t N>
void runPaired(benchmark::State& state, const std::array<std::function<std::size_t()>, N>& paths,
               std::array<double, N>& seconds) {
  seconds.fill(0.0);
  // N given with fewer paths leaves the rest empty: say so rather than throw mid-run.
  for (const auto& path : paths)
    if (!path) {
      state.SkipWithError("runPaired: fewer paths than N");
      return;
    }
  std::size_t k = 0, sink = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < N; ++i) {
      const std::size_t which = (k + i) % N;
      const double t0 = threadSeconds();
      sink += paths[which]();
      seconds[which] += threadSeconds() - t0;
    }
    ++k;
  }
  benchmark::DoNotOptimize(sink);
}

std::size_t collideBatch(const fcl::CollisionGeometryd* model,
                         const std::vector<std::array<fcl::Transform3d, 2>>& tfs) {
  const fcl::CollisionRequestd request = contactRequest();
  std::size_t contacts = 0;
  for (const auto& tf : tfs) {
    fcl::CollisionResultd result;
    fcl::collide(model, tf[0], model, tf[1], request, result);
    contacts += result.numContacts();
  }
  return contacts;
}

std::vector<std::array<fcl::Transform3d, 2>> transformsOf(const std::vector<MeshPair>& pairs) {
  std::vector<std::array<fcl::Transform3d, 2>> tfs;
  for (const MeshPair& p : pairs) tfs.push_back({p.a.transform(), p.b.transform()});
  return tfs;
}

// 1. kIOS against OBBRSS on the same near-contact batch.
void BM_Paired_BvhKinds(benchmark::State& state) {
  const std::vector<MeshPair>& pairs = nearBatch(static_cast<int>(state.range(0)));
  const auto tfs = transformsOf(pairs);
  const fcl::CollisionGeometryd* obbrss = fineBvh(BvhKind::kObbRss).get();
  const fcl::CollisionGeometryd* kios = fineBvh(BvhKind::kIos).get();
  std::array<double, 2> seconds{};
  runPaired<2>(state, {[&] { return collideBatch(obbrss, tfs); },
                       [&] { return collideBatch(kios, tfs); }},
               seconds);
  const double calls = static_cast<double>(state.iterations()) * static_cast<double>(tfs.size());
  state.counters["OBBRSS_us"] = 1e6 * seconds[0] / calls;
  state.counters["kIOS_us"] = 1e6 * seconds[1] / calls;
  state.counters["kIOS_over_OBBRSS"] = seconds[1] / seconds[0];
}
BENCHMARK(BM_Paired_BvhKinds)->ArgName("mix")->Arg(-1)->Arg(0)->Arg(1)->MinTime(0.5);

// 2. The service and the adapter against fcl::collide.
void BM_Paired_ServiceOverhead(benchmark::State& state) {
  const std::vector<MeshPair>& pairs = nearBatch(static_cast<int>(state.range(0)));
  CollisionService service;
  service.addBody(fineBody().shape, fineMass());
  service.addBody(fineBody().shape, fineMass());
  if (!serviceAgreesWithFcl(service, pairs)) {
    state.SkipWithError("service and fcl::collide disagree");
    return;
  }
  const auto states = statesOf(pairs);
  const auto tfs = transformsOf(pairs);
  const FclGeometry& geometry = fineBody().shape->fclGeometry();
  std::vector<std::array<FclPose, 2>> poses;
  for (const MeshPair& p : pairs)
    poses.push_back({FclPose{p.a.position, p.a.rotation}, FclPose{p.b.position, p.b.rotation}});
  const fcl::CollisionGeometryd* model = fineBvh(BvhKind::kObbRss).get();
  std::array<double, 3> seconds{};
  runPaired<3>(state,
               {[&] {
                  std::size_t n = 0;
                  for (const auto& s : states) n += service.findContacts(s).size();
                  return n;
                },
                [&] {
                  std::size_t n = 0;
                  for (const auto& p : poses) n += fclContact(geometry, p[0], geometry, p[1]) ? 1 : 0;
                  return n;
                },
                [&] { return collideBatch(model, tfs); }},
               seconds);
  const double calls = static_cast<double>(state.iterations()) * static_cast<double>(tfs.size());
  state.counters["service_us"] = 1e6 * seconds[0] / calls;
  state.counters["fclContact_us"] = 1e6 * seconds[1] / calls;
  state.counters["collide_us"] = 1e6 * seconds[2] / calls;
  state.counters["service_over_collide"] = seconds[0] / seconds[2];
  state.counters["fclContact_over_collide"] = seconds[1] / seconds[2];
}
BENCHMARK(BM_Paired_ServiceOverhead)->ArgName("mix")->Arg(-1)->Arg(1)->MinTime(0.5);

// 3. The prefilters on every overlapping-sphere pair (placements made once per body, as the
// service does) against the FCL queries on the pairs they reject. The prefilter batch is run
// 16 times per timing so that the clock's own cost stays out of it. Eight paths: both tests one
// pair at a time (what the service runs for chains and canals, OrientationTestForm::kOnePair);
// both in their batch forms over the same placements in structure-of-arrays form
// (relativeDistanceTestBatch, orientationTestBatch); the FCL queries; the orientation batch
// alone; both stages in one batch (prefilterBatch); then both as the service runs them in a
// scene with meshes (OrientationTestForm::kBatch), its pass 1 without the test, and both as
// the service runs them one pair at a time (kOnePair).
void BM_Paired_PrefilterWorth(benchmark::State& state) {
  const OverlapBatch& batch = overlapBatch(0);
  const Shape& shape = *fineBody().shape;
  struct Placed {
    Vec3 center;
    CylinderInertial cylinder;
  };
  auto place = [&](const MeshPose& p) {
    return Placed{p.position + p.rotation * shape.boundingSphere.centerBody,
                  placeCylinder(shape.boundingCylinder, p.position, p.rotation)};
  };
  std::vector<std::array<Placed, 2>> placed;
  for (const MeshPair& p : batch.pairs) placed.push_back({place(p.a), place(p.b)});
  const double r = shape.boundingSphere.radius;
  // The same placements in structure-of-arrays form, for the batch forms of both tests.
  const int count = static_cast<int>(placed.size());
  struct Columns {
    std::vector<double> x, y, z, radius;
    std::array<std::vector<double>, 8> cylinder;  // CylinderArrays' fields, in its order
    CylinderArrays cylinders() const {
      return {cylinder[0].data(), cylinder[1].data(), cylinder[2].data(), cylinder[3].data(),
              cylinder[4].data(), cylinder[5].data(), cylinder[6].data(), cylinder[7].data()};
    }
  };
  std::array<Columns, 2> columns;
  for (int side = 0; side < 2; ++side) {
    Columns& c = columns[side];
    for (int i = 0; i < count; ++i) {
      const Placed& p = placed[i][side];
      c.x.push_back(p.center.x());
      c.y.push_back(p.center.y());
      c.z.push_back(p.center.z());
      c.radius.push_back(r);
      const CylinderInertial& k = p.cylinder;
      const double fields[8] = {k.center.x(), k.center.y(), k.center.z(), k.axis.x(),
                                k.axis.y(),   k.axis.z(),   k.halfLength, k.radius};
      for (int f = 0; f < 8; ++f) c.cylinder[f].push_back(fields[f]);
    }
  }
  const Columns &ca = columns[0], &cb = columns[1];
  const SphereArrays spheresA{ca.x.data(), ca.y.data(), ca.z.data(), ca.radius.data()};
  const SphereArrays spheresB{cb.x.data(), cb.y.data(), cb.z.data(), cb.radius.data()};
  std::vector<unsigned char> close(placed.size()), oriented(placed.size()), both(placed.size());
  // Before timing: the batch forms give the one-pair verdicts on every pair.
  relativeDistanceTestBatch(count, ca.x.data(), ca.y.data(), ca.z.data(), ca.radius.data(),
                            cb.x.data(), cb.y.data(), cb.z.data(), cb.radius.data(), close.data());
  orientationTestBatch(count, ca.cylinders(), cb.cylinders(), oriented.data());
  prefilterBatch(count, spheresA, spheresB, ca.cylinders(), cb.cylinders(), both.data());
  for (int i = 0; i < count; ++i) {
    const auto& pl = placed[i];
    if ((close[i] != 0) != relativeDistanceTest(pl[0].center, r, pl[1].center, r) ||
        (oriented[i] != 0) != orientationTest(pl[0].cylinder, pl[1].cylinder) ||
        both[i] != (close[i] & oriented[i])) {
      state.SkipWithError("the batch forms and the one-pair tests disagree");
      return;
    }
  }
  // The service's own forms: pass 1's relative distance test, branch-free over the inertial
  // bounding spheres (formed once per body, as the service does), keeping the pairs past it in
  // order; then pass 2's orientation tests, over the OrientationBlocks its placements fill
  // (OrientationTestForm::kBatch, for scenes with meshes), or one pair at a time on the
  // placed cylinders (kOnePair). The blocks are filled beforehand, from the bodies' states:
  // filling them is placing the bodies, which a pair pays with or without the prefilters (the
  // FCL query reads the same attitudes), and timed with it would bury the tests' few ns in
  // the placements' 30. Pass 1 keeping every pair is timed too: what it costs without the test.
  const auto pairStates = statesOf(batch.pairs);
  std::vector<InertialSphere> spheres;  // bodies 2k and 2k + 1 are pair k, as the service holds them
  std::vector<BodyPair> listed, near;
  for (const auto& pl : placed) {
    listed.emplace_back(static_cast<int>(spheres.size()), static_cast<int>(spheres.size()) + 1);
    for (const Placed& body : pl) spheres.push_back({body.center, r});
  }
  near.reserve(listed.size());
  const auto passOne = [&](bool distanceTest) {
    near.clear();
    keepNearPairs(listed, spheres.data(), true, distanceTest, near);
    return near.size();
  };
  std::vector<OrientationBlock<kOrientationBatchPairs>> blocks;
  for (std::size_t c = 0; c < placed.size(); ++c) {
    if (c % kOrientationBatchPairs == 0) blocks.emplace_back().count = 0;
    blocks.back().add(shape, pairStates[c][0], shape, pairStates[c][1]);
  }
  const auto serviceBatchForm = [&] {
    const std::size_t nearCount = passOne(true);
    std::size_t passed = 0;
    // Every pair passes [1]-[2] here (the batch's spheres overlap), so the blocks are those
    // pass 2 would fill from the near pairs.
    if (nearCount != placed.size()) return passed;
    for (auto& block : blocks) {
      block.test();
      for (int m = 0; m < block.count; ++m) passed += block.oriented[m];
    }
    return passed;
  };
  const auto serviceOnePairForm = [&] {
    const std::size_t nearCount = passOne(true);
    std::size_t passed = 0;
    for (std::size_t c = 0; c < nearCount; ++c) {
      const auto& pl = placed[static_cast<std::size_t>(near[c].first / 2)];
      passed += orientationTest(pl[0].cylinder, pl[1].cylinder);
    }
    return passed;
  };
  std::size_t onePairPassed = 0;
  for (const auto& pl : placed)
    onePairPassed += relativeDistanceTest(pl[0].center, r, pl[1].center, r) &&
                     orientationTest(pl[0].cylinder, pl[1].cylinder);
  if (serviceBatchForm() != onePairPassed || serviceOnePairForm() != onePairPassed) {
    state.SkipWithError("the service's forms and the one-pair tests disagree");
    return;
  }
  const auto saved = transformsOf(batch.saved);
  const fcl::CollisionGeometryd* model = fineBvh(BvhKind::kObbRss).get();
  constexpr int kPrefilterRepeats = 16;
  // A path that runs `form` (kept by value: it may be a temporary) kPrefilterRepeats times and
  // adds up what it returns.
  const auto repeated = [](const auto& form) {
    return [form]() -> std::size_t {
      std::size_t sum = 0;
      for (int rep = 0; rep < kPrefilterRepeats; ++rep) {
        sum += form();
        benchmark::ClobberMemory();
      }
      return sum;
    };
  };
  std::array<double, 8> seconds{};
  runPaired<8>(state,
               {[&] {
                  std::size_t passed = 0;
                  for (int rep = 0; rep < kPrefilterRepeats; ++rep) {
                    for (const auto& pl : placed)
                      passed += relativeDistanceTest(pl[0].center, r, pl[1].center, r) &&
                                orientationTest(pl[0].cylinder, pl[1].cylinder);
                    benchmark::ClobberMemory();
                  }
                  return passed;
                },
                [&] {
                  std::size_t passed = 0;
                  for (int rep = 0; rep < kPrefilterRepeats; ++rep) {
                    relativeDistanceTestBatch(count, ca.x.data(), ca.y.data(), ca.z.data(),
                                              ca.radius.data(), cb.x.data(), cb.y.data(),
                                              cb.z.data(), cb.radius.data(), close.data());
                    orientationTestBatch(count, ca.cylinders(), cb.cylinders(), oriented.data());
                    for (int i = 0; i < count; ++i) passed += close[i] & oriented[i];
                    benchmark::ClobberMemory();
                  }
                  return passed;
                },
                [&] { return collideBatch(model, saved); },
                [&] {
                  std::size_t passed = 0;
                  for (int rep = 0; rep < kPrefilterRepeats; ++rep) {
                    orientationTestBatch(count, ca.cylinders(), cb.cylinders(), oriented.data());
                    passed += oriented[rep];
                    benchmark::ClobberMemory();
                  }
                  return passed;
                },
                [&] {
                  std::size_t passed = 0;
                  for (int rep = 0; rep < kPrefilterRepeats; ++rep) {
                    prefilterBatch(count, spheresA, spheresB, ca.cylinders(), cb.cylinders(),
                                   both.data());
                    for (int i = 0; i < count; ++i) passed += both[i];
                    benchmark::ClobberMemory();
                  }
                  return passed;
                },
                repeated(serviceBatchForm), repeated([&] { return passOne(false); }),
                repeated(serviceOnePairForm)},
               seconds);
  const double tested =
      static_cast<double>(state.iterations()) * kPrefilterRepeats * static_cast<double>(count);
  const double prefilterPerPair = seconds[0] / tested;
  const double batchPerPair = seconds[1] / tested;
  const double queryPerPair =
      seconds[2] / (static_cast<double>(state.iterations()) * static_cast<double>(saved.size()));
  state.counters["prefilter_ns"] = 1e9 * prefilterPerPair;
  state.counters["batch_ns"] = 1e9 * batchPerPair;
  state.counters["orientation_batch_ns"] = 1e9 * seconds[3] / tested;
  state.counters["saved_query_ns"] = 1e9 * queryPerPair;
  state.counters["prefilter_over_query"] = prefilterPerPair / queryPerPair;
  state.counters["batch_over_query"] = batchPerPair / queryPerPair;
  // Over the whole batch: every pair pays the prefilters, the rejected ones save a query.
  const double savedShare = static_cast<double>(saved.size()) / static_cast<double>(count);
  state.counters["batch_cost_over_saving"] = prefilterPerPair / (queryPerPair * savedShare);
  state.counters["batch_form_cost_over_saving"] = batchPerPair / (queryPerPair * savedShare);
  // Both stages in one batch (prefilterBatch), its verdicts consumed as the two batches' are.
  const double fusedPerPair = seconds[4] / tested;
  state.SetLabel(batchInstructionsName(BatchInstructions::kBest));
  state.counters["fused_ns"] = 1e9 * fusedPerPair;
  state.counters["fused_over_query"] = fusedPerPair / queryPerPair;
  state.counters["fused_cost_over_saving"] = fusedPerPair / (queryPerPair * savedShare);
  // The service's forms less its pass 1 without [1]-[2]: for a scene with meshes
  // (OrientationTestForm::kAuto gives kBatch), and for one of chains.
  const double passOnePerPair = seconds[6] / tested;
  const double serviceBatchPerPair = seconds[5] / tested - passOnePerPair;
  const double serviceOnePairPerPair = seconds[7] / tested - passOnePerPair;
  state.counters["pass_one_box_only_ns"] = 1e9 * passOnePerPair;
  state.counters["service_batch_ns"] = 1e9 * serviceBatchPerPair;
  state.counters["service_batch_over_query"] = serviceBatchPerPair / queryPerPair;
  state.counters["service_batch_cost_over_saving"] =
      serviceBatchPerPair / (queryPerPair * savedShare);
  state.counters["service_one_pair_ns"] = 1e9 * serviceOnePairPerPair;
  state.counters["service_one_pair_over_query"] = serviceOnePairPerPair / queryPerPair;
}
BENCHMARK(BM_Paired_PrefilterWorth)->MinTime(0.5);

// 3. The orientation batch on each instruction path this CPU has (kEveryBatchPath: the widest,
// AVX2 at most, the SSE2 baseline), and the one-pair test, over the same placed cylinders of
// the overlap batch, in the same iterations. Each path must give the one-pair verdicts.
void BM_Paired_OrientationBatchPaths(benchmark::State& state) {
  const OverlapBatch& batch = overlapBatch(0);
  const Shape& shape = *fineBody().shape;
  const int count = static_cast<int>(batch.pairs.size());
  std::array<std::array<std::vector<double>, 8>, 2> fields;
  std::vector<std::array<CylinderInertial, 2>> cylinders;
  for (const MeshPair& p : batch.pairs) {
    auto& pair = cylinders.emplace_back();
    int side = 0;
    for (const MeshPose* pose : {&p.a, &p.b}) {
      const CylinderInertial c = placeCylinder(shape.boundingCylinder, pose->position, pose->rotation);
      pair[side] = c;
      const double f[8] = {c.center.x(), c.center.y(), c.center.z(), c.axis.x(),
                           c.axis.y(),   c.axis.z(),   c.halfLength, c.radius};
      for (int k = 0; k < 8; ++k) fields[side][k].push_back(f[k]);
      ++side;
    }
  }
  std::array<CylinderArrays, 2> arrays;
  for (int side = 0; side < 2; ++side) {
    const auto& f = fields[side];
    arrays[side] = {f[0].data(), f[1].data(), f[2].data(), f[3].data(),
                    f[4].data(), f[5].data(), f[6].data(), f[7].data()};
  }
  std::vector<unsigned char> pass(static_cast<std::size_t>(count));
  for (BatchInstructions use : kEveryBatchPath) {
    orientationTestBatch(count, arrays[0], arrays[1], pass.data(), use);
    for (int i = 0; i < count; ++i)
      if ((pass[i] != 0) != orientationTest(cylinders[i][0], cylinders[i][1])) {
        state.SkipWithError("a batch path and the one-pair test disagree");
        return;
      }
  }
  constexpr int kRepeats = 16;
  const auto batchPath = [&](BatchInstructions use) {
    return [&, use]() -> std::size_t {
      std::size_t passed = 0;
      for (int rep = 0; rep < kRepeats; ++rep) {
        orientationTestBatch(count, arrays[0], arrays[1], pass.data(), use);
        for (int i = 0; i < count; ++i) passed += pass[i];
        benchmark::ClobberMemory();
      }
      return passed;
    };
  };
  std::array<double, 4> seconds{};
  runPaired<4>(state,
               {batchPath(kEveryBatchPath[0]), batchPath(kEveryBatchPath[1]),
                batchPath(kEveryBatchPath[2]),
                [&]() -> std::size_t {
                  std::size_t passed = 0;
                  for (int rep = 0; rep < kRepeats; ++rep) {
                    for (const auto& c : cylinders) passed += orientationTest(c[0], c[1]);
                    benchmark::ClobberMemory();
                  }
                  return passed;
                }},
               seconds);
  const double tested = static_cast<double>(state.iterations()) * kRepeats * count;
  state.SetLabel(std::string(batchInstructionsName(kEveryBatchPath[0])) + " / " +
                 batchInstructionsName(kEveryBatchPath[1]) + " / " +
                 batchInstructionsName(kEveryBatchPath[2]));
  state.counters["best_ns"] = 1e9 * seconds[0] / tested;
  state.counters["avx2_ns"] = 1e9 * seconds[1] / tested;
  state.counters["baseline_ns"] = 1e9 * seconds[2] / tested;
  state.counters["one_pair_ns"] = 1e9 * seconds[3] / tested;
  state.counters["best_over_avx2"] = seconds[0] / seconds[1];
}
BENCHMARK(BM_Paired_OrientationBatchPaths)->MinTime(0.5);

// 3. The service itself on the batch's pairs that do not touch, laid out as one scene of
// isolated pairs (pair k moved to a 10 m grid point, so each body's only candidate is its
// partner): findContacts with the orientation test one pair at a time against in batches
// (OrientationTestForm). Both must find the same contacts (none) and counts. Both pay the same
// bounding spheres, grid, placements and FCL queries (of the pairs the test passes), so the
// difference per pair is what the batch form saves in the service. (Touching pairs would add
// FCL's contact queries, tens of microseconds each, to both.)
void BM_Paired_ServiceOrientationForms(benchmark::State& state) {
  const OverlapBatch& batch = overlapBatch(0);
  std::vector<MeshPair> apart;
  for (std::size_t k = 0; k < batch.pairs.size(); ++k)
    if (!batch.touches[k]) apart.push_back(batch.pairs[k]);
  std::vector<BodyState> states;
  for (std::size_t k = 0; k < apart.size(); ++k) {
    const MeshPair& p = apart[k];
    const Vec3 offset(10.0 * static_cast<double>(k % 64), 10.0 * static_cast<double>(k / 64), 0.0);
    for (const MeshPose* pose : {&p.a, &p.b}) {
      BodyState b;
      b.positionInertial = pose->position + offset;
      b.orientation = pose->orientation;
      states.push_back(b);
    }
  }
  std::array<std::unique_ptr<CollisionService>, 2> services;
  for (int form = 0; form < 2; ++form) {
    CollisionSettings settings;
    settings.orientationTestForm =
        form == 0 ? OrientationTestForm::kOnePair : OrientationTestForm::kBatch;
    services[form] = std::make_unique<CollisionService>(settings);
    services[form]->reserveBodies(static_cast<int>(states.size()));
    for (std::size_t i = 0; i < states.size(); ++i)
      services[form]->addBody(fineBody().shape, fineMass());
  }
  std::array<std::vector<Contact>, 2> contacts;
  std::array<HierarchyCounters, 2> counters;
  for (int form = 0; form < 2; ++form)
    services[form]->findContacts(states, contacts[form], &counters[form]);
  if (contacts[0].size() != contacts[1].size() ||
      counters[0].orientation.pairsPassed != counters[1].orientation.pairsPassed ||
      counters[0].orientation.pairsIn != apart.size()) {
    state.SkipWithError("the two forms differ, or a pair was not tested");
    return;
  }
  std::array<double, 2> seconds{};
  runPaired<2>(state,
               {[&] {
                  services[0]->findContacts(states, contacts[0]);
                  return contacts[0].size();
                },
                [&] {
                  services[1]->findContacts(states, contacts[1]);
                  return contacts[1].size();
                }},
               seconds);
  const double pairs = static_cast<double>(state.iterations()) * static_cast<double>(apart.size());
  state.counters["one_pair_ns"] = 1e9 * seconds[0] / pairs;
  state.counters["batch_ns"] = 1e9 * seconds[1] / pairs;
  state.counters["saved_ns"] = 1e9 * (seconds[0] - seconds[1]) / pairs;
  state.counters["batch_over_one_pair"] = seconds[1] / seconds[0];
  state.counters["pairs"] = static_cast<double>(apart.size());
  state.counters["oriented_share"] = static_cast<double>(counters[0].orientation.pairsPassed) /
                                     static_cast<double>(apart.size());
}
BENCHMARK(BM_Paired_ServiceOrientationForms)->MinTime(0.5);

// 1. The OBBRSS build with FCL's fitter against the fused one (geometry/fcl_geometry.cpp),
// on the fine mesh (mesh:0, 24,576 triangles) and on the 100,000-triangle STL (mesh:1).
const TriangleMesh& largeMesh();

void BM_Paired_BvhFit(benchmark::State& state) {
  const TriangleMesh& mesh = state.range(0) == 0 ? *fineBody().shape->mesh : largeMesh();
  std::array<double, 2> seconds{};
  auto build = [&](BvhFit fit) -> std::size_t {
    FclGeometry g = FclGeometry::fromMesh(mesh, BvhKind::kObbRss, fit);
    benchmark::DoNotOptimize(&g);
    return 1;
  };
  runPaired<2>(state, {[&] { return build(BvhFit::kFcl); }, [&] { return build(BvhFit::kFused); }},
               seconds);
  const double n = static_cast<double>(state.iterations());
  state.counters["fcl_fit_ms"] = 1e3 * seconds[0] / n;
  state.counters["fused_ms"] = 1e3 * seconds[1] / n;
  state.counters["fused_over_fcl"] = seconds[1] / seconds[0];
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
}
BENCHMARK(BM_Paired_BvhFit)->ArgName("mesh")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// 1. Collide cost on the trees of the two fitters, same near-contact batch; before timing,
// every pair must give the same contacts from both (the trees are the same to the bit).
void BM_Paired_BvhFitCollide(benchmark::State& state) {
  const std::vector<MeshPair>& pairs = nearBatch(static_cast<int>(state.range(0)));
  const auto tfs = transformsOf(pairs);
  const TriangleMesh& mesh = *fineBody().shape->mesh;
  const FclGeometry fused = FclGeometry::fromMesh(mesh, BvhKind::kObbRss, BvhFit::kFused);
  const FclGeometry reference = FclGeometry::fromMesh(mesh, BvhKind::kObbRss, BvhFit::kFcl);
  if (!sameBvh(fused, reference)) {
    state.SkipWithError("the fused fitter's tree differs from FCL's");
    return;
  }
  for (const MeshPair& p : pairs) {
    const FclPose a{p.a.position, p.a.rotation}, b{p.b.position, p.b.rotation};
    const auto c1 = fclContact(fused, a, fused, b), c2 = fclContact(reference, a, reference, b);
    if (c1.has_value() != c2.has_value() ||
        (c1 && (c1->touchingPairs != c2->touchingPairs || c1->point != c2->point ||
                c1->normal != c2->normal || c1->depth != c2->depth))) {
      state.SkipWithError("contacts differ between the two trees");
      return;
    }
  }
  std::array<double, 2> seconds{};
  std::size_t n = 0;
  runPaired<2>(state,
               {[&] {
                  n = 0;
                  for (const MeshPair& p : pairs)
                    n += fclContact(reference, {p.a.position, p.a.rotation}, reference,
                                    {p.b.position, p.b.rotation}) ? 1 : 0;
                  return n;
                },
                [&] {
                  n = 0;
                  for (const MeshPair& p : pairs)
                    n += fclContact(fused, {p.a.position, p.a.rotation}, fused,
                                    {p.b.position, p.b.rotation}) ? 1 : 0;
                  return n;
                }},
               seconds);
  const double calls = static_cast<double>(state.iterations()) * static_cast<double>(tfs.size());
  state.counters["fcl_fit_us"] = 1e6 * seconds[0] / calls;
  state.counters["fused_us"] = 1e6 * seconds[1] / calls;
  state.counters["fused_over_fcl"] = seconds[1] / seconds[0];
}
BENCHMARK(BM_Paired_BvhFitCollide)->ArgName("mix")->Arg(-1)->Arg(1)->MinTime(0.5);

// 5. The import pipeline against assimp's own read, flags 0 and the usual importer's flags,
// with its stages in the same iterations: the whole pipeline; without the BVH (what a scene
// pays until a pair first reaches FCL); io::importMesh alone; the BVH alone; assimp's read
// with io::importMesh's own flags.
void BM_Paired_Import(benchmark::State& state) {
  const std::string& path = largeStl();
  const TriangleMesh& body = largeMesh();
  std::array<double, 8> seconds{};
  runPaired<8>(state,
               {[&]() -> std::size_t {
                  MeshBody b = makeMeshBody(io::importMesh(path, 1.0).mesh);
                  benchmark::DoNotOptimize(&b.shape->fclGeometry());
                  return b.shape->mesh->triangles.size();
                },
                [&]() -> std::size_t {
                  MeshBody b = makeMeshBody(io::importMesh(path, 1.0).mesh);
                  return b.shape->mesh->triangles.size();
                },
                [&]() -> std::size_t { return io::importMesh(path, 1.0).mesh.triangles.size(); },
                [&]() -> std::size_t {
                  FclGeometry g = FclGeometry::fromMesh(body);
                  benchmark::DoNotOptimize(&g);
                  return 1;
                },
                [&] { return readWithAssimp(path, kAssimpReads[0].flags); },
                [&] { return readWithAssimp(path, kAssimpReads[1].flags); },
                [&] { return readWithAssimp(path, kAssimpReads[2].flags); },
                // FCL's node array alone, as BVHModel::endModel() allocates it (2N - 1 nodes of
                // 256 B): the part of the BVH build that no fitter can change.
                [&]() -> std::size_t {
                  auto* nodes = new (std::nothrow) fcl::BVNode<fcl::OBBRSSd>[2 * body.triangles.size() - 1];
                  benchmark::DoNotOptimize(nodes);
                  delete[] nodes;
                  return 1;
                }},
               seconds);
  const double n = static_cast<double>(state.iterations());
  const char* const names[] = {"pipeline_ms", "no_bvh_ms", "importMesh_ms", "bvh_ms",
                               "read0_ms",    "read_pp_ms", "read_ours_ms", "bvh_nodes_ms"};
  for (std::size_t k = 0; k < seconds.size(); ++k) state.counters[names[k]] = 1e3 * seconds[k] / n;
  state.counters["pipeline_over_read0"] = seconds[0] / seconds[4];
  state.counters["pipeline_over_read_pp"] = seconds[0] / seconds[5];
  state.counters["no_bvh_over_read0"] = seconds[1] / seconds[4];
  state.counters["no_bvh_over_read_pp"] = seconds[1] / seconds[5];
  state.counters["bvh_nodes_over_read0"] = seconds[7] / seconds[4];
}
BENCHMARK(BM_Paired_Import)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
}  // namespace scatter::bench
