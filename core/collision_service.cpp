#include "core/collision_service.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "core/broadphase.h"
#include "core/element_test.h"
#include "core/huge_page_allocator.h"
#include "core/impulse.h"
#include "core/island_links.h"
#include "core/near_pairs.h"
#include "core/orientation_block.h"
#include "core/pair_list.h"
#include "core/placement.h"
#include "core/thread_pool.h"
#include "geometry/orientation_test.h"

namespace scatter {
namespace {

// Bodies per task when computing the bounding spheres, and rows of the all-pairs loop per task
// when the broadphase is switched off.
constexpr int kSphereBlock = 8192;

constexpr int kAllPairsRows = 64;
// Impulses in sweeps below this are put in order by rank (Scratch::SweepBits): a step's bits
// are sweeps x contacts / 8 bytes a thread. A step with later ones is sorted by counting.
constexpr int kRankedSweeps = 64;
constexpr std::size_t kPrefetchAhead = 8;  // candidate pairs

// Pass 2's per-pair steps are lambdas shared by its two loops (OrientationTestForm). Left to
// the compiler, the one-pair loop of 72,200 chains ran 10% slower (its steps called, not
// inlined); with every step inlined, keepContact's four copies pushed std::vector's
// emplace_back out of line and 72,200 spheres ran 4% slower. So: the steps inlined, keepContact
// once, and the block loop in a function of its own.
#if defined(__GNUC__)
#define SCATTER_INLINE_LAMBDA __attribute__((always_inline))
#define SCATTER_NOINLINE_LAMBDA __attribute__((noinline))
#else
#define SCATTER_INLINE_LAMBDA
#define SCATTER_NOINLINE_LAMBDA
#endif

// Every cache line of an object: a byte every 64 from its first, and its last, so whatever its
// alignment (a state's 112 bytes span two or three lines, and the resolution reads its last
// bytes, the angular rate). kWrite: 1 where it will be written.
template <int kWrite = 0, class T>
void prefetchLines(const T* object) {
  const char* bytes = reinterpret_cast<const char*>(object);
  for (std::size_t offset = 0; offset < sizeof(T); offset += 64)
    __builtin_prefetch(bytes + offset, kWrite);
  __builtin_prefetch(bytes + sizeof(T) - 1, kWrite);
}
template <int kWrite>
void prefetchState(const BodyState& state) {
  prefetchLines<kWrite>(&state);
}

// Links the islands of a list of clustered contacts (core/island_links.h), fetching the
// parents of the contact a few ahead (bodyB is anywhere in memory).
template <class ClusteredList>
void linkContactIslands(const ClusteredList& list, int* parent) {
  for (std::size_t q = 0; q < list.size(); ++q) {
    if (q + kPrefetchAhead < list.size()) {
      const auto [a, b] = list[q + kPrefetchAhead].bodies;
      __builtin_prefetch(parent + a, 1);
      __builtin_prefetch(parent + b, 1);
    }
    linkIslands(parent, list[q].bodies.first, list[q].bodies.second);
  }
}

}  // namespace

// A step's buffers, kept between steps so a step of 10^6 bodies allocates nothing once warm,
// and the pool of threads. Everything a chunk writes is its own (Chunk k), so the contacts,
// counters and their merge in chunk order do not depend on which thread ran what.
struct CollisionService::Scratch {
  std::unique_ptr<ThreadPool> pool;
  ThreadPool* activePool = nullptr;  // the pool of the last findContacts, or none
  struct ClusteredContact {
    int index;  // into the contacts
    BodyPair bodies;
  };
  struct TypeSphere {  // each BodyType's bounding sphere, as the per-body loop needs it
    Vec3 centerBody;
    double radius;
    bool atOrigin;  // centred on the c.g.: the inertial centre is the position, no rotation
  };
  std::vector<TypeSphere> typeSpheres;
  // Per body; read at random in pass 1 (HugePageAllocator: 32 MB at 10^6 bodies).
  std::vector<InertialSphere, HugePageAllocator<InertialSphere>> spheres;
  PairList pairList;
  int skinBodies = -1;  // the body count `skin` was found for
  double skin = 0.0;    // metres
  // Each chunk and each group is written by one thread at a time, and the next one by another:
  // a cache line of their own each, or every push_back and counter of one would take the line
  // from the other core.
  struct alignas(64) Chunk {
    std::vector<BodyPair> allPairs;  // with the broadphase switched off
    std::vector<BodyPair> near;      // the pairs past the box and relative distance tests
    std::vector<Contact> contacts;
    std::vector<ContactLever> levers;  // collide(): per clustered contact (an isolated one's
                                       // lever lives only while it is resolved)
    std::vector<CentredSpheresLever> sphereLevers;  // instead, in a scene of centred spheres
    HierarchyCounters counters;
    // collide(): the isolated contacts' impulses (index within the chunk until collide()
    // adds the contacts of the chunks before), and the other contacts (index within the
    // chunk; bodies side by side, for the union-find).
    std::vector<AppliedImpulse> impulses;
    std::vector<ClusteredContact> clustered;
    int contactCount = 0;  // found by the chunk (in `contacts`, or in place if `direct`)
    bool direct = false;   // pass 2 wrote its contacts in their places in the joined list
    int joinedOn = 0;      // collide(): the thread that joined it
    int sweeps = 0;
    bool limitReached = false;
  };
  std::vector<Chunk> chunks;
  int chunksUsed = 0;  // by the last findContacts
  // Pass 2 on thread 0: chunks [0, directChunks) are `direct`, their contacts the first
  // directContacts of the joined list.
  int directChunks = 0;
  std::size_t directContacts = 0;
  std::vector<int> contactsBefore;  // per chunk, during collide()
  struct alignas(64) Group {  // a group of islands of clustered contacts, during collide()
    // In contact order; (bodyA, bodyB) side by side is what the skip test of every sweep reads.
    std::vector<ClusteredContact> contacts;
    std::vector<const ContactLever*> levers;
    std::vector<const CentredSpheresLever*> sphereLevers;  // instead (centredSpheresOnly())
    std::vector<int> evaluatedAt;
    // The islands as lists of positions in the arrays above, each in contact order: the first
    // position of each island, each position's next in its island (-1: the last), and the
    // positions island after island.
    std::vector<int> islandFirst, islandNext, islandOrder;
    std::vector<AppliedImpulse> impulses;
    int sweptOn = 0;  // the thread that swept it
    int sweeps = 0;
    bool limitReached = false;
  };
  std::vector<Group> groups;
  // The impulses' places in (sweep, contact) order (collide()): per thread, for each sweep a
  // bit per contact, set for the contacts that thread's chunks and groups gave an impulse in
  // that sweep (a contact gets at most one a sweep); then, for all threads, the words ORed and
  // the impulses before each word.
  struct alignas(64) SweepBits {
    std::vector<std::uint64_t> words;  // [sweep * wordsPerSweep + contact / 64]
    int sweeps = 0;
    bool tooManySweeps = false;  // an impulse in sweep kRankedSweeps or later
  };
  std::vector<SweepBits> sweepBits;
  std::vector<std::uint64_t> rankWords;
  std::vector<int> rankBefore;
  std::vector<int> sortStart;  // past kRankedSweeps sweeps: a counting sort
  std::vector<AppliedImpulse> sortedImpulses;
  // Per thread, per body: its near pairs in pass 1 of a collide(), stopped at 2.
  std::vector<std::vector<std::uint8_t>> nearCounts;
  // collide() with threads: per chunk, the step whose pass 2 has finished it (release), so
  // thread 0 links its clustered contacts' islands while the other threads still test pairs.
  std::unique_ptr<std::atomic<std::uint32_t>[]> chunkDone;
  int chunkDoneCapacity = 0;
  std::uint32_t stepStamp = 0;
  int linkedChunks = 0;  // chunks [0, linkedChunks) are linked
  bool parentsReset = false;
  // Per body: the union-find's parents (core/island_links.h), then the impulse sweeps' stamps
  // (collide()).
  std::vector<int, HugePageAllocator<int>> changedAt;

