// The collision service: what a host 6DOF program embeds (model.md sections 1-3).
//
// A host registers each body's shape and mass properties once, then at the end of each of its
// integration steps hands over the bodies' states; the service finds the contacts through the
// decision hierarchy (broadphase, relativeDistanceTest [1-2], orientationTest [3-7], element
// test [8-11]) and resolves them with the impulse of [36], changing velocities and angular
// rates in place. Positions and attitudes are never changed. The service knows nothing of
// integrators or files. Results are a pure function of the registered bodies, the settings
// and the states.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/body_state.h"
#include "core/broadphase.h"
#include "core/contact.h"
#include "core/impulse.h"
#include "core/mass_properties.h"
#include "core/shape.h"

namespace scatter {

class ThreadPool;

// Each stage of the hierarchy can be switched off to measure its worth; a switched-off stage
// passes every pair on and counts nothing. Switching stages off never changes the contacts
// found (the prefilters are conservative), only the cost.
struct HierarchySwitches {
  bool broadphase = true;  // grid over the bounding spheres (core/broadphase.h); off: all pairs
  bool relativeDistanceTest = true;
  bool orientationTest = true;
};

// How pass 2 runs the orientation test [3]-[7]. Both forms give the same verdicts, bit for bit
// (geometry/prefilter_batch.h), so the same contacts and counters; only the cost differs
// (docs/performance.md, issue 3).
enum class OrientationTestForm {
  // kBatch where some body type is a mesh, else kOnePair. A mesh pair the test rejects saves
  // an FCL query (about 180 ns for the bundled fine mesh), and the batch costs a third of the
  // one-pair test. Where every element test is a chain's or a canal's (tens of ns), the
  // block's bookkeeping cost more than the batch saved (72,200 chains: pass 2 2.2 -> 2.4 ms).
  kAuto,
  kOnePair,  // orientationTest, pair by pair
  kBatch,    // orientationTestBatch over blocks of kOrientationBatchPairs near pairs, then the
             // rest of each pair's stages
};
// Pairs per batch: their rotations and cylinders (17 kB, core/orientation_block.h) stay in L1
// until the element tests read them.
inline constexpr int kOrientationBatchPairs = 64;

struct StageCount {
  std::uint64_t pairsIn = 0;
  std::uint64_t pairsPassed = 0;
};

struct HierarchyCounters {
  StageCount broadphase;  // pairsIn: N(N-1)/2; pairsPassed: candidate pairs
  StageCount relativeDistance;
  StageCount orientation;
  StageCount element;  // pairsPassed: contacts
  HierarchyCounters& operator+=(const HierarchyCounters& other);
};

struct CollisionSettings {
  double restitution = 1.0;  // CR in [0, 1], every pair
  // Contacts are resolved in a fixed order (by bodyA, then bodyB) in sweeps, repeated until
  // none approaches. A sweep applies at least one impulse or ends the loop; the bound stops a
  // jammed cluster from looping on, and CollisionReport says when it was reached.
  int maxSweeps = 1000;
  HierarchySwitches switches;
  // Threads for the pair tests (broadphase, both prefilters, element tests; issue 5). 1 by
  // default: a host program usually has its own threads, and must ask for more. 0: the
  // hardware's concurrency. Results are the same bits for any count (contacts are put in
  // (bodyA, bodyB) order before resolution, which stays on one thread).
  int threads = 1;
  // Below this many bodies a step runs on the calling thread whatever `threads` says: a step of
  // 10^4 bodies takes about a millisecond, and waking the workers for each of its parallel
  // passes costs more than they save (measured on a shared 2-core VM). Same results either way.
  int minBodiesForThreads = 20000;
  // After a parallel pass the worker threads poll for the next one this long before they
  // sleep (a step's passes come a fraction of a millisecond apart, and waking a sleeping
  // thread took 20-180 us on the 2-core VM). They burn their cores meanwhile: a host that
  // needs those cores between collision steps can set 0.
  int workerSpinMicroseconds = 2000;
  // The broadphase keeps its candidate pairs between calls (a Verlet list, core/pair_list.h)
  // with this skin, in units of the bodies' median bounding radius: the list is rebuilt only
  // once the bodies have moved relative to one another by more than the skin on some axis.
  // Larger: rebuilt less often, but more pairs to filter each step. 0: rebuilt every call.
  // The contacts are the same for any value (the candidates are), only the cost differs.
  double pairListSkin = 0.5;
  OrientationTestForm orientationTestForm = OrientationTestForm::kAuto;
  // The bound of TooManyContactsError: max(contactsRefusedAtLeast, contactsPerBodyRefused x
  // bodies) contacts in one step. Positive (infinity: no bound).
  double contactsPerBodyRefused = 32.0;
  double contactsRefusedAtLeast = 0x1p20;
};

// Past this many clustered contacts (contacts of bodies in more than one near pair) a step
// resolves them island by island even on one thread: their states no longer stay in cache
// from one sweep over all of them to the next (16,384 contacts touch about 3 MB of states).
// Below it, one pass over all of them per sweep costs less than finding the islands (72,200
// spheres on one thread: 9,100 clustered contacts, 0.3 ms a step less). The same results
// either way.
inline constexpr std::size_t kIslandSweepsAbove = 16384;

// More contacts in one step than bodies that do not pass through one another make: packed
// equal spheres make 6 a body at most (12 neighbours each), jammed chains about the same. A
// crowd of bodies inside one another makes one for every pair: 6,000 spheres within a
// micrometre make 1.8e7, each with its lever and impulses (about 700 bytes). Past the bound
// (CollisionSettings::contactsPerBodyRefused, contactsRefusedAtLeast: 32 a body, at least
// 2^20), pass 2 stops taking new chunks and the step is refused before any state is changed
// (a step with more near pairs than the bound defers its isolated contacts to the sweeps).
class TooManyContactsError : public CrowdRefusedError {
 public:
  TooManyContactsError(std::int64_t contactsFound, int bodies, double bound);
  std::int64_t contactsFound;  // by the chunks that ran: more than `bound`
  int bodies;
  double bound;
};

struct CollisionReport {
  std::vector<Contact> contacts;         // every contact found, in resolution order
  std::vector<AppliedImpulse> impulses;  // in the order applied
  int sweeps = 0;
  bool sweepLimitReached = false;  // some contact still approached after maxSweeps
  HierarchyCounters counters;      // of this call
};

// Per-body bytes the service holds, for the memory figures of issue 5 (capacities, so what is
// reserved counts). The host's BodyState array is not included.
struct ServiceMemory {
  std::size_t bodyRecords = 0;  // the per-body index into the interned (shape, mass) table
  std::size_t tables = 0;       // the interned shapes' pointers and mass properties (not the
                                // shapes' own geometry, which the host shares with the service)
  std::size_t stepScratch = 0;  // buffers of a step, kept between steps (sphere centres, grid,
                                // candidates, contacts)
  std::size_t total() const { return bodyRecords + tables + stepScratch; }
};

class CollisionService {
 public:
  // Throws std::invalid_argument for a restitution outside [0, 1], maxSweeps < 1,
  // threads < 0, workerSpinMicroseconds < 0 or a negative or non-finite pairListSkin.
  explicit CollisionService(CollisionSettings settings = {});
  ~CollisionService();
  // A copy has the same bodies and settings, and its own (empty) scratch and threads.
  CollisionService(const CollisionService& other);
  CollisionService& operator=(const CollisionService& other);
  CollisionService(CollisionService&&) noexcept;
  CollisionService& operator=(CollisionService&&) noexcept;

