#include "core/collision_service.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "core/broadphase.h"
#include "core/element_test.h"
#include "core/impulse.h"
#include "core/placement.h"
#include "core/thread_pool.h"
#include "geometry/orientation_test.h"
#include "geometry/relative_distance_test.h"

namespace scatter {
namespace {

// Bodies per task when computing the bounding spheres, and rows of the all-pairs loop per task
// when the broadphase is switched off.
constexpr int kSphereBlock = 8192;

constexpr int kAllPairsRows = 64;
constexpr std::size_t kPrefetchAhead = 8;  // candidate pairs

}  // namespace

// A step's buffers, kept between steps so a step of 10^6 bodies allocates nothing once warm,
// and the pool of threads. Everything a chunk writes is its own (Chunk k), so the contacts,
// counters and their merge in chunk order do not depend on which thread ran what.
struct CollisionService::Scratch {
  std::unique_ptr<ThreadPool> pool;
  ThreadPool* activePool = nullptr;  // the pool of the last findContacts, or none
  struct TypeSphere {  // each BodyType's bounding sphere, as the per-body loop needs it
    Vec3 centerBody;
    double radius;
    bool atOrigin;  // centred on the c.g.: the inertial centre is the position, no rotation
  };
  std::vector<TypeSphere> typeSpheres;
  std::vector<Vec3> centers;  // per body: inertial bounding-sphere centre
  std::vector<double> radii;
  GridBroadphase grid;
  struct Chunk {
    std::vector<BodyPair> candidates;
    std::vector<Contact> contacts;
    HierarchyCounters counters;
  };
  std::vector<Chunk> chunks;
  struct ContactFrames {
    Mat3 a, b;  // b of model.md for the contact's two bodies
  };
  std::vector<ContactFrames> frames;  // per contact, during the impulse sweeps
  std::vector<int> contactStart;  // counting sort of the contacts by bodyA; then impulse stamps
  std::vector<int> evaluatedAt;   // per contact, during the impulse sweeps

  ThreadPool* poolFor(int threads) {
    if (threads <= 1) return nullptr;
    if (!pool || pool->threadCount() != threads) pool = std::make_unique<ThreadPool>(threads);
    return pool.get();
  }
};

HierarchyCounters& HierarchyCounters::operator+=(const HierarchyCounters& o) {
  for (auto [mine, theirs] : {std::pair{&broadphase, &o.broadphase},
                              std::pair{&relativeDistance, &o.relativeDistance},
                              std::pair{&orientation, &o.orientation},
                              std::pair{&element, &o.element}}) {
    mine->pairsIn += theirs->pairsIn;
    mine->pairsPassed += theirs->pairsPassed;
  }
  return *this;
}

CollisionService::CollisionService(CollisionSettings settings) : settings_(settings) {
  if (!(settings_.restitution >= 0.0 && settings_.restitution <= 1.0))
    throw std::invalid_argument("restitution must be in [0, 1]");
  if (settings_.maxSweeps < 1) throw std::invalid_argument("maxSweeps must be at least 1");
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
  auto [shapeIt, newShape] = shapeIndex_.try_emplace(key, static_cast<std::uint32_t>(shapes_.size()));
  if (newShape) shapes_.push_back(std::move(shape));
  // Bit-for-bit equality of its doubles (the struct has no padding): two bodies share an
  // entry only if nothing downstream could tell them apart.
  static_assert(sizeof(MassProperties) % sizeof(double) == 0, "MassProperties: doubles only");
  std::string bytes(sizeof(MassProperties), '\0');
  std::memcpy(bytes.data(), &mass, sizeof(MassProperties));
  auto [massIt, newMass] = massIndex_.try_emplace(std::move(bytes), static_cast<std::uint32_t>(masses_.size()));
  if (newMass) masses_.push_back(mass);
  const std::uint64_t typeKey = (static_cast<std::uint64_t>(shapeIt->second) << 32) | massIt->second;
  auto [typeIt, newType] = typeIndex_.try_emplace(typeKey, static_cast<std::uint32_t>(types_.size()));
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
    m.stepScratch = s.typeSpheres.capacity() * sizeof(Scratch::TypeSphere) +
                    s.centers.capacity() * sizeof(Vec3) + s.radii.capacity() * sizeof(double) +
                    s.grid.scratchBytes() + s.chunks.capacity() * sizeof(Scratch::Chunk) +
                    s.contactStart.capacity() * sizeof(int) +
                    s.evaluatedAt.capacity() * sizeof(int) +
                    s.frames.capacity() * sizeof(Scratch::ContactFrames);
    for (const Scratch::Chunk& c : s.chunks)
      m.stepScratch += c.candidates.capacity() * sizeof(BodyPair) +
                       c.contacts.capacity() * sizeof(Contact);
  }
  return m;
}