  ThreadPool* poolFor(int threads, int spinMicroseconds) {
    if (threads <= 1) return nullptr;
    if (!pool || pool->threadCount() != threads)
      pool = std::make_unique<ThreadPool>(threads, std::chrono::microseconds(spinMicroseconds));
    return pool.get();
  }
};

TooManyContactsError::TooManyContactsError(std::int64_t contactsFound_, int bodies_, double bound_)
    : CrowdRefusedError([&] {
        char text[320];
        std::snprintf(text, sizeof text,
                      "%d bodies made more than %.0f contacts in one step (%lld found before "
                      "the pair tests stopped): bodies that do not pass through one another "
                      "make about 6 a body at most (are bodies placed inside one another?)",
                      bodies_, bound_, static_cast<long long>(contactsFound_));
        return std::string(text);
      }()),
      contactsFound(contactsFound_),
      bodies(bodies_),
      bound(bound_) {}

HierarchyCounters& HierarchyCounters::operator+=(const HierarchyCounters& o) {
  for (auto [mine, theirs] :
       {std::pair{&broadphase, &o.broadphase}, std::pair{&relativeDistance, &o.relativeDistance},
        std::pair{&orientation, &o.orientation}, std::pair{&element, &o.element}}) {
    mine->pairsIn += theirs->pairsIn;
    mine->pairsPassed += theirs->pairsPassed;
  }
  return *this;
}

CollisionService::CollisionService(CollisionSettings settings) : settings_(settings) {
  if (!(settings_.restitution >= 0.0 && settings_.restitution <= 1.0))
    throw std::invalid_argument("restitution must be in [0, 1]");
  if (settings_.maxSweeps < 1) throw std::invalid_argument("maxSweeps must be at least 1");
  if (settings_.workerSpinMicroseconds < 0)
    throw std::invalid_argument("workerSpinMicroseconds must be >= 0");
  if (!(settings_.pairListSkin >= 0.0 && std::isfinite(settings_.pairListSkin)))
    throw std::invalid_argument("pairListSkin must be finite and >= 0");
  if (!(settings_.contactsPerBodyRefused > 0.0) || !(settings_.contactsRefusedAtLeast > 0.0))
    throw std::invalid_argument("contactsPerBodyRefused and contactsRefusedAtLeast must be > 0");
  setThreads(settings_.threads);
}

CollisionService::~CollisionService() = default;
CollisionService::CollisionService(CollisionService&&) noexcept = default;
CollisionService& CollisionService::operator=(CollisionService&&) noexcept = default;

CollisionService::CollisionService(const CollisionService& o)
    : settings_(o.settings_),
      shapes_(o.shapes_),
      masses_(o.masses_),
      types_(o.types_),
      typeOf_(o.typeOf_),
      shapeIndex_(o.shapeIndex_),
      massIndex_(o.massIndex_),
      typeIndex_(o.typeIndex_),
      totals_(o.totals_) {}

CollisionService& CollisionService::operator=(const CollisionService& o) {
  if (this != &o) *this = CollisionService(o);
  return *this;
}

void CollisionService::setThreads(int threads) {
  if (threads < 0) throw std::invalid_argument("threads must be >= 0 (0: all cores)");
  settings_.threads = threads;
}

CollisionService::Scratch& CollisionService::scratch() const {
  if (!scratch_) scratch_ = std::make_unique<Scratch>();
  return *scratch_;
}

BodyId CollisionService::addBody(std::shared_ptr<const Shape> shape, const MassProperties& mass) {
  if (!shape) throw std::invalid_argument("addBody: null shape");
  const Shape* key = shape.get();
  auto [shapeIt, newShape] =
      shapeIndex_.try_emplace(key, static_cast<std::uint32_t>(shapes_.size()));
  if (newShape) shapes_.push_back(std::move(shape));
  // Bit-for-bit equality of its doubles (the struct has no padding): two bodies share an
  // entry only if nothing downstream could tell them apart.
  static_assert(sizeof(MassProperties) % sizeof(double) == 0, "MassProperties: doubles only");
  std::string bytes(sizeof(MassProperties), '\0');
  std::memcpy(bytes.data(), &mass, sizeof(MassProperties));
  auto [massIt, newMass] =
      massIndex_.try_emplace(std::move(bytes), static_cast<std::uint32_t>(masses_.size()));
  if (newMass) masses_.push_back(mass);
  const std::uint64_t typeKey =
      (static_cast<std::uint64_t>(shapeIt->second) << 32) | massIt->second;
  auto [typeIt, newType] =
      typeIndex_.try_emplace(typeKey, static_cast<std::uint32_t>(types_.size()));
  if (newType) types_.push_back({shapeIt->second, massIt->second});
  typeOf_.push_back(typeIt->second);
  return static_cast<BodyId>(typeOf_.size() - 1);
}

ServiceMemory CollisionService::memory() const {
  ServiceMemory m;
  m.bodyRecords = typeOf_.capacity() * sizeof(std::uint32_t);
  // Hash-map nodes counted as key + value + two pointers (next, cached hash) each.
  m.tables = shapes_.capacity() * sizeof(shapes_[0]) + masses_.capacity() * sizeof(MassProperties) +
             types_.capacity() * sizeof(BodyType) +
             shapeIndex_.size() * (sizeof(const Shape*) + 4 + 16) +
             massIndex_.size() * (sizeof(std::string) + sizeof(MassProperties) + 4 + 16) +
             typeIndex_.size() * (8 + 4 + 16) +
             (shapeIndex_.bucket_count() + massIndex_.bucket_count() + typeIndex_.bucket_count()) *
                 sizeof(void*);
  if (scratch_) {
    const Scratch& s = *scratch_;
    m.stepScratch =
        s.typeSpheres.capacity() * sizeof(Scratch::TypeSphere) +
        s.spheres.capacity() * sizeof(InertialSphere) +
        s.pairList.scratchBytes() + s.chunks.capacity() * sizeof(Scratch::Chunk) +
        s.changedAt.capacity() * sizeof(int) +
        static_cast<std::size_t>(s.chunkDoneCapacity) * sizeof(std::atomic<std::uint32_t>) +
        (s.contactsBefore.capacity() + s.sortStart.capacity()) * sizeof(int) +
        s.sortedImpulses.capacity() * sizeof(AppliedImpulse) +
        s.groups.capacity() * sizeof(Scratch::Group);
    for (const std::vector<std::uint8_t>& counts : s.nearCounts) m.stepScratch += counts.capacity();
    m.stepScratch += s.sweepBits.capacity() * sizeof(Scratch::SweepBits) +
                     s.rankWords.capacity() * sizeof(std::uint64_t) +
                     s.rankBefore.capacity() * sizeof(int);
    for (const Scratch::SweepBits& bits : s.sweepBits)
      m.stepScratch += bits.words.capacity() * sizeof(std::uint64_t);
    for (const Scratch::Group& g : s.groups)
      m.stepScratch += g.contacts.capacity() * sizeof(Scratch::ClusteredContact) +
                       g.evaluatedAt.capacity() * sizeof(int) +
                       g.levers.capacity() * sizeof(const ContactLever*) +
                       g.sphereLevers.capacity() * sizeof(const CentredSpheresLever*) +
                       (g.islandFirst.capacity() + g.islandNext.capacity() +
                        g.islandOrder.capacity()) * sizeof(int) +
                       g.impulses.capacity() * sizeof(AppliedImpulse);
    for (const Scratch::Chunk& c : s.chunks)
      m.stepScratch +=
          (c.allPairs.capacity() + c.near.capacity()) * sizeof(BodyPair) +
          c.contacts.capacity() * sizeof(Contact) +
          c.levers.capacity() * sizeof(ContactLever) +
          c.sphereLevers.capacity() * sizeof(CentredSpheresLever) +
          c.impulses.capacity() * sizeof(AppliedImpulse) +
          c.clustered.capacity() * sizeof(Scratch::ClusteredContact);
  }
  return m;
}

ThreadPool* CollisionService::stepPool() const {
  return bodyCount() >= settings_.minBodiesForThreads
             ? scratch().poolFor(resolvedThreadCount(settings_.threads),
                                 settings_.workerSpinMicroseconds)
             : nullptr;
}

// The blocks of the bounding-sphere pass, which parallelForBodies hands a host too: the same
// blocks on the same pool, so the pool gives each block to the same thread in both.
void CollisionService::forEachBodyBlock(ThreadPool* pool,
                                        const std::function<void(int, int)>& fn) const {
  const int n = bodyCount();
  // About kSphereBlock bodies each, and a whole number of blocks a thread: each thread's share
  // of the blocks is then its share of the bodies. (9 blocks of 8192 for 72,200 bodies gave one
  // of two threads 5 of them.)
  const int threads = pool ? pool->threadCount() : 1;
  const int blocks =
      ((n + kSphereBlock - 1) / kSphereBlock + threads - 1) / threads * threads;
  const auto block = [&](int k) {
    const int begin = static_cast<int>(static_cast<long long>(n) * k / blocks);
    const int end = static_cast<int>(static_cast<long long>(n) * (k + 1) / blocks);
    if (begin < end) fn(begin, end);
  };
  if (pool)
    pool->parallelFor(blocks, block);
  else
    for (int k = 0; k < blocks; ++k) block(k);
}

void CollisionService::parallelForBodies(const std::function<void(int, int)>& fn) const {
  forEachBodyBlock(stepPool(), fn);
}

std::int64_t CollisionService::pairListRebuilds() const {
  return scratch_ ? scratch_->pairList.rebuilds() : 0;
}

std::vector<Contact> CollisionService::findContacts(std::span<const BodyState> states,
                                                    HierarchyCounters* countersOut) const {
  std::vector<Contact> contacts;
  findContactsWith(states, countersOut, {}, contacts);
  return contacts;
}

void CollisionService::findContacts(std::span<const BodyState> states,
                                    std::vector<Contact>& contacts,
                                    HierarchyCounters* countersOut) const {
  try {
    findContactsWith(states, countersOut, {}, contacts);
  } catch (...) {
    contacts.clear();  // with threads, the last call's contacts until the join (see there)
    throw;
  }
}

void CollisionService::findContactsWith(std::span<const BodyState> states,
                                        HierarchyCounters* countersOut,
                                        std::span<BodyState> resolving,
                                        std::vector<Contact>& contacts, bool deferJoin) const {
  const int n = bodyCount();
  requireOneStatePerBody(states.size());
  const HierarchySwitches& on = settings_.switches;
  const bool withLevers = !resolving.empty();
  Scratch& s = scratch();
  ThreadPool* pool = stepPool();
  s.activePool = pool;

  // Stage 1's data for every body: the inertial bounding sphere [1]. The rest of a body's
  // placement (rotation, cylinder, chain axis) is formed only for pairs that pass it.
  s.typeSpheres.resize(types_.size());
  for (std::size_t t = 0; t < types_.size(); ++t) {
    const BoundingSphere& b = shapes_[types_[t].shape]->boundingSphere;
    s.typeSpheres[t] = {b.centerBody, b.radius, b.centerBody.isZero(0.0)};
  }
  s.spheres.resize(static_cast<std::size_t>(n));
  forEachBodyBlock(pool, [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const Scratch::TypeSphere& t = s.typeSpheres[typeOf_[i]];
      // position + b^T c_body, the inertial centre of the bounding sphere [1].
      s.spheres[i].center =
          t.atOrigin
              ? states[i].positionInertial
              : Vec3(states[i].positionInertial + rotationBodyToInertial(states[i]) * t.centerBody);
      s.spheres[i].radius = t.radius;
    }
  });