  // Registers a body; ids are 0, 1, 2, ... in registration order and index the state spans.
  // Bodies with the same shape pointer and the same mass properties (bit for bit) share one
  // entry of an interned table, so a body costs a 4-byte index (issue 5, memory).
  BodyId addBody(std::shared_ptr<const Shape> shape, const MassProperties& mass);
  // Room for `count` bodies, so a large scene holds exactly what it registers.
  void reserveBodies(int count) { typeOf_.reserve(static_cast<std::size_t>(count)); }
  int bodyCount() const { return static_cast<int>(typeOf_.size()); }
  const Shape& shape(BodyId id) const { return *shapes_[types_[typeOf_[id]].shape]; }
  const MassProperties& massProperties(BodyId id) const {
    return masses_[types_[typeOf_[id]].mass];
  }
  // Distinct (shape, mass properties) pairs registered.
  int bodyTypeCount() const { return static_cast<int>(types_.size()); }

  const CollisionSettings& settings() const { return settings_; }
  void setSwitches(const HierarchySwitches& switches) { settings_.switches = switches; }
  // Throws std::invalid_argument for threads < 0.
  void setThreads(int threads);

  // The contacts at these poses, without resolving them, in (bodyA, bodyB) order.
  // states.size() == bodyCount(). Uses the service's scratch buffers: one call at a time per
  // service (several services may run at once).
  std::vector<Contact> findContacts(std::span<const BodyState> states,
                                    HierarchyCounters* counters = nullptr) const;
  // The same into `contacts` (replaced), reusing its capacity. If it throws (a crowded scene:
  // CoincidentBodiesError, CrowdedSceneError, TooManyContactsError; an allocation),
  // `contacts` is left empty, not holding a previous call's contacts.
  void findContacts(std::span<const BodyState> states, std::vector<Contact>& contacts,
                    HierarchyCounters* counters = nullptr) const;