std::vector<Contact> CollisionService::findContacts(std::span<const BodyState> states,
                                                    HierarchyCounters* countersOut) const {
  const int n = bodyCount();
  if (static_cast<int>(states.size()) != n)
    throw std::invalid_argument("findContacts: one state per registered body expected");
  const HierarchySwitches& on = settings_.switches;
  Scratch& s = scratch();
  ThreadPool* pool =
      n >= settings_.minBodiesForThreads ? s.poolFor(resolvedThreadCount(settings_.threads)) : nullptr;
  s.activePool = pool;
  const auto parallel = [&](int count, const std::function<void(int)>& task) {
    if (pool)
      pool->parallelFor(count, task);
    else
      for (int k = 0; k < count; ++k) task(k);
  };

  // Stage 1's data for every body: the inertial bounding sphere [1]. The rest of a body's
  // placement (rotation, cylinder, chain axis) is formed only for pairs that pass it.
  s.typeSpheres.resize(types_.size());
  for (std::size_t t = 0; t < types_.size(); ++t) {
    const BoundingSphere& b = shapes_[types_[t].shape]->boundingSphere;
    s.typeSpheres[t] = {b.centerBody, b.radius, b.centerBody.isZero(0.0)};
  }
  s.centers.resize(static_cast<std::size_t>(n));
  s.radii.resize(static_cast<std::size_t>(n));
  parallel((n + kSphereBlock - 1) / kSphereBlock, [&](int k) {
    const int end = std::min(n, (k + 1) * kSphereBlock);
    for (int i = k * kSphereBlock; i < end; ++i) {
      const Scratch::TypeSphere& t = s.typeSpheres[typeOf_[i]];
      // position + b^T c_body, the inertial centre of the bounding sphere [1].
      s.centers[i] = t.atOrigin ? states[i].positionInertial
                                : Vec3(states[i].positionInertial +
                                       rotationBodyToInertial(states[i]) * t.centerBody);
      s.radii[i] = t.radius;
    }
  });

  int chunkCount = 0;
  if (on.broadphase) {
    s.grid.build(s.centers, s.radii, pool);
    chunkCount = s.grid.chunkCount();
  } else {
    chunkCount = (n + kAllPairsRows - 1) / kAllPairsRows;
  }
  if (static_cast<int>(s.chunks.size()) < chunkCount) s.chunks.resize(chunkCount);

  parallel(chunkCount, [&](int k) {
    Scratch::Chunk& chunk = s.chunks[k];
    chunk.candidates.clear();
    chunk.contacts.clear();
    HierarchyCounters& counters = chunk.counters;
    counters = {};
    if (on.broadphase) {
      s.grid.chunkCandidates(k, chunk.candidates);
    } else {
      const int end = std::min(n, (k + 1) * kAllPairsRows);
      for (int i = k * kAllPairsRows; i < end; ++i)
        for (int j = i + 1; j < n; ++j) chunk.candidates.emplace_back(i, j);
    }
    counters.broadphase.pairsPassed = chunk.candidates.size();
    const std::size_t candidateCount = chunk.candidates.size();
    for (std::size_t c = 0; c < candidateCount; ++c) {
      // The pairs come in cell order, so their ids (and the host's states) are all over
      // memory: the centres and states of a pair a few ahead are fetched while this one is
      // tested (a cache miss each otherwise, most of the stage's time at 72,200 bodies).
      if (c + kPrefetchAhead < candidateCount) {
        const auto [pi, pj] = chunk.candidates[c + kPrefetchAhead];
        __builtin_prefetch(&s.centers[pi]);
        __builtin_prefetch(&s.centers[pj]);
        __builtin_prefetch(&states[pi]);
        __builtin_prefetch(reinterpret_cast<const char*>(&states[pi]) + 64);
        __builtin_prefetch(&states[pj]);
        __builtin_prefetch(reinterpret_cast<const char*>(&states[pj]) + 64);
      }
      const auto [i, j] = chunk.candidates[c];
      if (on.relativeDistanceTest) {
        ++counters.relativeDistance.pairsIn;
        if (!relativeDistanceTest(s.centers[i], s.radii[i], s.centers[j], s.radii[j])) continue;
        ++counters.relativeDistance.pairsPassed;
      }
      const Shape& shapeA = *shapes_[types_[typeOf_[i]].shape];
      const Shape& shapeB = *shapes_[types_[typeOf_[j]].shape];
      std::optional<ElementContact> element;
      Vec3 fromB;
      if (shapeA.isCentredSphere && shapeB.isCentredSphere) {
        // Two spheres centred on their c.g.s: the orientation test has nothing to add, and the
        // element test [8]-[11] reads neither attitude (one sphere at x = 0 on any axis), so
        // the chain test runs on the positions alone, without forming the placements.
        ++counters.element.pairsIn;
        element = chainContact({&shapeA.chain, states[i].positionInertial, Vec3::UnitX()},
                               {&shapeB.chain, states[j].positionInertial, Vec3::UnitX()});
        if (!element) continue;
        fromB = element->pointFromB;
      } else {
        Placement a = placeForPrefilters(shapeA, states[i]);
        Placement b = placeForPrefilters(shapeB, states[j]);
        if (on.orientationTest) {
          ++counters.orientation.pairsIn;
          if (!orientationTest(a.cylinder, b.cylinder)) continue;
          ++counters.orientation.pairsPassed;
        }
        completePlacement(a, shapeA, states[i]);
        completePlacement(b, shapeB, states[j]);
        ++counters.element.pairsIn;
        element = elementTest(shapeA, a, states[i], shapeB, b, states[j]);
        if (!element) continue;
        // Arms [24] from B's placement: exact differences of nearby positions, never of the
        // far-from-origin point (see Contact::armA).
        fromB = element->pointFromB + (b.elementOrigin - states[j].positionInertial);
      }
      ++counters.element.pairsPassed;
      const Vec3 bToA = states[j].positionInertial - states[i].positionInertial;
      chunk.contacts.push_back({i, j, element->point, element->normal, element->depth,
                                element->touchingPairs, fromB + bToA, fromB});
    }
  });

  // Merge: counters summed (integers: any order gives the same), contacts put in (bodyA,
  // bodyB) order by a counting sort on bodyA and an insertion sort of each (short) bucket by
  // bodyB. Every pair is found once, so that order is total and the list is the same whatever
  // the chunking and the threads.
  HierarchyCounters counters;
  std::size_t contactCount = 0;
  for (int k = 0; k < chunkCount; ++k) {
    counters += s.chunks[k].counters;
    contactCount += s.chunks[k].contacts.size();
  }
  counters.broadphase.pairsIn = static_cast<std::uint64_t>(n) * (n > 0 ? n - 1 : 0) / 2;
  std::vector<Contact> contacts(contactCount);
  if (contactCount > 0) {
    s.contactStart.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int k = 0; k < chunkCount; ++k)
      for (const Contact& c : s.chunks[k].contacts) ++s.contactStart[c.bodyA + 1];
    for (int a = 0; a < n; ++a) s.contactStart[a + 1] += s.contactStart[a];
    for (int k = 0; k < chunkCount; ++k) {
      const std::vector<Contact>& from = s.chunks[k].contacts;
      for (std::size_t q = 0; q < from.size(); ++q) {
        if (q + kPrefetchAhead < from.size())
          __builtin_prefetch(&contacts[s.contactStart[from[q + kPrefetchAhead].bodyA]], 1);
        contacts[s.contactStart[from[q].bodyA]++] = from[q];
      }
    }
    // contactStart[a] is now the end of a's bucket.
    int begin = 0;
    for (int a = 0; a < n; ++a) {
      const int end = s.contactStart[a];
      for (int p = begin + 1; p < end; ++p)
        for (int q = p; q > begin && contacts[q - 1].bodyB > contacts[q].bodyB; --q)
          std::swap(contacts[q - 1], contacts[q]);
      begin = end;
    }
  }
  if (countersOut) *countersOut = counters;
  return contacts;
}

