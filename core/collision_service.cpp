#include "core/collision_service.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "core/broadphase.h"
#include "core/element_test.h"
#include "core/impulse.h"
#include "core/pair_list.h"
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
  PairList pairList;
  int skinBodies = -1;  // the body count `skin` was found for
  double skin = 0.0;    // metres
  struct Chunk {
    std::vector<BodyPair> candidates;
    std::vector<Contact> contacts;
    std::vector<ContactLever> levers;  // per contact, when collide() asks for them
    HierarchyCounters counters;
    // collide(): the isolated contacts' impulses, and the indices of the other contacts.
    std::vector<AppliedImpulse> impulses;
    std::vector<int> clustered;
    int sweeps = 0;
    bool limitReached = false;
  };
  std::vector<Chunk> chunks;
  int chunksUsed = 0;  // by the last findContacts; their levers in order are the contacts'
  std::vector<const ContactLever*> leverOf;  // per clustered contact, during the sweeps
  std::vector<int> contactsBefore;           // per chunk, during collide()
  std::vector<int> clustered;                // contact indices, during collide()
  std::vector<int> sweepStart;
  std::vector<AppliedImpulse> clusteredImpulses, isolatedImpulses;
  std::vector<int> changedAt;        // per body, during the impulse sweeps
  std::vector<int> evaluatedAt;      // per contact, during the impulse sweeps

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
  if (!(settings_.pairListSkin >= 0.0 && std::isfinite(settings_.pairListSkin)))
    throw std::invalid_argument("pairListSkin must be finite and >= 0");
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
                    s.pairList.scratchBytes() + s.chunks.capacity() * sizeof(Scratch::Chunk) +
                    s.changedAt.capacity() * sizeof(int) +
                    s.evaluatedAt.capacity() * sizeof(int) +
                    s.leverOf.capacity() * sizeof(const ContactLever*) +
                    (s.contactsBefore.capacity() + s.clustered.capacity() +
                     s.sweepStart.capacity()) * sizeof(int) +
                    (s.clusteredImpulses.capacity() + s.isolatedImpulses.capacity()) *
                        sizeof(AppliedImpulse);
    for (const Scratch::Chunk& c : s.chunks)
      m.stepScratch += c.candidates.capacity() * sizeof(BodyPair) +
                       c.contacts.capacity() * sizeof(Contact) +
                       c.levers.capacity() * sizeof(ContactLever) +
                       c.impulses.capacity() * sizeof(AppliedImpulse) +
                       c.clustered.capacity() * sizeof(int);
  }
  return m;
}

std::vector<Contact> CollisionService::findContacts(std::span<const BodyState> states,
                                                    HierarchyCounters* countersOut) const {
  return findContactsWith(states, countersOut, false);
}

