#include "bench/scale_peers.h"

#include <malloc.h>

#include <algorithm>
#include <cstdint>
#include <utility>

#include "core/element_test.h"
#include "core/placement.h"
#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"

#ifdef SCATTER_HAVE_BULLET
#include <btBulletCollisionCommon.h>
#endif

namespace scatter::bench {

namespace {

// Pose set k of the scene into a method's states (the same bodies, in the same order).
void copyPoseSet(const ScaleScene& scene, int poseSet, HostStates& states) {
  std::copy(scene.states[poseSet].begin(), scene.states[poseSet].end(), states.begin());
}

}  // namespace

std::size_t heapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

// The service with the scene's bodies, warmed by a step on each pose set (ending on set 0): the
// scratch and the reused report are sized (a fresh report of 10^6 spheres, 30 MB of contacts,
// is fresh memory, a page fault per 4 kB: 20 ms a step on the VM when every step makes one).
ScatterStep::ScatterStep(const ScaleScene& scene, int n, const CollisionSettings& settings)
    : scene_(scene) {
  const std::size_t heapBefore = heapInUse();
  states_.reserve(static_cast<std::size_t>(n));
  service_ = std::make_unique<CollisionService>(settings);
  service_->reserveBodies(n);
  for (int i = 0; i < n; ++i) service_->addBody(scene.shape, scene.mass);
  states_.assign(scene.states[1].begin(), scene.states[1].end());
  service_->collide(states_, report_);
  copyPoseSet(scene, 0, states_);
  service_->collide(states_, report_);
  heapBytes_ = heapInUse() - heapBefore - states_.capacity() * sizeof(BodyState);
}

void ScatterStep::pose(int poseSet) {
  if (!hostOnServiceThreads_) {
    copyPoseSet(scene_, poseSet, states_);
    return;
  }
  const std::vector<BodyState>& from = scene_.states[poseSet];
  service_->parallelForBodies([&](int begin, int end) {
    std::copy(from.begin() + begin, from.begin() + end, states_.begin() + begin);
  });
}

void ScatterStep::step() {
  service_->collide(states_, report_);
  contacts_ = static_cast<long>(report_.contacts.size());
  impulses_ = static_cast<long>(report_.impulses.size());
}

void PeerPairs::test(int i, int j) {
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

namespace {

bool fclPairCallback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* pairs = static_cast<PeerPairs*>(data);
  pairs->test(static_cast<int>(reinterpret_cast<std::intptr_t>(o1->getUserData())),
              static_cast<int>(reinterpret_cast<std::intptr_t>(o2->getUserData())));
  return false;  // go on
}

}  // namespace

template <class Manager>
FclStep<Manager>::FclStep(const ScaleScene& scene, int n) : scene_(scene) {
  const std::size_t heapBefore = heapInUse();
  // A sphere, or the chain's bounding cylinder, whose AABB holds the chain (FCL's cylinders
  // lie along z, the body axis is x: placeAll turns them).
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  if (scene.shape->isCentredSphere)
    geometry = std::make_shared<fcl::Sphered>(scene.shape->boundingSphere.radius);
  else
    geometry = std::make_shared<fcl::Cylinderd>(scene.shape->boundingCylinder.radius,
                                                scene.shape->boundingCylinder.length);
  std::vector<fcl::CollisionObjectd*> raw;
  objects_.reserve(n);
  raw.reserve(n);
  for (int i = 0; i < n; ++i) {
    objects_.push_back(std::make_unique<fcl::CollisionObjectd>(geometry));
    objects_.back()->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(i)));
    raw.push_back(objects_.back().get());
  }
  pairs_.scene = &scene;
  pairs_.centers.resize(n);
  pairs_.states = &states_;
  states_.assign(scene.states[0].begin(), scene.states[0].end());
  placeAll();
  manager_ = std::make_unique<Manager>();
  manager_->registerObjects(raw);
  manager_->setup();
  manager_->collide(&pairs_, fclPairCallback);
  heapBytes_ = heapInUse() - heapBefore - states_.capacity() * sizeof(BodyState);
}