  // The lever ([24], [35]-[36]) of a contact this service found, as its resolution loop forms
  // it: centredSpheresLever for two centred spheres, else contactLever from the attitudes in
  // `states` (which the resolution does not change). For a host that applies impulses to the
  // service's contacts itself, and for tests that replay the loop.
  ContactLever contactLeverOf(const Contact& contact, std::span<const BodyState> states) const;

  // Finds the contacts and resolves them, updating velocities and angular rates in `states`.
  CollisionReport collide(std::span<BodyState> states);
  // The same into `report` (replaced: every field is this call's), reusing its vectors'
  // capacity. For a host that steps many times: a fresh report's arrays are fresh memory, a
  // page fault per 4 kB on first touch, and at 10^6 spheres (30 MB of contacts) those faults
  // took 20 of a step's 97 ms on the 2-core VM (docs/performance.md). If it throws, the
  // report's contacts and impulses are left empty. A crowd at one centre, a crowded grid or
  // too many contacts (CoincidentBodiesError, CrowdedSceneError, TooManyContactsError, each a
  // CrowdRefusedError) is refused before any state is touched; an allocation failing during
  // the pair tests may leave in `states` the impulses of isolated contacts resolved before it.
  void collide(std::span<BodyState> states, CollisionReport& report);

  // Runs fn(begin, end) over the body ids [0, bodyCount()) in blocks, on the service's
  // threads: each block on the thread that forms those bodies' bounding spheres in a step, and,
  // the pair list being in body order, tests most of their pairs. A host's per-body work (its
  // integrator) run this way leaves each state in the cache of the thread that reads it next;
  // written on the host's one thread instead, every state another thread reads is a line
  // passed between the cores (about 200 ns each on the 2-vCPU VM, docs/performance.md). fn
  // must touch only the bodies of its range; every block has run when this returns (an
  // exception from fn is rethrown, the lowest block's). Runs on the caller alone where a step
  // would (one thread, or fewer than minBodiesForThreads bodies). Like a step, one call at a
  // time per service: it uses the step's pool.
  void parallelForBodies(const std::function<void(int begin, int end)>& fn) const;

  // Totals over every collide() call since construction.
  const HierarchyCounters& totalCounters() const { return totals_; }

  // What the service holds now (after a step it includes that step's kept scratch).
  ServiceMemory memory() const;
  // How many times the broadphase's pair list was built (core/pair_list.h), for benchmarks.
  std::int64_t pairListRebuilds() const;