std::vector<Contact> CollisionService::findContactsWith(std::span<const BodyState> states,
                                                        HierarchyCounters* countersOut,
                                                        bool withLevers) const {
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

  // Candidates come in (a, b) order, chunk after chunk (the pair list's order, or the rows of
  // the all-pairs loop), so the contacts of the chunks joined in chunk order are in (bodyA,
  // bodyB) order: the same list whatever the chunking and the threads.
  int chunkCount = 0;
  if (on.broadphase) {
    if (s.skinBodies != n) {
      s.skin = settings_.pairListSkin * medianBoundingRadius();
      s.skinBodies = n;
    }
    s.pairList.update(s.centers, s.radii, s.skin, pool);
    chunkCount = s.pairList.chunkCount();
  } else {
    chunkCount = (n + kAllPairsRows - 1) / kAllPairsRows;
  }
  if (static_cast<int>(s.chunks.size()) < chunkCount) s.chunks.resize(chunkCount);

  parallel(chunkCount, [&](int k) {
    Scratch::Chunk& chunk = s.chunks[k];
    chunk.candidates.clear();
    chunk.contacts.clear();
    chunk.levers.clear();
    HierarchyCounters& counters = chunk.counters;
    counters = {};
    // The pair list's pairs, filtered here by the grid's box test (PairList::chunkCandidates
    // without the copy), or every pair of the chunk's rows.
    std::span<const BodyPair> pairs;
    if (on.broadphase) {
      pairs = s.pairList.chunkPairs(k);
    } else {
      const int end = std::min(n, (k + 1) * kAllPairsRows);
      for (int i = k * kAllPairsRows; i < end; ++i)
        for (int j = i + 1; j < n; ++j) chunk.candidates.emplace_back(i, j);
      pairs = chunk.candidates;
    }
    const std::size_t pairCount = pairs.size();
    for (std::size_t c = 0; c < pairCount; ++c) {
      // bodyA runs in order, bodyB is anywhere in memory: the centres and states of a pair a
      // few ahead are fetched while this one is tested (a cache miss each otherwise).
      if (c + kPrefetchAhead < pairCount) {
        const auto [pi, pj] = pairs[c + kPrefetchAhead];
        __builtin_prefetch(&s.centers[pj]);
        __builtin_prefetch(&states[pi]);
        __builtin_prefetch(reinterpret_cast<const char*>(&states[pi]) + 64);
        __builtin_prefetch(&states[pj]);
        __builtin_prefetch(reinterpret_cast<const char*>(&states[pj]) + 64);
      }
      const auto [i, j] = pairs[c];
      if (on.broadphase && !boxesOverlap(s.centers[i], s.radii[i], s.centers[j], s.radii[j]))
        continue;
      ++counters.broadphase.pairsPassed;
      if (on.relativeDistanceTest) {
        ++counters.relativeDistance.pairsIn;
        if (!relativeDistanceTest(s.centers[i], s.radii[i], s.centers[j], s.radii[j])) continue;
        ++counters.relativeDistance.pairsPassed;
      }
      const Shape& shapeA = *shapes_[types_[typeOf_[i]].shape];
      const Shape& shapeB = *shapes_[types_[typeOf_[j]].shape];
      std::optional<ElementContact> element;
      Vec3 fromB;
      Mat3 rotationA, rotationB;  // b^T of each body, for the lever
      if (shapeA.isCentredSphere && shapeB.isCentredSphere) {
        // Two spheres centred on their c.g.s: the orientation test has nothing to add, and the
        // element test [8]-[11] reads neither attitude (one sphere at x = 0 on any axis), so
        // the chain test runs on the positions alone, without forming the placements.
        ++counters.element.pairsIn;
        element = chainContact({&shapeA.chain, states[i].positionInertial, Vec3::UnitX()},
                               {&shapeB.chain, states[j].positionInertial, Vec3::UnitX()});
        if (!element) continue;
        fromB = element->pointFromB;
        rotationA = rotationBodyToInertial(states[i]);  // only the lever reads them
        rotationB = rotationBodyToInertial(states[j]);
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
        rotationA = a.rotation;
        rotationB = b.rotation;
      }
      ++counters.element.pairsPassed;
      const Vec3 bToA = states[j].positionInertial - states[i].positionInertial;
      const Contact& contact = chunk.contacts.emplace_back(
          Contact{i, j, element->point, element->normal, element->depth, element->touchingPairs,
                  fromB + bToA, fromB});
      if (withLevers) {
        const Mat3 dcmA = rotationA.transpose(), dcmB = rotationB.transpose();  // b [24]
        chunk.levers.push_back(contactLever(massProperties(i), dcmA, contact.armA,
                                            massProperties(j), dcmB, contact.armB,
                                            contact.normalInertial));
      }
    }
  });

  HierarchyCounters counters;  // integers: any order of summing gives the same
  std::size_t contactCount = 0;
  for (int k = 0; k < chunkCount; ++k) {
    counters += s.chunks[k].counters;
    contactCount += s.chunks[k].contacts.size();
  }
  counters.broadphase.pairsIn = static_cast<std::uint64_t>(n) * (n > 0 ? n - 1 : 0) / 2;
  std::vector<Contact> contacts;
  contacts.reserve(contactCount);
  for (int k = 0; k < chunkCount; ++k)
    contacts.insert(contacts.end(), s.chunks[k].contacts.begin(), s.chunks[k].contacts.end());
  s.chunksUsed = chunkCount;
  if (countersOut) *countersOut = counters;
  return contacts;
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
  report.contacts = findContactsWith(states, &report.counters, true);
  totals_ += report.counters;
  if (report.contacts.empty()) return report;

  // The resolution loop of [36] is a sequence of sweeps over the contacts in (bodyA, bodyB)
  // order, repeated until none applies an impulse. A contact that is its two bodies' only one
  // (isolated: most of them in a sparse scene) shares no body with any other, so its
  // evaluations are the same whenever they run: it is evaluated in sweep 0, then again in each
  // sweep after one in which it applied an impulse. Those run on the pair-test threads, chunk
  // by chunk; the other contacts run in the sweeps on this thread. The impulses are then put
  // in (sweep, contact) order, the order of one loop over every contact: the results are
  // those of that loop, bit for bit, for any thread count.
  Scratch& s = scratch();
  const int n = bodyCount();
  const int chunkCount = s.chunksUsed;
  std::vector<int>& contactsBefore = s.contactsBefore;  // per chunk: its first contact's index
  contactsBefore.assign(static_cast<std::size_t>(chunkCount) + 1, 0);
  for (int k = 0; k < chunkCount; ++k)
    contactsBefore[k + 1] = contactsBefore[k] + static_cast<int>(s.chunks[k].contacts.size());
  // Contacts per body, then (below) reused as changedAt for the bodies of clustered contacts.
  std::vector<int>& degree = s.changedAt;
  degree.assign(static_cast<std::size_t>(n), 0);
  for (const Contact& c : report.contacts) {
    ++degree[c.bodyA];
    ++degree[c.bodyB];
  }
  const int maxSweeps = settings_.maxSweeps;
  const double restitution = settings_.restitution;
  const auto isolatedChunk = [&](int k) {
    Scratch::Chunk& chunk = s.chunks[k];
    chunk.impulses.clear();
    chunk.clustered.clear();
    chunk.sweeps = 0;
    chunk.limitReached = false;
    for (std::size_t q = 0; q < chunk.contacts.size(); ++q) {
      const Contact& c = chunk.contacts[q];
      const int index = contactsBefore[k] + static_cast<int>(q);
      if (degree[c.bodyA] != 1 || degree[c.bodyB] != 1) {
        chunk.clustered.push_back(index);
        continue;
      }
      int sweep = 0;
      for (; sweep < maxSweeps; ++sweep) {
        const ContactImpulse r = resolveContactWithLever(states[c.bodyA], states[c.bodyB],
                                                         chunk.levers[q], c.normalInertial,
                                                         restitution);
        if (!r.applied) break;
        chunk.impulses.push_back({index, c.bodyA, c.bodyB, r.approachSpeed, r.impulse, sweep});
      }
      // Evaluated in sweeps 0..sweep (the last found it not approaching), or in all of them
      // with an impulse in the last: the bound is reached.
      chunk.sweeps = std::max(chunk.sweeps, sweep == maxSweeps ? maxSweeps : sweep + 1);
      chunk.limitReached |= sweep == maxSweeps;
    }
  };
  if (ThreadPool* pool = s.activePool)
    pool->parallelFor(chunkCount, isolatedChunk);
  else
    for (int k = 0; k < chunkCount; ++k) isolatedChunk(k);

  // The clustered contacts. A contact whose two bodies got no impulse since it was last found
  // not approaching would find the same S (the same bits: nothing it reads has changed), so a
  // sweep after the first skips it; only contacts next to an impulse are looked at again.
  // Stamps: changedAt[body] = the clock at the body's last impulse, evaluatedAt[q] = the clock
  // when clustered contact q was last evaluated.
  std::vector<int>& clustered = s.clustered;
  std::vector<const ContactLever*>& levers = s.leverOf;
  clustered.clear();
  levers.clear();
  for (int k = 0; k < chunkCount; ++k)
    for (int index : s.chunks[k].clustered) {
      clustered.push_back(index);
      levers.push_back(&s.chunks[k].levers[index - contactsBefore[k]]);
    }
  std::vector<int>& changedAt = degree;
  for (int index : clustered) {
    changedAt[report.contacts[index].bodyA] = 0;
    changedAt[report.contacts[index].bodyB] = 0;
  }
  s.evaluatedAt.assign(clustered.size(), 0);
  std::vector<AppliedImpulse>& clusteredImpulses = s.clusteredImpulses;
  clusteredImpulses.clear();
  int clock = 1;
  constexpr int kClockLimit = 0x7fffff00;  // past it (10^9 impulses), every contact every sweep
  int sweeps = 0;
  bool limitReached = false;
  for (int sweep = 0; sweep < maxSweeps; ++sweep) {
    bool anyApplied = false;
    for (std::size_t q = 0; q < clustered.size(); ++q) {
      const Contact& c = report.contacts[clustered[q]];
      if (sweep == 0 && q + kPrefetchAhead < clustered.size()) {
        const Contact& ahead = report.contacts[clustered[q + kPrefetchAhead]];
        for (const BodyState* st : {&states[ahead.bodyA], &states[ahead.bodyB]}) {
          __builtin_prefetch(st, 1);
          __builtin_prefetch(reinterpret_cast<const char*>(st) + 64, 1);
        }
      }
      if (sweep > 0 && clock < kClockLimit && changedAt[c.bodyA] <= s.evaluatedAt[q] &&
          changedAt[c.bodyB] <= s.evaluatedAt[q])
        continue;
      s.evaluatedAt[q] = clock;
      const ContactImpulse r = resolveContactWithLever(states[c.bodyA], states[c.bodyB], *levers[q],
                                                       c.normalInertial, restitution);
      if (!r.applied) continue;
      anyApplied = true;
      if (clock < kClockLimit) ++clock;
      changedAt[c.bodyA] = changedAt[c.bodyB] = clock;
      clusteredImpulses.push_back({clustered[q], c.bodyA, c.bodyB, r.approachSpeed, r.impulse, sweep});
    }
    sweeps = sweep + 1;
    if (!anyApplied) break;
    limitReached = sweep + 1 == maxSweeps;
  }
  for (int k = 0; k < chunkCount; ++k) {
    sweeps = std::max(sweeps, s.chunks[k].sweeps);
    limitReached |= s.chunks[k].limitReached;
  }
  report.sweeps = sweeps;

  // (sweep, contact) order: the isolated contacts' impulses bucketed by sweep (stably, so in
  // contact order within one), merged sweep by sweep with the clustered ones (already in that
  // order).
  std::vector<int>& sweepStart = s.sweepStart;
  sweepStart.assign(static_cast<std::size_t>(sweeps) + 1, 0);
  std::size_t isolatedCount = 0;
  for (int k = 0; k < chunkCount; ++k) {
    isolatedCount += s.chunks[k].impulses.size();
    for (const AppliedImpulse& a : s.chunks[k].impulses) ++sweepStart[a.sweep + 1];
  }
  for (int w = 0; w < sweeps; ++w) sweepStart[w + 1] += sweepStart[w];
  std::vector<AppliedImpulse>& isolated = s.isolatedImpulses;
  isolated.resize(isolatedCount);
  for (int k = 0; k < chunkCount; ++k)
    for (const AppliedImpulse& a : s.chunks[k].impulses) isolated[sweepStart[a.sweep]++] = a;
  report.impulses.reserve(isolatedCount + clusteredImpulses.size());
  std::size_t p = 0, q = 0;  // into isolated, clusteredImpulses
  const auto before = [](const AppliedImpulse& x, const AppliedImpulse& y) {
    return x.sweep != y.sweep ? x.sweep < y.sweep : x.contactIndex < y.contactIndex;
  };
  while (p < isolated.size() || q < clusteredImpulses.size()) {
    if (q == clusteredImpulses.size() ||
        (p < isolated.size() && before(isolated[p], clusteredImpulses[q])))
      report.impulses.push_back(isolated[p++]);
    else
      report.impulses.push_back(clusteredImpulses[q++]);
  }
  if (!limitReached) return report;

  // The bound was reached: say whether something still approaches.
  for (int k = 0; k < chunkCount && !report.sweepLimitReached; ++k) {
    const Scratch::Chunk& chunk = s.chunks[k];
    for (std::size_t q2 = 0; q2 < chunk.contacts.size(); ++q2) {
      const Contact& c = chunk.contacts[q2];
      BodyState a = states[c.bodyA], b = states[c.bodyB];
      if (resolveContactWithLever(a, b, chunk.levers[q2], c.normalInertial, restitution).applied) {
        report.sweepLimitReached = true;
        break;
      }
    }
  }
  return report;
}

}  // namespace scatter
