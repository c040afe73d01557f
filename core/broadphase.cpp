#include "core/broadphase.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <tuple>

#include "core/thread_pool.h"

namespace scatter {
namespace {

bool finite(const Vec3& c, double r) {
  return std::isfinite(c.x()) && std::isfinite(c.y()) && std::isfinite(c.z()) && std::isfinite(r);
}

std::uint64_t hashCell(std::int64_t x, std::int64_t y, std::int64_t z) {
  // Large odd multipliers, then the splitmix64 finaliser: neighbouring cells spread out.
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
                    static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull;
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;  // the high bits reach the low ones, which index the table
  return h;
}

// Blocks of `block` items over [0, n), on the pool when there is one; fn(begin, end, index).
template <class F>
void forBlocks(ThreadPool* pool, int n, int block, F&& fn) {
  const int blocks = (n + block - 1) / block;
  const auto one = [&](int k) { fn(k * block, std::min(n, (k + 1) * block), k); };
  if (pool)
    pool->parallelFor(blocks, one);
  else
    for (int k = 0; k < blocks; ++k) one(k);
}

constexpr int kScanBlock = 16384;  // bodies or cells per block of the parallel passes
constexpr int kAhead = 16;         // software prefetch distance of the gathers, in bodies

std::string coincidentMessage(int count, BodyId firstBody, BodyId secondBody, const Vec3& c) {
  char text[320];
  std::snprintf(text, sizeof text,
                "%d bodies (ids %d, %d, ...) have bounding spheres with one centre (%.17g, %.17g, "
                "%.17g): %d or more in one place make every pair of them a contact, which no "
                "bodies that do not pass through one another do (were their positions left out?)",
                count, firstBody, secondBody, c.x(), c.y(), c.z(), kMaxCoincidentBodies);
  return text;
}

std::string crowdedMessage(double testedPairs, int bodies, int fullest, const Vec3& c,
                           double cellSize) {
  char text[400];
  std::snprintf(text, sizeof text,
                "%d bodies crowd together: the grid would test %.3g pairs of them, more than "
                "%.0f a body (the fullest cell, %.3g m across around (%.17g, %.17g, %.17g), "
                "holds %d); bodies that do not pass through one another are never that crowded "
                "(are the positions in metres?)",
                bodies, testedPairs, kMaxTestedPairsPerBody, cellSize, c.x(), c.y(), c.z(),
                fullest);
  return text;
}

}  // namespace

CrowdedSceneError::CrowdedSceneError(double testedPairs_, int bodies_, int fullestCellBodies_,
                                     const Vec3& fullestCellCenter_, double cellSize_)
    : CrowdRefusedError(crowdedMessage(testedPairs_, bodies_, fullestCellBodies_,
                                        fullestCellCenter_, cellSize_)),
      testedPairs(testedPairs_),
      bodies(bodies_),
      fullestCellBodies(fullestCellBodies_),
      fullestCellCenter(fullestCellCenter_),
      cellSize(cellSize_) {}

CoincidentBodiesError::CoincidentBodiesError(int count_, BodyId firstBody_, BodyId secondBody_,
                                             const Vec3& center_)
    : CrowdRefusedError(coincidentMessage(count_, firstBody_, secondBody_, center_)),
      count(count_),
      firstBody(firstBody_),
      secondBody(secondBody_),
      center(center_) {}

int GridBroadphase::findCell(std::int64_t x, std::int64_t y, std::int64_t z) const {
  const std::size_t mask = table_.size() - 1;
  for (std::size_t s = hashCell(x, y, z) & mask;; s = (s + 1) & mask) {
    const Cell& c = table_[s];
    if (c.first < 0) return -1;
    if (c.x == x && c.y == y && c.z == z) return static_cast<int>(s);
  }
}

int GridBroadphase::findOrAddCell(std::int64_t x, std::int64_t y, std::int64_t z) {
  const std::size_t mask = table_.size() - 1;
  for (std::size_t s = hashCell(x, y, z) & mask;; s = (s + 1) & mask) {
    Cell& c = table_[s];
    if (c.first < 0) {
      c = {x, y, z, 0, 0};
      return static_cast<int>(s);
    }
    if (c.x == x && c.y == y && c.z == z) return static_cast<int>(s);
  }
}

void GridBroadphase::build(CenterArray centers, RadiusArray radii, ThreadPool* pool,
                           BroadphaseStats* stats) {
  assert(centers.size() == radii.size());
  const int n = static_cast<int>(centers.size());
  centers_ = centers;
  radii_ = radii;
  large_.clear();
  normalChunks_ = 0;
  if (stats) *stats = {};
  if (n < 2) return;
  if (pool && pool->threadCount() < 2) pool = nullptr;
  const int blocks = (n + kScanBlock - 1) / kScanBlock;

  // Pass 1: the range of the finite radii. A scene whose radii lie within kLargeFactor of
  // each other has no large body whatever the median, and skips finding it.
  struct Range {
    double rMin = std::numeric_limits<double>::infinity(), rMax = 0.0;
    int finiteCount = 0;
  };
  std::vector<Range> ranges(static_cast<std::size_t>(blocks));
  forBlocks(pool, n, kScanBlock, [&](int begin, int end, int k) {
    Range r;
    for (int i = begin; i < end; ++i)
      if (finite(centers[i], radii[i])) {
        r.rMin = std::min(r.rMin, radii[i]);
        r.rMax = std::max(r.rMax, radii[i]);
        ++r.finiteCount;
      }
    ranges[k] = r;
  });
  Range all;
  for (const Range& r : ranges) {  // min and max are exact: any grouping gives the same
    all.rMin = std::min(all.rMin, r.rMin);
    all.rMax = std::max(all.rMax, r.rMax);
    all.finiteCount += r.finiteCount;
  }
  double threshold = std::numeric_limits<double>::infinity();
  if (all.finiteCount > 0 && !(all.rMin > 0.0 && all.rMax <= kLargeFactor * all.rMin)) {
    scratchRadii_.clear();
    for (int i = 0; i < n; ++i)
      if (finite(centers[i], radii[i])) scratchRadii_.push_back(radii[i]);
    auto mid = scratchRadii_.begin() + scratchRadii_.size() / 2;
    std::nth_element(scratchRadii_.begin(), mid, scratchRadii_.end());
    if (*mid > 0.0) threshold = kLargeFactor * *mid;  // median 0 (points): no body is large
  }
  const auto isNormal = [&](int i) { return finite(centers[i], radii[i]) && radii[i] <= threshold; };

  // Pass 2: the normal bodies' bounds and largest radius; the large ones listed in id order.
  struct Bounds {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
    double rMax = 0.0;
    int largeCount = 0;
  };
  std::vector<Bounds> bounds(static_cast<std::size_t>(blocks));
  forBlocks(pool, n, kScanBlock, [&](int begin, int end, int k) {
    Bounds b;
    for (int i = begin; i < end; ++i) {
      if (!isNormal(i)) {
        ++b.largeCount;
        continue;
      }
      b.rMax = std::max(b.rMax, radii[i]);
      b.lo = b.lo.cwiseMin(centers[i]);
      b.hi = b.hi.cwiseMax(centers[i]);
    }
    bounds[k] = b;
  });
  Bounds scene;
  for (const Bounds& b : bounds) {
    scene.lo = scene.lo.cwiseMin(b.lo);
    scene.hi = scene.hi.cwiseMax(b.hi);
    scene.rMax = std::max(scene.rMax, b.rMax);
    scene.largeCount += b.largeCount;
  }
  if (scene.largeCount > 0)
    for (int i = 0; i < n; ++i)
      if (!isNormal(i)) large_.push_back(i);
  const int normalCount = n - scene.largeCount;

  // Cell side: 2 r_max with room for the box slack, plus a few ulps of the scene's extent for
  // the rounding of (c - lo) / h, so centres at most 2 r_max (1 + kBoxSlack) apart always
  // fall in neighbouring cells. A scene of points in one place gets h = 1 (one cell).
  std::int64_t cells = 0;
  if (normalCount > 0) {
    const double extent = (scene.hi - scene.lo).maxCoeff();
    h_ = 2.0 * scene.rMax * (1.0 + 1e-9) + 16.0 * std::numeric_limits<double>::epsilon() * extent;
    if (!(h_ > 0.0)) h_ = 1.0;
    // Dense grid (an array of cells, a layer of empty ones around) when it has at most
    // kDenseCellsPerBody cells a body; else a hash table of the occupied cells. (c - lo) / h
    // <= extent / h < 1 / (16 eps), so cell coordinates fit in 64 bits either way.
    const double limit = kDenseCellsPerBody * static_cast<double>(normalCount) + 64.0;
    double total = 1.0;
    const auto layOut = [&] {
      total = 1.0;
      for (int axis = 0; axis < 3; ++axis) {
        lo_[axis] = scene.lo[axis];
        dims_[axis] = static_cast<std::int64_t>((scene.hi[axis] - scene.lo[axis]) / h_) + 3;
        total *= static_cast<double>(dims_[axis]);
      }
    };
    layOut();
    // A scene over the limit gets larger cells instead of the hash table (equal spheres at 0.5
    // neighbours need 8.4 cells a body at h = 2 r, a uniform sparse scene many more): each body
    // scans a few more, which costs far less than 14 hash lookups, unless the bodies crowd into
    // the larger cells (far clusters in one box): then the hash table at h = 2 r after all.
    const double h0 = h_;
    for (int tries = 0; total > limit && tries < 4; ++tries) {
      const double grow = std::cbrt(total / limit) * 1.01;
      if (h_ * grow > kMaxCellGrowth * h0) break;
      h_ *= grow;
      layOut();
    }
    dense_ = total <= limit;
    cellOf_.resize(static_cast<std::size_t>(n));
    sortedId_.resize(static_cast<std::size_t>(normalCount));
    sortedCell_.resize(static_cast<std::size_t>(normalCount));
    if (dense_) {
      // Crowding: the sum of squared cell counts, about N for bodies spread one or none a cell.
      const double crowding = buildDense(pool);
      if (h_ > kCheckCrowdingAbove * h0 && crowding > kMaxCrowding * normalCount) {
        dense_ = false;
        h_ = h0;
      }
      cells = static_cast<std::int64_t>(total);
    }
    if (!dense_) {
      cells = 0;
      buildHashed();
      for (const Cell& c : table_) cells += c.first >= 0;
    }
    refuseCoincidentCrowds();
    refuseCrowdedScene();
    normalChunks_ = (normalCount + kBodiesPerChunk - 1) / kBodiesPerChunk;
  }
  if (stats) {
    stats->largeBodies = static_cast<int>(large_.size());
    stats->cellSize = normalCount > 0 ? h_ : 0.0;
    stats->cells = cells;
    stats->dense = normalCount > 0 && dense_;
  }
}

// A crowd at one centre lies in one cell, so only cells of kMaxCoincidentBodies or more are
// looked into (largestCell_ says whether there is one: a scene of spread bodies pays one
// comparison). Each such cell's centres are sorted, and the first run of equal ones that is
// too long is reported: cells in their order, which is a function of the input.
void GridBroadphase::refuseCoincidentCrowds() {
  if (largestCell_ < kMaxCoincidentBodies) return;
  struct Entry {
    double x, y, z;
    int id;
    auto key() const { return std::tie(x, y, z, id); }
  };
  std::vector<Entry> cell;
  forEachCellRun([&](int first, int last) {
    if (last - first < kMaxCoincidentBodies) return;
    cell.clear();
    for (int q = first; q < last; ++q) {
      const Vec3 c = centers_[sortedId_[q]];
      cell.push_back({c.x(), c.y(), c.z(), sortedId_[q]});
    }
    // -0.0 and 0.0 are one place: compared as doubles, not as bits.
    std::sort(cell.begin(), cell.end(),
              [](const Entry& a, const Entry& b) { return a.key() < b.key(); });
    for (std::size_t r = 0; r < cell.size();) {
      std::size_t end = r + 1;
      while (end < cell.size() && cell[end].x == cell[r].x && cell[end].y == cell[r].y &&
             cell[end].z == cell[r].z)
        ++end;
      if (end - r >= static_cast<std::size_t>(kMaxCoincidentBodies)) {  // sorted by id
        dropChunks();
        throw CoincidentBodiesError(static_cast<int>(end - r), cell[r].id, cell[r + 1].id,
                                    Vec3(cell[r].x, cell[r].y, cell[r].z));
      }
      r = end;
    }
  });
}

void GridBroadphase::dropChunks() {
  normalChunks_ = 0;
  large_.clear();
}

// The pairs the chunks would test (see CrowdedSceneError), cell by cell: a cell of k bodies
// tests k (k - 1) / 2 among them and k times the bodies of its 13 forward neighbours. Cells
// under kMaxCoincidentBodies bodies test at most 31.5 + 13 x 63 = 850 pairs a body, within
// the bound, so a scene without a fuller cell is not looked into.
void GridBroadphase::refuseCrowdedScene() {
  if (largestCell_ < kMaxCoincidentBodies) return;
  const int normalCount = static_cast<int>(sortedId_.size());
  const int* start = cellStart_.data();
  double tested = 0.0;  // exact: integers far below 2^53
  int fullest = 0, fullestAt = 0;
  forEachCellRun([&](int first, int last) {
    const int c = sortedCell_[first];
    const double k = last - first;
    double forward = 0.0;
    if (dense_) {  // the next cell on the row, then the three runs of three
      forward = start[c + 2] - start[c + 1];
      for (const std::int64_t r : forwardRunStarts(c)) forward += start[r + 3] - start[r];
    } else {
      forEachForwardCell(table_[c], [&](int s) { forward += table_[s].count; });
    }
    tested += k * (k - 1.0) / 2.0 + k * forward;
    if (last - first > fullest) {
      fullest = last - first;
      fullestAt = first;
    }
  });
  if (tested <= std::max(kMinTestedPairsRefused, kMaxTestedPairsPerBody * normalCount)) return;
  // The fullest cell's centre, from its coordinates (dense: offset by the layer of empty
  // cells around the grid).
  const int c = sortedCell_[fullestAt];
  const std::int64_t row = dims_[0], layer = dims_[0] * dims_[1];
  Vec3 cell;
  if (dense_)
    cell = Vec3(static_cast<double>(c % row - 1), static_cast<double>((c / row) % dims_[1] - 1),
                static_cast<double>(c / layer - 1));
  else
    cell = Vec3(static_cast<double>(table_[c].x), static_cast<double>(table_[c].y),
                static_cast<double>(table_[c].z));
  const Vec3 center = Vec3(lo_[0], lo_[1], lo_[2]) + (cell + Vec3::Constant(0.5)) * h_;
  dropChunks();
  throw CrowdedSceneError(tested, normalCount, fullest, center, h_);
}

// Counting sort of the normal bodies into the cell array. In parallel the counts and slots are
// taken with atomic increments, so a cell's bodies land in scheduling order; each cell's few
// ids are then sorted, which makes the layout (and so every chunk) a function of the input.
double GridBroadphase::buildDense(ThreadPool* pool) {
  const int n = static_cast<int>(centers_.size());
  const std::int64_t total = dims_[0] * dims_[1] * dims_[2];
  const int cellCount = static_cast<int>(total);
  cellStart_.resize(static_cast<std::size_t>(total) + 1);
  forBlocks(pool, cellCount + 1, 4 * kScanBlock, [&](int begin, int end, int) {
    std::fill(cellStart_.begin() + begin, cellStart_.begin() + end, 0);
  });
  const bool atomic = pool != nullptr;
  const double h = h_, lx = lo_[0], ly = lo_[1], lz = lo_[2];
  const std::int64_t row = dims_[0], layer = dims_[0] * dims_[1];
  // cellOf_: the cell of each normal body, -1 for the large ones (large_ is sorted).
  forBlocks(pool, n, kScanBlock, [&](int begin, int end, int) {
    auto largeIt = std::lower_bound(large_.begin(), large_.end(), begin);
    for (int i = begin; i < end; ++i) {
      if (largeIt != large_.end() && *largeIt == i) {
        cellOf_[i] = -1;
        ++largeIt;
        continue;
      }
      const Vec3 c = centers_[i];
      const std::int64_t kx = static_cast<std::int64_t>((c.x() - lx) / h);
      const std::int64_t ky = static_cast<std::int64_t>((c.y() - ly) / h);
      const std::int64_t kz = static_cast<std::int64_t>((c.z() - lz) / h);
      cellOf_[i] = static_cast<int>((kx + 1) + row * (ky + 1) + layer * (kz + 1));
    }
    // Counted in a second loop over the block, so that the cell a few bodies ahead can be
    // fetched while this one is counted: at 10^6 bodies the cell array is 32 MB and every
    // count is a miss otherwise.
    for (int i = begin; i < end; ++i) {
      if (i + kAhead < end && cellOf_[i + kAhead] >= 0)
        __builtin_prefetch(&cellStart_[cellOf_[i + kAhead]], 1);
      const int cell = cellOf_[i];
      if (cell < 0) continue;
      if (atomic)
        std::atomic_ref<int>(cellStart_[cell]).fetch_add(1, std::memory_order_relaxed);
      else
        ++cellStart_[cell];
    }
  });
  // Inclusive prefix sums: cellStart_[c] = end of cell c. Blocks summed in parallel, their
  // offsets in order, then each block shifted.
  const int scanBlocks = (cellCount + 4 * kScanBlock - 1) / (4 * kScanBlock);
  std::vector<int> blockSum(static_cast<std::size_t>(scanBlocks) + 1, 0);
  std::vector<double> blockCrowding(static_cast<std::size_t>(scanBlocks), 0.0);
  std::vector<int> blockLargest(static_cast<std::size_t>(scanBlocks), 0);
  forBlocks(pool, cellCount, 4 * kScanBlock, [&](int begin, int end, int k) {
    int sum = 0, largest = 0;
    double squares = 0.0;  // exact: integers far below 2^53
    for (int c = begin; c < end; ++c) {
      squares += static_cast<double>(cellStart_[c]) * cellStart_[c];
      largest = std::max(largest, cellStart_[c]);
      sum = (cellStart_[c] += sum);
    }
    blockSum[k + 1] = sum;
    blockCrowding[k] = squares;
    blockLargest[k] = largest;
  });
  double crowding = 0.0;
  for (double b : blockCrowding) crowding += b;
  largestCell_ = 0;
  for (int b : blockLargest) largestCell_ = std::max(largestCell_, b);
  for (int k = 0; k < scanBlocks; ++k) blockSum[k + 1] += blockSum[k];
  forBlocks(pool, cellCount, 4 * kScanBlock, [&](int begin, int end, int k) {
    const int offset = blockSum[k];
    if (offset != 0)
      for (int c = begin; c < end; ++c) cellStart_[c] += offset;
  });
  cellStart_[cellCount] = blockSum[scanBlocks];
  // Slots from each cell's end down: afterwards cellStart_[c] is the start of cell c.
  forBlocks(pool, n, kScanBlock, [&](int begin, int end, int) {
    for (int i = begin; i < end; ++i) {
      if (i + kAhead < end && cellOf_[i + kAhead] >= 0)
        __builtin_prefetch(&cellStart_[cellOf_[i + kAhead]], 1);
      const int cell = cellOf_[i];
      if (cell < 0) continue;
      const int slot = atomic ? std::atomic_ref<int>(cellStart_[cell]).fetch_sub(1, std::memory_order_relaxed) - 1
                              : --cellStart_[cell];
      sortedId_[slot] = i;
    }
  });
  // Passes over the bodies in cell order (not over the cells, 8 times as many): each body's
  // cell; in parallel, each cell's few ids sorted (insertion sort of each run of one cell,
  // each run sorted by the block it starts in); then the spheres copied in that order, so
  // that neighbouring cells' bodies are near in memory.
  const int normalCount = static_cast<int>(sortedId_.size());
  forBlocks(pool, normalCount, kScanBlock, [&](int begin, int end, int) {
    for (int p = begin; p < end; ++p) {
      if (p + kAhead < end) __builtin_prefetch(&cellOf_[sortedId_[p + kAhead]]);
      sortedCell_[p] = cellOf_[sortedId_[p]];
    }
  });
  if (atomic)
    forBlocks(pool, normalCount, kScanBlock, [&](int begin, int, int k) {
      int p = begin;
      if (k > 0)  // a run that started in the previous block is that block's
        while (p < normalCount && sortedCell_[p] == sortedCell_[p - 1]) ++p;
      const int blockEnd = std::min(normalCount, begin + kScanBlock);
      while (p < blockEnd) {
        int last = p + 1;
        while (last < normalCount && sortedCell_[last] == sortedCell_[p]) ++last;
        if (last - p > 32) {  // a crowded cell: insertion sort would be quadratic
          std::sort(sortedId_.begin() + p, sortedId_.begin() + last);
        } else {
          for (int q = p + 1; q < last; ++q)
            for (int t = q; t > p && sortedId_[t - 1] > sortedId_[t]; --t)
              std::swap(sortedId_[t - 1], sortedId_[t]);
        }
        p = last;
      }
    });
  return crowding;
}

void GridBroadphase::buildHashed() {
  const int n = static_cast<int>(centers_.size());
  const int normalCount = n - static_cast<int>(large_.size());
  std::size_t size = 16;
  while (size < 2 * static_cast<std::size_t>(normalCount)) size *= 2;
  table_.assign(size, Cell{0, 0, 0, -1, 0});
  auto largeIt = large_.begin();
  for (int i = 0; i < n; ++i) {
    if (largeIt != large_.end() && *largeIt == i) {
      cellOf_[i] = -1;
      ++largeIt;
      continue;
    }
    std::int64_t k[3];
    for (int axis = 0; axis < 3; ++axis)
      k[axis] = static_cast<std::int64_t>((centers_[i][axis] - lo_[axis]) / h_);
    cellOf_[i] = findOrAddCell(k[0], k[1], k[2]);
    ++table_[cellOf_[i]].count;
  }
  // Counting sort of the normal bodies by table slot; within a cell in increasing id.
  int next = 0;
  largestCell_ = 0;
  for (Cell& c : table_) {
    if (c.first < 0) continue;
    largestCell_ = std::max(largestCell_, c.count);
    c.first = next;
    next += c.count;
    c.count = 0;
  }
  for (int i = 0; i < n; ++i) {
    if (cellOf_[i] < 0) continue;
    Cell& c = table_[cellOf_[i]];
    const int p = c.first + c.count++;
    sortedId_[p] = i;
    sortedCell_[p] = cellOf_[i];
  }
}

// Written without a branch on the test: a slot is filled for every body of the run and kept
// only if the boxes overlap (the runs are short and the outcome unpredictable, so a branch
// would mispredict about once a run). `slot` has room for the whole run.
BodyPair* GridBroadphase::scanRange(int p, int last, const SortedSphere& sa, int a,
                                    BodyPair* slot) const {
  for (; p < last; ++p) {
    const int b = sortedId_[p];
    const Vec3 cb = centers_[b];
    const double reach = (sa.r + radii_[b]) * (1.0 + kBoxSlack);
    const bool overlap = (std::abs(sa.x - cb.x()) <= reach) & (std::abs(sa.y - cb.y()) <= reach) &
                         (std::abs(sa.z - cb.z()) <= reach);
    *slot = a < b ? BodyPair{a, b} : BodyPair{b, a};
    slot += overlap;
  }
  return slot;
}

void GridBroadphase::chunkCandidates(int chunk, std::vector<BodyPair>& out) const {
  assert(chunk >= 0 && chunk < chunkCount());
  if (chunk >= normalChunks_) {
    // A large body against the large bodies after it (against the normal ones: below).
    const std::size_t j = static_cast<std::size_t>(chunk - normalChunks_);
    const int a = large_[j];
    for (std::size_t k = j + 1; k < large_.size(); ++k) {
      const int b = large_[k];
      if (boxesOverlap(centers_[a], radii_[a], centers_[b], radii_[b])) out.push_back({a, b});
    }
    return;
  }
  const int begin = chunk * kBodiesPerChunk;
  const int end = std::min(static_cast<int>(sortedId_.size()), begin + kBodiesPerChunk);
  // `out` is grown ahead in large steps and cut back to `used` at the end, so a body's runs
  // are written through a pointer without a size check each.
  std::size_t used = out.size();
  const auto room = [&](std::size_t needed) -> BodyPair* {
    if (out.size() < used + needed) out.resize(std::max(2 * out.size(), used + needed + 256));
    return out.data() + used;
  };
  for (int p = begin; p < end; ++p) {
    const int a = sortedId_[p];
    if (p + kAhead < end) __builtin_prefetch(centers_.address(sortedId_[p + kAhead]));
    const SortedSphere sa{centers_[a].x(), centers_[a].y(), centers_[a].z(), radii_[a]};
    const int c = sortedCell_[p];
    if (dense_) {
      // The forward half of the neighbourhood as 5 contiguous runs: the rest of a's own cell
      // with the next cell on its row; the row above (3 cells); the three rows of the layer
      // above (3 cells each).
      const int* start = cellStart_.data();
      const auto [r1, r2, r3, r4] = forwardRunStarts(c);
      const std::size_t length = static_cast<std::size_t>(
          (start[c + 2] - (p + 1)) + (start[r1 + 3] - start[r1]) + (start[r2 + 3] - start[r2]) +
          (start[r3 + 3] - start[r3]) + (start[r4 + 3] - start[r4]));
      BodyPair* slot = room(length);
      BodyPair* const first = slot;
      slot = scanRange(p + 1, start[c + 2], sa, a, slot);
      slot = scanRange(start[r1], start[r1 + 3], sa, a, slot);
      slot = scanRange(start[r2], start[r2 + 3], sa, a, slot);
      slot = scanRange(start[r3], start[r3 + 3], sa, a, slot);
      slot = scanRange(start[r4], start[r4 + 3], sa, a, slot);
      used += static_cast<std::size_t>(slot - first);
    } else {
      const Cell& own = table_[c];
      const auto visit = [&](int first, int last) {
        if (first >= last) return;
        BodyPair* slot = room(static_cast<std::size_t>(last - first));
        used += static_cast<std::size_t>(scanRange(first, last, sa, a, slot) - slot);
      };
      visit(p + 1, own.first + own.count);
      forEachForwardCell(own,
                         [&](int s) { visit(table_[s].first, table_[s].first + table_[s].count); });
    }
    if (!large_.empty()) {
      BodyPair* slot = room(large_.size());
      const Vec3 ca(sa.x, sa.y, sa.z);
      for (int b : large_) {
        *slot = a < b ? BodyPair{a, b} : BodyPair{b, a};
        slot += boxesOverlap(ca, sa.r, centers_[b], radii_[b]);
      }
      used = static_cast<std::size_t>(slot - out.data());
    }
  }
  out.resize(used);
}

std::vector<BodyPair> GridBroadphase::pairs(std::span<const Vec3> centers,
                                            std::span<const double> radii,
                                            BroadphaseStats* stats) {
  build(centers, radii, nullptr, stats);
  const int n = static_cast<int>(centers.size());
  found_.clear();
  for (int k = 0; k < chunkCount(); ++k) chunkCandidates(k, found_);

  // Bucket by a (a counting sort, O(N + pairs)), then sort each bucket by b: (a, b) order
  // without a comparison sort of all the pairs.
  std::vector<BodyPair> out(found_.size());
  if (found_.empty()) return out;
  bucketStart_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const BodyPair& p : found_) ++bucketStart_[p.first + 1];
  for (int a = 0; a < n; ++a) bucketStart_[a + 1] += bucketStart_[a];
  for (const BodyPair& p : found_) out[bucketStart_[p.first]++] = p;
  // bucketStart_[a] is now the end of a's bucket, the start of a + 1's.
  int begin = 0;
  for (int a = 0; a < n; ++a) {
    const int end = bucketStart_[a];
    if (end - begin > 1) std::sort(out.begin() + begin, out.begin() + end);
    begin = end;
  }
  return out;
}

std::size_t GridBroadphase::scratchBytes() const {
  return table_.capacity() * sizeof(Cell) + cellStart_.capacity() * sizeof(int) +
         cellOf_.capacity() * sizeof(int) + large_.capacity() * sizeof(int) +
         sortedId_.capacity() * sizeof(int) +
         sortedCell_.capacity() * sizeof(int) + scratchRadii_.capacity() * sizeof(double) +
         found_.capacity() * sizeof(BodyPair) + bucketStart_.capacity() * sizeof(int);
}

}  // namespace scatter