CollisionReport CollisionService::collide(std::span<BodyState> states) {
  CollisionReport report;
  report.contacts = findContacts(states, &report.counters);
  totals_ += report.counters;
  if (report.contacts.empty()) return report;

  // Attitudes do not change during the impulses: b of both bodies once per contact, in the
  // scratch (sized by the contacts, kept between steps: a fresh 20 MB each step cost more in
  // page faults on the VM than the frames themselves).
  const int contactCount = static_cast<int>(report.contacts.size());
  std::vector<Scratch::ContactFrames>& dcm = scratch().frames;
  dcm.resize(report.contacts.size());
  const auto frames = [&](int block) {
    const int end = std::min(contactCount, (block + 1) * kSphereBlock);
    for (int k = block * kSphereBlock; k < end; ++k) {
      if (k + static_cast<int>(kPrefetchAhead) < end) {  // see the pair loop of findContacts
        const Contact& ahead = report.contacts[k + kPrefetchAhead];
        __builtin_prefetch(&states[ahead.bodyA]);
        __builtin_prefetch(&states[ahead.bodyB]);
      }
      dcm[k].a = rotationBodyToInertial(states[report.contacts[k].bodyA]).transpose();
      dcm[k].b = rotationBodyToInertial(states[report.contacts[k].bodyB]).transpose();
    }
  };
  const int frameBlocks = (contactCount + kSphereBlock - 1) / kSphereBlock;
  if (ThreadPool* pool = scratch().activePool)
    pool->parallelFor(frameBlocks, frames);
  else
    for (int block = 0; block < frameBlocks; ++block) frames(block);
  // A contact whose two bodies got no impulse since it was last found not approaching would
  // find the same S (the same bits: nothing it reads has changed), so a sweep after the first
  // skips it; only contacts next to an impulse are looked at again. The results are those of
  // evaluating every contact in every sweep. Stamps: changedAt[body] = the clock at the body's
  // last impulse (the contact sort's buffer, free now, zeroed), evaluatedAt[k] = the clock
  // when contact k was last evaluated.
  Scratch& s = scratch();
  const int n = bodyCount();
  std::vector<int>& changedAt = s.contactStart;
  changedAt.assign(static_cast<std::size_t>(n), 0);
  s.evaluatedAt.assign(report.contacts.size(), 0);
  int clock = 1;
  constexpr int kClockLimit = 0x7fffff00;  // past it (10^9 impulses), every contact every sweep
  for (int sweep = 0; sweep < settings_.maxSweeps; ++sweep) {
    bool anyApplied = false;
    for (std::size_t k = 0; k < report.contacts.size(); ++k) {
      const Contact& c = report.contacts[k];
      if (sweep == 0 && k + kPrefetchAhead < report.contacts.size()) {
        const Contact& ahead = report.contacts[k + kPrefetchAhead];
        for (const BodyState* st : {&states[ahead.bodyA], &states[ahead.bodyB]}) {
          __builtin_prefetch(st, 1);
          __builtin_prefetch(reinterpret_cast<const char*>(st) + 64, 1);
        }
      }
      if (sweep > 0 && clock < kClockLimit && changedAt[c.bodyA] <= s.evaluatedAt[k] &&
          changedAt[c.bodyB] <= s.evaluatedAt[k])
        continue;
      s.evaluatedAt[k] = clock;
      const ContactImpulse r = resolveContactAtArms(
          states[c.bodyA], massProperties(c.bodyA), dcm[k].a, states[c.bodyB],
          massProperties(c.bodyB), dcm[k].b, c.armA, c.armB, c.normalInertial,
          settings_.restitution);
      if (!r.applied) continue;
      anyApplied = true;
      if (clock < kClockLimit) ++clock;
      changedAt[c.bodyA] = changedAt[c.bodyB] = clock;
      report.impulses.push_back(
          {static_cast<int>(k), c.bodyA, c.bodyB, r.approachSpeed, r.impulse, sweep});
    }
    report.sweeps = sweep + 1;
    if (!anyApplied) return report;
  }
  // The bound was reached: say whether something still approaches.
  for (std::size_t k = 0; k < report.contacts.size(); ++k) {
    const Contact& c = report.contacts[k];
    BodyState a = states[c.bodyA], b = states[c.bodyB];
    if (resolveContactAtArms(a, massProperties(c.bodyA), dcm[k].a, b, massProperties(c.bodyB),
                             dcm[k].b, c.armA, c.armB, c.normalInertial, settings_.restitution)
            .applied) {
      report.sweepLimitReached = true;
      break;
    }
  }
  return report;
}

}  // namespace scatter