  // Candidates come in (a, b) order, chunk after chunk (the pair list's order, or the rows of
  // the all-pairs loop), so the contacts of the chunks joined in chunk order are in (bodyA,
  // bodyB) order: the same list whatever the chunking and the threads.
  int chunkCount = 0;
  if (on.broadphase) {
    if (s.skinBodies != n) {
      s.skin = settings_.pairListSkin * medianBoundingRadius();
      s.skinBodies = n;
    }
    const std::span<const InertialSphere> spheres(s.spheres);
    s.pairList.update(spheres, spheres, s.skin, pool);
    chunkCount = s.pairList.chunkCount();
  } else {
    chunkCount = (n + kAllPairsRows - 1) / kAllPairsRows;
  }
  if (static_cast<int>(s.chunks.size()) < chunkCount) s.chunks.resize(chunkCount);
  // collide(): how many near pairs each body is in, counted in pass 1 by each thread in an
  // array of its own, each count stopped at 2 (pass 2 asks only whether a body's total is 1).
  // One shared array took locked adds, whose lines the two cores passed back and forth: pass 1
  // at 72,200 spheres took 3.0 ns a body on two threads against 1.5 with plain adds. The sum
  // of the arrays is 1 exactly when one thread counted the body once and the others not at all,
  // whichever thread ran which chunk.
  const int countArrays = pool ? pool->threadCount() : 1;
  if (withLevers) {
    s.nearCounts.resize(static_cast<std::size_t>(countArrays));
    for (std::vector<std::uint8_t>& counts : s.nearCounts)
      counts.assign(static_cast<std::size_t>(n), 0);
  }
  const auto inOneNearPair = [&](int body) SCATTER_INLINE_LAMBDA {
    int total = 0;
    for (int t = 0; t < countArrays; ++t) total += s.nearCounts[t][body];
    return total == 1;
  };

  // Pass 1, branch-free over every candidate (core/near_pairs.h): the grid's box test and the
  // relative distance test [1]-[2] on the bounding spheres; the pairs past both are kept in
  // order. Only their
  // states are fetched, in pass 2 (fetching every listed pair's states cost a cache line fill
  // for three pairs out of four that go no further).
  const auto pass1 = [&](int k, int thread) {
    Scratch::Chunk& chunk = s.chunks[k];
    chunk.near.clear();
    HierarchyCounters& counters = chunk.counters;
    counters = {};
    // The pair list's pairs, filtered here by the grid's box test (boxesOverlap), or every pair
    // of the chunk's rows.
    std::span<const BodyPair> pairs;
    if (on.broadphase) {
      pairs = s.pairList.chunkPairs(k);
    } else {
      chunk.allPairs.clear();
      const int end = std::min(n, (k + 1) * kAllPairsRows);
      for (int i = k * kAllPairsRows; i < end; ++i)
        for (int j = i + 1; j < n; ++j) chunk.allPairs.emplace_back(i, j);
      pairs = chunk.allPairs;
    }
    const bool distanceTest = on.relativeDistanceTest;
    counters.broadphase.pairsPassed =
        keepNearPairs(pairs, s.spheres.data(), on.broadphase, distanceTest, chunk.near);
    if (distanceTest) {
      counters.relativeDistance.pairsIn = counters.broadphase.pairsPassed;
      counters.relativeDistance.pairsPassed = chunk.near.size();
    }
    if (withLevers) {
      std::uint8_t* counts = s.nearCounts[thread].data();
      for (const auto& [i, j] : chunk.near) {
        counts[i] = static_cast<std::uint8_t>(counts[i] + (counts[i] < 2));
        counts[j] = static_cast<std::uint8_t>(counts[j] + (counts[j] < 2));
      }
    }
  };
  if (pool)
    pool->parallelForWithThread(chunkCount, pass1);
  else
    for (int k = 0; k < chunkCount; ++k) pass1(k, 0);

