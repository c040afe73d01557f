// The collision step of each method of the scale benchmarks (issue 5) on a scale scene, set up
// once, so that a benchmark can time one method alone or several side by side, step by step:
// - ScatterStep: CollisionService::collide() (bounding spheres, grid broadphase, relative
//   distance test [1]-[2], orientation test [3]-[7], element test [8]-[11], impulses [36]);
// - FclStep<Manager>: every object's transform and AABB set, manager.update(), then
//   manager.collide() whose callback runs scatter's own hierarchy after the AABB test, so FCL is
//   measured as a broadphase in front of the same narrowphase, at its strongest; no impulses;
// - BulletStep: every object's world transform set, performDiscreteCollisionDetection() (AABB
//   update, broadphase, Bullet's own sphere and compound narrowphase, contact manifolds); no
//   impulses; double-precision Bullet (the -float64 libraries), as scatter is double.
// pose(k) copies the scene's pose set k into the method's states (not part of a step); step()
// is the step. heapBytes: the heap growth (glibc mallinfo2) of building the method's world and
// running one step, without the scene's own states.
#pragma once

#include <fcl/fcl.h>

#include <cstddef>
#include <memory>
#include <vector>

#include "bench/scale_scene.h"
#include "core/collision_service.h"
#include "core/huge_page_allocator.h"

namespace scatter::bench {

std::size_t heapInUse();

// Every method's own states, as a host at 10^6 bodies would keep them: on transparent huge
// pages (core/huge_page_allocator.h; 112 MB of states read at random, a TLB miss a read on
// 4 kB pages). The same for the peers, whose pair tests read them too.
using HostStates = std::vector<BodyState, HugePageAllocator<BodyState>>;

class ScatterStep {
 public:
  ScatterStep(const ScaleScene& scene, int n, const CollisionSettings& settings);
  void pose(int poseSet);
  void step();
  // pose() writes the states from the service's threads (CollisionService::parallelForBodies),
  // as a host whose integrator runs on them would, instead of from the calling thread.
  void setHostOnServiceThreads(bool on) { hostOnServiceThreads_ = on; }

  CollisionService& service() { return *service_; }
  HostStates& states() { return states_; }
  std::size_t heapBytes() const { return heapBytes_; }
  long contacts() const { return contacts_; }
  long impulses() const { return impulses_; }

 private:
  const ScaleScene& scene_;
  HostStates states_;
  std::unique_ptr<CollisionService> service_;
  CollisionReport report_;  // reused from step to step, as a host would
  bool hostOnServiceThreads_ = false;
  std::size_t heapBytes_ = 0;
  long contacts_ = 0, impulses_ = 0;
};

// The pair work FCL's callback does once its manager reports an AABB pair: scatter's hierarchy
// after the broadphase, on bounding spheres formed in the update loop.
struct PeerPairs {
  const ScaleScene* scene = nullptr;
  const HostStates* states = nullptr;
  std::vector<Vec3> centers;
  long contacts = 0;

  void test(int i, int j);
};

template <class Manager>
class FclStep {
 public:
  FclStep(const ScaleScene& scene, int n);
  void pose(int poseSet);
  void step();

  std::size_t heapBytes() const { return heapBytes_; }
  long contacts() const { return pairs_.contacts; }

 private:
  void placeAll();

  const ScaleScene& scene_;
  HostStates states_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects_;
  PeerPairs pairs_;
  std::unique_ptr<Manager> manager_;
  std::size_t heapBytes_ = 0;
};

using FclTreeStep = FclStep<fcl::DynamicAABBTreeCollisionManagerd>;
using FclArrayStep = FclStep<fcl::DynamicAABBTreeCollisionManager_Arrayd>;

#ifdef SCATTER_HAVE_BULLET
class BulletStep {
 public:
  BulletStep(const ScaleScene& scene, int n);
  ~BulletStep();
  void pose(int poseSet);
  void step();

  std::size_t heapBytes() const { return heapBytes_; }
  // Body pairs with a manifold point at distance <= 0 after the last step (Bullet keeps points
  // up to its contact breaking threshold, 2 cm, apart, and a compound pair may hold several
  // manifolds). Counted on demand, outside any timing.
  long contacts() const;

 private:
  struct World;  // Bullet's objects (scale_peers.cpp), so this header needs no Bullet include
  void placeAll();
  const ScaleScene& scene_;
  HostStates states_;
  std::unique_ptr<World> world_;
  std::size_t heapBytes_ = 0;
};
#endif

}  // namespace scatter::bench