template <class Manager>
void FclStep<Manager>::placeAll() {
  const bool sphere = scene_.shape->isCentredSphere;
  Mat3 zToX;  // b^T M with M e_z = e_x
  zToX << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const Mat3 rotation = rotationBodyToInertial(states_[i]);
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = sphere ? Mat3::Identity() : Mat3(rotation * zToX);
    tf.translation() = states_[i].positionInertial;
    objects_[i]->setTransform(tf);
    objects_[i]->computeAABB();
    pairs_.centers[i] =
        states_[i].positionInertial + rotation * scene_.shape->boundingSphere.centerBody;
  }
}

template <class Manager>
void FclStep<Manager>::pose(int poseSet) {
  copyPoseSet(scene_, poseSet, states_);
}

template <class Manager>
void FclStep<Manager>::step() {
  placeAll();
  manager_->update();
  pairs_.contacts = 0;
  manager_->collide(&pairs_, fclPairCallback);
}

template class FclStep<fcl::DynamicAABBTreeCollisionManagerd>;
template class FclStep<fcl::DynamicAABBTreeCollisionManager_Arrayd>;

#ifdef SCATTER_HAVE_BULLET
struct BulletStep::World {
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &configuration};
  std::vector<std::unique_ptr<btCollisionShape>> children;
  std::unique_ptr<btCollisionShape> shape;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
};

BulletStep::BulletStep(const ScaleScene& scene, int n) : scene_(scene) {
  const std::size_t heapBefore = heapInUse();
  world_ = std::make_unique<World>();
  World& w = *world_;
  // The body: one sphere, or a compound of the chain's spheres on the body x axis.
  const SphereChain& chain = scene.shape->chain;
  if (scene.shape->isCentredSphere) {
    w.shape = std::make_unique<btSphereShape>(chain.radius[0]);
  } else {
    auto compound = std::make_unique<btCompoundShape>(true, chain.size());
    for (int k = 0; k < chain.size(); ++k) {
      w.children.push_back(std::make_unique<btSphereShape>(chain.radius[k]));
      btTransform local;
      local.setIdentity();
      local.setOrigin(btVector3(chain.x[k], 0, 0));
      compound->addChildShape(local, w.children.back().get());
    }
    w.shape = std::move(compound);
  }
  states_.assign(scene.states[0].begin(), scene.states[0].end());
  w.objects.reserve(n);
  for (int i = 0; i < n; ++i) {
    w.objects.push_back(std::make_unique<btCollisionObject>());
    w.objects.back()->setCollisionShape(w.shape.get());
    w.objects.back()->setCollisionFlags(0);  // dynamic: every pair is considered
    w.objects.back()->setActivationState(DISABLE_DEACTIVATION);
  }
  placeAll();
  for (auto& o : w.objects) w.world.addCollisionObject(o.get());
  w.world.performDiscreteCollisionDetection();
  heapBytes_ = heapInUse() - heapBefore - states_.capacity() * sizeof(BodyState);
}

BulletStep::~BulletStep() {
  for (auto& o : world_->objects) world_->world.removeCollisionObject(o.get());
}

void BulletStep::pose(int poseSet) {
  copyPoseSet(scene_, poseSet, states_);
}

void BulletStep::placeAll() {
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const BodyState& s = states_[i];
    const btTransform tf(
        btQuaternion(s.orientation.x(), s.orientation.y(), s.orientation.z(), s.orientation.w()),
        btVector3(s.positionInertial.x(), s.positionInertial.y(), s.positionInertial.z()));
    world_->objects[i]->setWorldTransform(tf);
  }
}

void BulletStep::step() {
  placeAll();
  world_->world.performDiscreteCollisionDetection();
}

long BulletStep::contacts() const {
  std::vector<std::pair<const void*, const void*>> touching;
  const btCollisionDispatcher& dispatcher = world_->dispatcher;
  for (int m = 0; m < dispatcher.getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    bool touches = false;
    for (int k = 0; k < manifold->getNumContacts(); ++k)
      touches |= manifold->getContactPoint(k).getDistance() <= 0;
    if (touches) touching.emplace_back(manifold->getBody0(), manifold->getBody1());
  }
  std::sort(touching.begin(), touching.end());
  return std::unique(touching.begin(), touching.end()) - touching.begin();
}
#endif

}  // namespace scatter::bench