  // Pass 2: the orientation and element tests [3]-[11] of the near pairs. In collide(), a
  // contact of two bodies that are in no other near pair is isolated: no other contact of the
  // step touches either body, so its evaluations in the resolution loop of [36] are the same
  // whenever they run, and they run here, while its states are in cache. (A contact that is
  // its bodies' only one but not their only near pair goes with the clustered ones, as an
  // island of its own: the same evaluations.) Its impulses are put in order in collide().
  const int maxSweeps = settings_.maxSweeps;
  const double restitution = settings_.restitution;
  // A scene of one body type (the common dispersion case) reads no per-body type: that read
  // is a cache miss per pair at 10^6 bodies.
  const bool oneType = types_.size() == 1;
  const auto typeOf = [&](int body) {
    return oneType ? BodyType(types_[0]) : types_[typeOf_[body]];
  };
  // A chunk that thread 0 (the one thread, without a pool) runs when it has run every chunk
  // before it, each of them direct, knows where its contacts go in the joined list: after
  // theirs. It writes them there, over the elements kept from the last step (direct), whatever
  // the other threads do. The pool makes that most of thread 0's chunks: it runs its block in
  // order from chunk 0, and another thread takes one of them only once thread 0 has begun every
  // chunk before it. Only the other chunks' contacts are copied in the join: on one thread that
  // copy took 0.24 ms at 72,200 spheres, on two its thread-0 half 25 us.
  s.directChunks = 0;
  s.directContacts = 0;
  const bool spheresOnly = centredSpheresOnly();
  const bool orientationInBatches = on.orientationTest && orientationTestInBatches();
  // The contacts so far, chunk by chunk, against the bound of TooManyContactsError: whether
  // it is passed is a function of the input (the total only grows), which chunks ran before
  // it was noticed is not, and only the error's count of those says so.
  const double contactBound = std::max(settings_.contactsRefusedAtLeast,
                                       settings_.contactsPerBodyRefused * n);
  std::atomic<std::int64_t> contactsSoFar{0};
  // Every contact is a near pair, so with no more near pairs than the bound the step cannot be
  // refused, and isolated contacts are resolved as pass 2 finds them. With more, the step may
  // be: they go with the clustered ones (an island each, the same evaluations), so that a
  // refused step has changed no state.
  std::size_t nearPairs = 0;
  for (int k = 0; k < chunkCount; ++k) nearPairs += s.chunks[k].near.size();
  const bool resolveIsolated = static_cast<double>(nearPairs) <= contactBound;
  // A near pair's bodies, as pass 2 reads them.
  struct PairBodies {
    int i, j;
    BodyType typeA, typeB;
    const Shape& shapeA;
    const Shape& shapeB;
    bool centredSpheres() const { return shapeA.isCentredSphere && shapeB.isCentredSphere; }
  };
  const auto pass2 = [&](int k, int thread) SCATTER_NOINLINE_LAMBDA {
    Scratch::Chunk& chunk = s.chunks[k];
    chunk.contacts.clear();
    chunk.direct = thread == 0 && k == s.directChunks;  // s.direct*: thread 0's alone
    std::vector<Contact>& found = chunk.direct ? contacts : chunk.contacts;
    const std::size_t chunkBegin = chunk.direct ? s.directContacts : 0;
    std::size_t next = chunkBegin;  // the place of the chunk's next contact in `found`
    chunk.levers.clear();
    chunk.sphereLevers.clear();
    chunk.impulses.clear();
    chunk.clustered.clear();
    chunk.sweeps = 0;
    chunk.limitReached = false;
    chunk.contactCount = 0;
    if (chunk.direct) ++s.directChunks;
    if (static_cast<double>(contactsSoFar.load(std::memory_order_relaxed)) > contactBound) return;
    HierarchyCounters& counters = chunk.counters;
    const std::span<const BodyPair> near = chunk.near;
    // bodyA runs in order, bodyB is anywhere in memory: the states of a pair a few ahead are
    // fetched while this one is tested (a cache miss each otherwise).
    const auto prefetchPair = [&](std::size_t c) SCATTER_INLINE_LAMBDA {
      if (c >= near.size()) return;
      const auto [pi, pj] = near[c];
      prefetchState<0>(states[pi]);
      prefetchState<0>(states[pj]);
      if (!oneType) __builtin_prefetch(&typeOf_[pj]);
      if (withLevers)
        for (int t = 0; t < countArrays; ++t) __builtin_prefetch(&s.nearCounts[t][pj]);
    };
    const auto bodiesOf = [&](BodyPair pair) SCATTER_INLINE_LAMBDA {
      const BodyType typeA = typeOf(pair.first), typeB = typeOf(pair.second);
      return PairBodies{pair.first, pair.second, typeA, typeB, *shapes_[typeA.shape],
                        *shapes_[typeB.shape]};
    };
    // A contact the element test found, with its placements (none for two centred spheres):
    // kept, and in collide() its lever formed and, if isolated, resolved on the spot.
    const auto keepContact = [&](int i, int j, BodyType typeA, BodyType typeB,
                                 const ElementContact& element, const Vec3& fromB,
                                 const Placement* a, const Placement* b) SCATTER_NOINLINE_LAMBDA {
      ++counters.element.pairsPassed;
      const Vec3 bToA = states[j].positionInertial - states[i].positionInertial;
      if (next < found.size())
        found[next] = Contact{i, j, element.point, element.normal, element.depth,
                              element.touchingPairs, fromB + bToA, fromB};
      else
        found.emplace_back(Contact{i, j, element.point, element.normal, element.depth,
                                   element.touchingPairs, fromB + bToA, fromB});
      const Contact& contact = found[next++];
      if (!withLevers) return;
      // b [24] of each body is its rotation's transpose.
      const ContactLever lever =
          a == nullptr
              ? centredSpheresLever(masses_[typeA.mass], contact.armA, masses_[typeB.mass],
                                    contact.armB)
              : contactLever(masses_[typeA.mass], a->rotation.transpose(), contact.armA,
                             masses_[typeB.mass], b->rotation.transpose(), contact.armB,
                             contact.normalInertial);
      const int index = static_cast<int>(next - chunkBegin) - 1;  // within the chunk
      if (!resolveIsolated || !inOneNearPair(i) || !inOneNearPair(j)) {
        chunk.clustered.push_back({index, {i, j}});
        if (spheresOnly)
          chunk.sphereLevers.push_back(withNormal(lever, contact.normalInertial));
        else
          chunk.levers.push_back(lever);
        return;
      }
      int sweep = 0;
      for (; sweep < maxSweeps; ++sweep) {
        const ContactImpulse r = resolveContactWithLever(resolving[i], resolving[j], lever,
                                                         contact.normalInertial, restitution);
        if (!r.applied) break;
        chunk.impulses.push_back({index, i, j, r.approachSpeed, r.impulse, sweep});
      }
      // Evaluated in sweeps 0..sweep (the last found it not approaching), or in all of them
      // with an impulse in the last: the bound is reached.
      chunk.sweeps = std::max(chunk.sweeps, sweep == maxSweeps ? maxSweeps : sweep + 1);
      chunk.limitReached |= sweep == maxSweeps;
    };
    // Two spheres centred on their c.g.s: the orientation test has nothing to add, and neither
    // the element test [8]-[11] (one sphere at x = 0 on any axis) nor the lever (q = 0,
    // centredSpheresLever) reads an attitude, so this runs on the positions alone, without
    // forming the placements.
    const auto centredSpheresPair = [&](const PairBodies& p) SCATTER_INLINE_LAMBDA {
      ++counters.element.pairsIn;
      const std::optional<ElementContact> element =
          singleSpheresContact({&p.shapeA.chain, states[p.i].positionInertial, Vec3::UnitX()},
                               {&p.shapeB.chain, states[p.j].positionInertial, Vec3::UnitX()});
      if (element)
        keepContact(p.i, p.j, p.typeA, p.typeB, *element, element->pointFromB, nullptr, nullptr);
    };
    // A pair past the orientation test (or with it off): the element test on its placements.
    const auto placedPair = [&](const PairBodies& p, Placement& a,
                                Placement& b) SCATTER_INLINE_LAMBDA {
      const auto [i, j, typeA, typeB, shapeA, shapeB] = p;
      completePlacement(a, shapeA, states[i]);
      completePlacement(b, shapeB, states[j]);
      ++counters.element.pairsIn;
      const std::optional<ElementContact> element =
          elementTest(shapeA, a, states[i], shapeB, b, states[j]);
      if (!element) return;
      // Arms [24] from B's placement: exact differences of nearby positions, never of the
      // far-from-origin point (see Contact::armA).
      keepContact(i, j, typeA, typeB, *element,
                  element->pointFromB + (b.elementOrigin - states[j].positionInertial), &a, &b);
    };
    const auto onePairAtATime = [&]() SCATTER_INLINE_LAMBDA {
      for (std::size_t c = 0; c < near.size(); ++c) {
        prefetchPair(c + kPrefetchAhead);
        const PairBodies p = bodiesOf(near[c]);
        if (p.centredSpheres()) {
          centredSpheresPair(p);
          continue;
        }
        Placement a = placeForPrefilters(p.shapeA, states[p.i]);
        Placement b = placeForPrefilters(p.shapeB, states[p.j]);
        if (on.orientationTest) {
          ++counters.orientation.pairsIn;
          if (!orientationTest(a.cylinder, b.cylinder)) continue;
          ++counters.orientation.pairsPassed;
        }
        placedPair(p, a, b);
      }
    };
    const auto inBlocks = [&]() SCATTER_NOINLINE_LAMBDA {
      // Block by block: every pair of the block placed, their orientation tests in one batch
      // (the one-pair test's verdicts, bit for bit), then the rest of each pair's stages in
      // the pairs' order, so the contacts and counters are those of the loop above.
      OrientationBlock<kOrientationBatchPairs> block;
      for (std::size_t blockBegin = 0; blockBegin < near.size();
           blockBegin += kOrientationBatchPairs) {
        const std::size_t blockEnd = std::min(near.size(), blockBegin + kOrientationBatchPairs);
        block.count = 0;
        for (std::size_t c = blockBegin; c < blockEnd; ++c) {
          prefetchPair(c + kPrefetchAhead);
          const PairBodies p = bodiesOf(near[c]);
          if (!p.centredSpheres()) block.add(p.shapeA, states[p.i], p.shapeB, states[p.j]);
        }
        block.test();
        counters.orientation.pairsIn += static_cast<std::uint64_t>(block.count);
        int m = 0;
        for (std::size_t c = blockBegin; c < blockEnd; ++c) {
          const PairBodies p = bodiesOf(near[c]);
          if (p.centredSpheres()) {
            centredSpheresPair(p);
            continue;
          }
          const int slot = m++;
          if (block.oriented[slot] == 0) continue;
          ++counters.orientation.pairsPassed;
          Placement a = block.placementA(slot), b = block.placementB(slot);
          placedPair(p, a, b);
        }
      }
    };
    if (orientationInBatches)
      inBlocks();
    else
      onePairAtATime();
    chunk.contactCount = static_cast<int>(next - chunkBegin);
    if (chunk.direct) s.directContacts = next;
    contactsSoFar.fetch_add(chunk.contactCount, std::memory_order_relaxed);
  };
  // collide() with threads: thread 0 links the islands (core/island_links.h) of the chunks
  // pass 2 has finished, in chunk order, after each chunk of its own; the pool's other threads
  // meanwhile take its remaining chunks. The links are a serial pass over every clustered
  // contact (one thread: a body's parent written by the other core would cost a line each);
  // made after pass 2 they took 75 of a step's 1,300 us at 72,200 spheres on two threads.
  const bool linkWhileTesting = withLevers && pool != nullptr;
  const auto linkFinishedChunks = [&] {
    int* parent = s.changedAt.data();
    if (!s.parentsReset) {
      std::fill(s.changedAt.begin(), s.changedAt.end(), -1);
      s.parentsReset = true;
    }
    for (; s.linkedChunks < chunkCount &&
           s.chunkDone[s.linkedChunks].load(std::memory_order_acquire) == s.stepStamp;
         ++s.linkedChunks)
      linkContactIslands(s.chunks[s.linkedChunks].clustered, parent);
  };
  if (linkWhileTesting) {
    s.changedAt.resize(static_cast<std::size_t>(n));
    if (s.chunkDoneCapacity < chunkCount) {
      s.chunkDone = std::make_unique<std::atomic<std::uint32_t>[]>(static_cast<std::size_t>(chunkCount));
      for (int k = 0; k < chunkCount; ++k) s.chunkDone[k].store(0, std::memory_order_relaxed);
      s.chunkDoneCapacity = chunkCount;
    }
    if (++s.stepStamp == 0) s.stepStamp = 1;  // 0: never finished
    s.linkedChunks = 0;
    s.parentsReset = false;
    pool->parallelForWithThread(chunkCount, [&](int k, int thread) {
      pass2(k, thread);
      s.chunkDone[k].store(s.stepStamp, std::memory_order_release);
      if (thread == 0) linkFinishedChunks();
    });
    linkFinishedChunks();  // every chunk is finished now
  } else if (pool) {
    pool->parallelForWithThread(chunkCount, pass2);
  } else {
    for (int k = 0; k < chunkCount; ++k) pass2(k, 0);
  }
  if (static_cast<double>(contactsSoFar.load()) > contactBound)
    throw TooManyContactsError(contactsSoFar.load(), n, contactBound);