 private:
  struct BodyType {
    std::uint32_t shape;  // into shapes_
    std::uint32_t mass;   // into masses_
  };
  struct Scratch;  // a step's buffers and the thread pool (collision_service.cpp)
  Scratch& scratch() const;
  // The pool a step of this many bodies runs on (created on first use), or none.
  ThreadPool* stepPool() const;
  // fn(begin, end) over [0, bodyCount()) in the bounding-sphere pass's blocks, on `pool`.
  void forEachBodyBlock(ThreadPool* pool, const std::function<void(int, int)>& fn) const;
  // collide() without its clean-up on an exception.
  void collideInto(std::span<BodyState> states, CollisionReport& report);
  // findContacts into `contacts` (replaced; with threads its elements are overwritten in
  // place, see joinChunkContacts); for collide(), `resolving` is the same states,
  // writable: then each contact's ContactLever is kept in the scratch, and a contact between
  // two bodies that have no other candidate is resolved on the spot (collide() resolves the
  // rest; all of them where the near pairs outnumber TooManyContactsError's bound, so that a
  // refused step changes no state). Without threads the chunks, run in order, write straight
  // into `contacts`; with threads those of thread 0 up to the first it did not run do
  // (`direct`), and each other chunk keeps its own, joined into `contacts` at the end, or,
  // with `deferJoin`, left in the chunks (collide() joins them itself).
  void findContactsWith(std::span<const BodyState> states, HierarchyCounters* counters,
                        std::span<BodyState> resolving, std::vector<Contact>& contacts,
                        bool deferJoin = false) const;
  // The chunks' contacts, in chunk order, as `contacts` (`count` of them in all), each chunk's
  // that pass 2 did not write there copied on the pool thread that found them, where
  // `alsoPerChunk(k, thread)` (if any) runs too; `alongside` (if any) runs meanwhile, as one
  // more task.
  static void joinChunkContacts(const Scratch& s, std::vector<Contact>& contacts,
                                std::size_t count, ThreadPool& pool,
                                const std::function<void(int, int)>& alsoPerChunk = {},
                                const std::function<void()>& alongside = {});
  // Throws std::invalid_argument unless there is one state per registered body.
  void requireOneStatePerBody(std::size_t stateCount) const;
  // Every body type a centred sphere: the clustered contacts keep CentredSpheresLevers, their
  // normals inside, instead of ContactLevers.
  bool centredSpheresOnly() const;
  // Whether pass 2 tests orientations in batches (settings_.orientationTestForm).
  bool orientationTestInBatches() const;
  double medianBoundingRadius() const;

  CollisionSettings settings_;
  std::vector<std::shared_ptr<const Shape>> shapes_;
  std::vector<MassProperties> masses_;
  std::vector<BodyType> types_;
  std::vector<std::uint32_t> typeOf_;  // per body: its BodyType
  // Interning: shape pointer, mass properties' bytes and (shape, mass) to their indices.
  std::unordered_map<const Shape*, std::uint32_t> shapeIndex_;
  std::unordered_map<std::string, std::uint32_t> massIndex_;
  std::unordered_map<std::uint64_t, std::uint32_t> typeIndex_;
  HierarchyCounters totals_;
  mutable std::unique_ptr<Scratch> scratch_;
};

// A service that also owns the states: for hosts that hand the state over once and read it
// back, or for the CLI's `collide`.
class OwningCollisionService {
 public:
  explicit OwningCollisionService(CollisionSettings settings = {}) : service_(settings) {}
  BodyId addBody(std::shared_ptr<const Shape> shape, const MassProperties& mass,
                 const BodyState& initial) {
    states_.push_back(initial);
    return service_.addBody(std::move(shape), mass);
  }
  BodyState& state(BodyId id) { return states_[id]; }
  const std::vector<BodyState>& states() const { return states_; }
  CollisionReport collide() { return service_.collide(states_); }
  CollisionService& service() { return service_; }

 private:
  CollisionService service_;
  std::vector<BodyState> states_;
};

}  // namespace scatter