  HierarchyCounters counters;  // integers: any order of summing gives the same
  std::size_t contactCount = 0;
  for (int k = 0; k < chunkCount; ++k) {
    counters += s.chunks[k].counters;
    contactCount += static_cast<std::size_t>(s.chunks[k].contactCount);
  }
  counters.broadphase.pairsIn = static_cast<std::uint64_t>(n) * (n > 0 ? n - 1 : 0) / 2;
  s.chunksUsed = chunkCount;
  if (countersOut) *countersOut = counters;
  if (!pool)
    contacts.resize(contactCount);  // every chunk was direct
  else if (!deferJoin)
    joinChunkContacts(s, contacts, contactCount, *pool);
}

// The contacts of each chunk that pass 2 did not write in place (direct) are copied by the
// thread that runs the chunk in pass 2 (the pool gives a chunk to the same thread in each
// pass), into the elements the vector kept from the last step. Copied by one thread, the other
// thread's chunks were read on the far core, and each line that core then wrote in the next
// step's pass 2 had to be taken back from this one: at 72,200 spheres its chunks took 46 us
// against 16 (docs/performance.md, session 12). Resizing from empty would have this thread
// write every element first, with the same effect.
void CollisionService::joinChunkContacts(const Scratch& s, std::vector<Contact>& contacts,
                                         std::size_t count, ThreadPool& pool,
                                         const std::function<void(int, int)>& alsoPerChunk,
                                         const std::function<void()>& alongside) {
  contacts.resize(count);
  std::vector<std::size_t> offsets(static_cast<std::size_t>(s.chunksUsed) + 1, 0);
  for (int k = 0; k < s.chunksUsed; ++k)
    offsets[k + 1] = offsets[k] + static_cast<std::size_t>(s.chunks[k].contactCount);
  // `alongside` is task 0, the first of thread 0's, whose chunks are mostly direct.
  const int extra = alongside ? 1 : 0;
  pool.parallelForWithThread(s.chunksUsed + extra, [&](int task, int thread) {
    if (task < extra) {
      alongside();
      return;
    }
    const int k = task - extra;
    if (alsoPerChunk) alsoPerChunk(k, thread);
    if (s.chunks[k].direct) return;
    const std::vector<Contact>& from = s.chunks[k].contacts;
    std::copy(from.begin(), from.end(), contacts.begin() + static_cast<std::ptrdiff_t>(offsets[k]));
  });
}

bool CollisionService::centredSpheresOnly() const {
  return std::all_of(types_.begin(), types_.end(),
                     [&](const BodyType& t) { return shapes_[t.shape]->isCentredSphere; });
}

bool CollisionService::orientationTestInBatches() const {
  switch (settings_.orientationTestForm) {
    case OrientationTestForm::kOnePair:
      return false;
    case OrientationTestForm::kBatch:
      return true;
    case OrientationTestForm::kAuto:
      break;
  }
  return std::any_of(types_.begin(), types_.end(), [&](const BodyType& t) {
    return shapes_[t.shape]->model == ElementModel::kMesh;
  });
}

void CollisionService::requireOneStatePerBody(std::size_t stateCount) const {
  if (stateCount != typeOf_.size())
    throw std::invalid_argument("findContacts: one state per registered body expected");
}

ContactLever CollisionService::contactLeverOf(const Contact& contact,
                                              std::span<const BodyState> states) const {
  const MassProperties& massA = massProperties(contact.bodyA);
  const MassProperties& massB = massProperties(contact.bodyB);
  if (shape(contact.bodyA).isCentredSphere && shape(contact.bodyB).isCentredSphere)
    return centredSpheresLever(massA, contact.armA, massB, contact.armB);
  // b = R^T of each body [24], as pass 2 takes it from the placements.
  return contactLever(massA, rotationBodyToInertial(states[contact.bodyA]).transpose(),
                      contact.armA, massB,
                      rotationBodyToInertial(states[contact.bodyB]).transpose(), contact.armB,
                      contact.normalInertial);
}

double CollisionService::medianBoundingRadius() const {
  // Over bodies, from the types' radii and how many bodies each has (exact: no rounding).
  std::vector<std::pair<double, int>> byRadius(types_.size());
  for (std::size_t t = 0; t < types_.size(); ++t)
    byRadius[t] = {shapes_[types_[t].shape]->boundingSphere.radius, 0};
  for (std::uint32_t t : typeOf_) ++byRadius[t].second;
  std::sort(byRadius.begin(), byRadius.end());
  long seen = 0;
  const long half = static_cast<long>(typeOf_.size()) / 2;
  for (const auto& [radius, count] : byRadius) {
    seen += count;
    if (seen > half) return std::isfinite(radius) ? radius : 0.0;
  }
  return 0.0;
}

CollisionReport CollisionService::collide(std::span<BodyState> states) {
  CollisionReport report;
  collide(states, report);
  return report;
}

void CollisionService::collide(std::span<BodyState> states, CollisionReport& report) {
  try {
    collideInto(states, report);
  } catch (...) {
    report.contacts.clear();  // they and the impulses hold the last step's until replaced
    report.impulses.clear();
    throw;
  }
}

void CollisionService::collideInto(std::span<BodyState> states, CollisionReport& report) {
  requireOneStatePerBody(states.size());  // before the report is touched
  // report.impulses keeps its length until the sort below writes all of it (growing it from
  // empty would first write every element once more).
  report.sweeps = 0;
  report.sweepLimitReached = false;
  findContactsWith(states, &report.counters, states, report.contacts, /*deferJoin=*/true);
  totals_ += report.counters;

  // The resolution loop of [36] is a sequence of sweeps over the contacts in (bodyA, bodyB)
  // order, repeated until none applies an impulse. The isolated contacts (see pass 2 of
  // findContactsWith) were resolved there, chunk by chunk on the pair-test threads; the other
  // contacts run by island, below. The impulses are then put in (sweep, contact) order, the
  // order of one loop over every contact: the results are those of that loop, bit for bit, for
  // any thread count.
  Scratch& s = scratch();
  const int n = bodyCount();
  const int chunkCount = s.chunksUsed;
  std::vector<int>& contactsBefore = s.contactsBefore;  // per chunk: its first contact's index
  contactsBefore.assign(static_cast<std::size_t>(chunkCount) + 1, 0);
  for (int k = 0; k < chunkCount; ++k)
    contactsBefore[k + 1] = contactsBefore[k] + s.chunks[k].contactCount;
  const auto joinedCount = static_cast<std::size_t>(contactsBefore[chunkCount]);
  if (joinedCount == 0) {
    report.contacts.clear();
    report.impulses.clear();
    return;
  }
  ThreadPool* pool = s.activePool;
  const int threads = pool ? pool->threadCount() : 1;
  const std::size_t wordsPerSweep = joinedCount / 64 + 1;
  if (static_cast<int>(s.sweepBits.size()) < threads)
    s.sweepBits.resize(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    s.sweepBits[t].words.clear();
    s.sweepBits[t].sweeps = 0;
    s.sweepBits[t].tooManySweeps = false;
  }
  // The impulses of a chunk or group on thread t: their bits set.
  const auto markImpulses = [&](int t, const std::vector<AppliedImpulse>& impulses) {
    Scratch::SweepBits& bits = s.sweepBits[t];
    for (const AppliedImpulse& a : impulses) {
      if (a.sweep >= kRankedSweeps) {
        bits.tooManySweeps = true;
        return;
      }
      if (a.sweep >= bits.sweeps) {
        bits.sweeps = a.sweep + 1;
        bits.words.resize(static_cast<std::size_t>(bits.sweeps) * wordsPerSweep, 0);
      }
      bits.words[static_cast<std::size_t>(a.sweep) * wordsPerSweep +
                 static_cast<std::size_t>(a.contactIndex >> 6)] |= std::uint64_t{1}
                                                                    << (a.contactIndex & 63);
    }
  };
  // A chunk's contact indices are its own until these add the contacts of the chunks before:
  // its impulses' on the thread that joins it, its clustered contacts' as they are dealt.
  const auto joinImpulses = [&](int k, int thread) {
    for (AppliedImpulse& a : s.chunks[k].impulses) a.contactIndex += contactsBefore[k];
    markImpulses(thread, s.chunks[k].impulses);
  };
  const int maxSweeps = settings_.maxSweeps;
  const double restitution = settings_.restitution;

  // The clustered contacts, grouped by island (the connected sets of the contact graph): the
  // islands share no body, so each one's sweeps are those of the whole loop restricted to it,
  // and different islands run on different threads. Islands are dealt to `groups` groups by
  // their smallest body id (a function of the contacts and the thread count; see groupOf).
  // The islands come from a union-find over the bodies, linked by index so that a root is its
  // set's smallest id (core/island_links.h); with threads, thread 0 links them during pass 2
  // (see findContactsWith), and deals them here. (Three passes on the pool took longer than
  // one serial pass, 0.4 against 0.3 ms for 11,000 contacts; dealing by the thread that sweeps
  // the islands, and linking as each chunk was joined, saved nothing at 72,200 spheres: each
  // moved as many lines between the cores as it saved.) On one thread with few clustered
  // contacts there is one group and no union-find: the whole group counts as one island.
  constexpr int kGroupsPerThread = 8;
  const int groups = pool ? kGroupsPerThread * threads : 1;
  // An island goes to one of the groups of the thread whose share of the ids holds its root
  // (the pool runs groups [8 t, 8 t + 8) on thread t first, as it runs the bodies' blocks and
  // the chunks of pass 2 in id order): where ids follow space, the island's states and levers
  // are then that thread's own. Dealt by root % groups, half the islands were swept on the
  // other core, whose reads and writes of states, levers and stamps each moved a line.
  // The owner is root * threads / n; for up to kMaxOwnerBounds threads it is found by
  // comparing with the first id of each thread's share, ceil(t n / threads), instead of a
  // 64-bit division for every clustered contact.
  static_assert((kGroupsPerThread & (kGroupsPerThread - 1)) == 0, "a power of two");
  constexpr int kMaxOwnerBounds = 8;
  int ownerFrom[kMaxOwnerBounds + 1] = {};
  const bool ownerByBounds = threads <= kMaxOwnerBounds;
  if (ownerByBounds)
    for (int t = 1; t < threads; ++t)
      ownerFrom[t] = static_cast<int>((static_cast<long long>(t) * n + threads - 1) / threads);
  const auto groupOf = [&](int root) {
    if (groups == 1) return 0;
    int owner = 0;
    if (ownerByBounds) {
      for (int t = 1; t < threads; ++t) owner += root >= ownerFrom[t];
    } else {
      owner = static_cast<int>(std::min<long long>(
          threads - 1, static_cast<long long>(root) * threads / std::max(n, 1)));
    }
    return owner * kGroupsPerThread + (root & (kGroupsPerThread - 1));
  };
  std::size_t clusteredCount = 0;
  for (int k = 0; k < chunkCount; ++k) clusteredCount += s.chunks[k].clustered.size();
  const bool byIsland = groups > 1 || clusteredCount > kIslandSweepsAbove;
  // One array per body serves two stages in turn: the union-find's parents (dealing is their
  // last use), then the sweeps' stamps (each group sets its bodies' to 0 first: a group holds
  // whole islands, so no two groups share a body). Neither reads an entry it has not written
  // (with threads pass 2 reset every parent, see findContactsWith).
  s.changedAt.resize(static_cast<std::size_t>(n));
  auto& parent = s.changedAt;
  auto& changedAt = s.changedAt;
  if (static_cast<int>(s.groups.size()) < groups) s.groups.resize(static_cast<std::size_t>(groups));
  for (int g = 0; g < groups; ++g) {
    Scratch::Group& group = s.groups[g];
    group.contacts.clear();
    group.levers.clear();
    group.sphereLevers.clear();
    group.islandFirst.clear();
    group.islandNext.clear();
  }
  // Each loop fetches the parents of the contact a few ahead (bodyB is anywhere in memory).
  const auto prefetchParents = [&](const std::vector<Scratch::ClusteredContact>& list,
                                   std::size_t q) {
    if (q + kPrefetchAhead >= list.size()) return;
    const auto [a, b] = list[q + kPrefetchAhead].bodies;
    __builtin_prefetch(&parent[a], 1);
    __builtin_prefetch(&parent[b], 1);
  };
  const bool spheresOnly = centredSpheresOnly();
  const auto dealIslands = [&] {
    // With threads pass 2 has linked them.
    if (byIsland && !pool) {
      for (int k = 0; k < chunkCount; ++k) {
        const auto& list = s.chunks[k].clustered;
        for (std::size_t q = 0; q < list.size(); ++q) {
          prefetchParents(list, q);
          const auto [a, b] = list[q].bodies;
          parent[a] = parent[b] = -1;
        }
      }
      for (int k = 0; k < chunkCount; ++k) linkContactIslands(s.chunks[k].clustered, parent.data());
    }
    // While dealing, a root holds -2 - (the position of its island's last contact so far in
    // its group).
    for (int k = 0; k < chunkCount; ++k)
      for (std::size_t q = 0; q < s.chunks[k].clustered.size(); ++q) {
        if (byIsland) prefetchParents(s.chunks[k].clustered, q);
        if (q + 4 * kPrefetchAhead < s.chunks[k].clustered.size())
          __builtin_prefetch(s.chunks[k].clustered.data() + q + 4 * kPrefetchAhead);
        const Scratch::ClusteredContact& contact = s.chunks[k].clustered[q];
        const int root = byIsland ? islandRoot(parent.data(), contact.bodies.first) : 0;
        Scratch::Group& group = s.groups[groupOf(root)];
        const int position = static_cast<int>(group.contacts.size());
        const int last = !byIsland ? position - 1 : -parent[root] - 2;
        if (last >= 0)
          group.islandNext[last] = position;
        else
          group.islandFirst.push_back(position);
        if (byIsland) parent[root] = -position - 2;
        group.islandNext.push_back(-1);
        group.contacts.push_back({contact.index + contactsBefore[k], contact.bodies});
        if (spheresOnly)
          group.sphereLevers.push_back(&s.chunks[k].sphereLevers[q]);
        else
          group.levers.push_back(&s.chunks[k].levers[q]);
      }
  };
  // With threads the chunks that were not direct still hold their contacts: joined, each on
  // its own thread (see joinChunkContacts), while thread 0, whose chunks were mostly direct,
  // deals the islands. (Thread 0 dealing and then joining its chunks took 155-160 us against 48
  // + 95 in sequence at 72,200 spheres.)
  if (pool) {
    joinChunkContacts(
        s, report.contacts, joinedCount, *pool,
        [&](int k, int thread) {
          s.chunks[k].joinedOn = thread;
          joinImpulses(k, thread);
        },
        dealIslands);
  } else {
    for (int k = 0; k < chunkCount; ++k) joinImpulses(k, 0);
    dealIslands();
  }
  // A contact whose two bodies got no impulse since it was last found not approaching would
  // find the same S (the same bits: nothing it reads has changed), so a sweep after the first
  // skips it; only contacts next to an impulse are looked at again. Stamps, per group:
  // changedAt[body] = the group's clock at the body's last impulse, evaluatedAt[q] = the clock
  // when the group's contact q was last evaluated. An island whose sweep applied no impulse
  // would skip every contact in each later sweep, so the group runs its islands one after the
  // other, each to the end of its sweeps while its states are in cache: the same evaluations,
  // in the same order within each island, as the sweeps over all the contacts.
  // `levers`: the group's ContactLevers (the normal read from the contact) or its
  // CentredSpheresLevers (the normal inside).
  const auto sweepIslands = [&](Scratch::Group& group, const auto& levers) {
    constexpr bool kNormalInLever =
        std::is_same_v<std::remove_cvref_t<decltype(*levers[0])>, CentredSpheresLever>;
    const auto evaluate = [&](BodyState& a, BodyState& b, int q, int index) {
      if constexpr (kNormalInLever)
        return resolveContactWithLever(a, b, *levers[q], restitution);
      else
        return resolveContactWithLever(a, b, *levers[q], report.contacts[index].normalInertial,
                                       restitution);
    };
    group.impulses.clear();
    group.sweeps = 0;
    group.limitReached = false;
    group.evaluatedAt.assign(group.contacts.size(), 0);
    for (const Scratch::ClusteredContact& c : group.contacts)
      changedAt[c.bodies.first] = changedAt[c.bodies.second] = 0;
    std::vector<int>& order = group.islandOrder;
    order.clear();
    for (int first : group.islandFirst)
      for (int q = first; q >= 0; q = group.islandNext[q]) order.push_back(q);
    int clock = 1;
    constexpr int kClockLimit = 0x7fffff00;  // past it (10^9 impulses), every contact every sweep
    const std::size_t count = order.size();
    for (std::size_t begin = 0; begin < count;) {
      std::size_t end = begin + 1;
      while (end < count && group.islandNext[order[end - 1]] >= 0) ++end;
      for (int sweep = 0; sweep < maxSweeps; ++sweep) {
        bool anyApplied = false;
        for (std::size_t o = begin; o < end; ++o) {
          const int q = order[o];
          const auto [index, bodies] = group.contacts[q];
          const auto [a, b] = bodies;
          if (sweep == 0 && o + kPrefetchAhead < count) {
            // Everything sweep 0 reads of the contact a few ahead: at 10^6 bodies none of it
            // is in cache. A ContactLever spans three or four lines; its last ones and the
            // stamps, fetched on demand, cost 3 of the sweeps' 21 ms at 10^6 spheres.
            const int ahead = order[o + kPrefetchAhead];
            const Scratch::ClusteredContact& next = group.contacts[ahead];
            prefetchState<1>(states[next.bodies.first]);
            prefetchState<1>(states[next.bodies.second]);
            __builtin_prefetch(&changedAt[next.bodies.first], 1);
            __builtin_prefetch(&changedAt[next.bodies.second], 1);
            if constexpr (!kNormalInLever)
              __builtin_prefetch(&report.contacts[next.index].normalInertial);
            prefetchLines(levers[ahead]);
          }
          if (sweep > 0 && clock < kClockLimit && changedAt[a] <= group.evaluatedAt[q] &&
              changedAt[b] <= group.evaluatedAt[q])
            continue;
          group.evaluatedAt[q] = clock;
          const ContactImpulse r = evaluate(states[a], states[b], q, index);
          if (!r.applied) continue;
          anyApplied = true;
          if (clock < kClockLimit) ++clock;
          changedAt[a] = changedAt[b] = clock;
          group.impulses.push_back({index, a, b, r.approachSpeed, r.impulse, sweep});
        }
        group.sweeps = std::max(group.sweeps, sweep + 1);
        if (!anyApplied) break;
        group.limitReached |= sweep + 1 == maxSweeps;
      }
      begin = end;
    }
  };
  const auto sweepGroup = [&](int g, int thread) {
    Scratch::Group& group = s.groups[g];
    if (spheresOnly)
      sweepIslands(group, group.sphereLevers);
    else
      sweepIslands(group, group.levers);
    group.sweptOn = thread;
    markImpulses(thread, group.impulses);
  };
  if (pool)
    pool->parallelForWithThread(groups, sweepGroup);
  else
    sweepGroup(0, 0);

  int sweeps = 1;  // sweep 0 always runs
  bool limitReached = false;
  for (int k = 0; k < chunkCount; ++k) {
    sweeps = std::max(sweeps, s.chunks[k].sweeps);
    limitReached |= s.chunks[k].limitReached;
  }
  for (int g = 0; g < groups; ++g) {
    sweeps = std::max(sweeps, s.groups[g].sweeps);
    limitReached |= s.groups[g].limitReached;
  }
  report.sweeps = sweeps;

  // (sweep, contact) order, the order of one loop over every contact. A contact gets at most
  // one impulse a sweep, so the place of the impulse of contact c in sweep w is the number of
  // impulses in sweeps before w and of contacts before c in sweep w: the rank of bit (w, c)
  // among all threads' bits. Each thread then places the impulses of the chunks it joined and
  // the groups it swept (one thread sorting them all by counting read half of them from the
  // other core: 83 us of a 1.25 ms step at 72,200 spheres on two threads).
  std::size_t impulseCount = 0;
  for (int k = 0; k < chunkCount; ++k) impulseCount += s.chunks[k].impulses.size();
  for (int g = 0; g < groups; ++g) impulseCount += s.groups[g].impulses.size();
  report.impulses.resize(impulseCount);
  bool ranked = true;
  for (int t = 0; t < threads; ++t) ranked &= !s.sweepBits[t].tooManySweeps;
  if (ranked) {
    const std::size_t words = static_cast<std::size_t>(sweeps) * wordsPerSweep;
    s.rankWords.resize(words);
    s.rankBefore.resize(words);
    int placed = 0;
    for (std::size_t i = 0; i < words; ++i) {
      std::uint64_t word = 0;
      for (int t = 0; t < threads; ++t)
        if (i < s.sweepBits[t].words.size()) word |= s.sweepBits[t].words[i];
      s.rankWords[i] = word;
      s.rankBefore[i] = placed;
      placed += std::popcount(word);
    }
    if (static_cast<std::size_t>(placed) != impulseCount)
      throw std::logic_error("collide: two impulses of one contact in one sweep");
    const auto place = [&](const std::vector<AppliedImpulse>& impulses) {
      for (const AppliedImpulse& a : impulses) {
        const std::size_t i = static_cast<std::size_t>(a.sweep) * wordsPerSweep +
                              static_cast<std::size_t>(a.contactIndex >> 6);
        const std::uint64_t below = (std::uint64_t{1} << (a.contactIndex & 63)) - 1;
        report.impulses[static_cast<std::size_t>(s.rankBefore[i]) +
                        static_cast<std::size_t>(std::popcount(s.rankWords[i] & below))] = a;
      }
    };
    const auto placeOwn = [&](int t) {
      for (int k = 0; k < chunkCount; ++k)
        if (!pool || s.chunks[k].joinedOn == t) place(s.chunks[k].impulses);
      for (int g = 0; g < groups; ++g)
        if (!pool || s.groups[g].sweptOn == t) place(s.groups[g].impulses);
    };
    if (pool)
      pool->parallelFor(threads, placeOwn);
    else
      placeOwn(0);
  } else {
    // A counting sort by contact, then a stable one by sweep. (A contact's impulses all come
    // from one chunk or one group, in sweep order.)
    const int contactCount = static_cast<int>(report.contacts.size());
    std::vector<int>& start = s.sortStart;
    start.assign(static_cast<std::size_t>(contactCount) + 1, 0);
    const auto eachSource = [&](auto&& fn) {
      for (int k = 0; k < chunkCount; ++k) fn(s.chunks[k].impulses);
      for (int g = 0; g < groups; ++g) fn(s.groups[g].impulses);
    };
    eachSource([&](const std::vector<AppliedImpulse>& from) {
      for (const AppliedImpulse& a : from) ++start[a.contactIndex + 1];
    });
    for (int k = 0; k < contactCount; ++k) start[k + 1] += start[k];
    std::vector<AppliedImpulse>& byContact = s.sortedImpulses;
    byContact.resize(impulseCount);
    eachSource([&](const std::vector<AppliedImpulse>& from) {
      for (const AppliedImpulse& a : from) byContact[start[a.contactIndex]++] = a;
    });
    start.assign(static_cast<std::size_t>(sweeps) + 1, 0);
    for (const AppliedImpulse& a : byContact) ++start[a.sweep + 1];
    for (int w = 0; w < sweeps; ++w) start[w + 1] += start[w];
    for (const AppliedImpulse& a : byContact) report.impulses[start[a.sweep]++] = a;
  }
  if (!limitReached) return;

  // The bound was reached: say whether something still approaches. The levers are formed
  // again as pass 2 formed them (the attitudes have not changed): the same bits.
  for (const Contact& c : report.contacts) {
    BodyState a = states[c.bodyA], b = states[c.bodyB];
    const ContactLever lever = contactLeverOf(c, states);
    if (resolveContactWithLever(a, b, lever, c.normalInertial, restitution).applied) {
      report.sweepLimitReached = true;
      break;
    }
  }
}

}  // namespace scatter
