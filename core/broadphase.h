// The broadphase in front of the relative distance test (issue 5): a uniform grid over the
// bodies' inertial bounding spheres, O(N) for scenes of similar bodies, built and searched on
// several threads with a result independent of their number.
//
// Contract:
// - Input: one bounding sphere per body (centre, radius; inertial frame, metres), ids 0..N-1.
// - Output: every pair (a, b), a < b, whose spheres' axis-aligned boxes overlap (touching
//   counts), each once. A pair whose spheres overlap by relativeDistanceTest is always among
//   them, even at the last bit (kBoxSlack below). pairs() returns them sorted by (a, b);
//   chunkCandidates() hands them out in chunks (each pair in exactly one chunk, chunks and
//   their contents a pure function of the input: no hash order, no scheduling, reaches them).
// - The candidates are filtered by the box test only, not by the sphere test: that stays the
//   next stage of the hierarchy (model.md [1]-[2]) and keeps its counters meaningful.
// - Bodies with a non-finite centre or radius never make a pair unless the box test, done on
//   them directly, passes (an infinite radius around a finite centre meets everything).
//
// How: each 'normal' body goes into one cell by its centre; cells are cubes of side
// h >= 2 r_max (r_max the largest normal radius), so two normal bodies whose boxes overlap have
// centres at most h apart on each axis and lie in neighbouring cells. Each pair of
// neighbouring cells is searched once, from the lower one: a body looks at the rest of its own
// cell and the 13 cells of the 'forward' half of its 26 neighbours (dx > 0 on its row; dy > 0
// in its layer; dz > 0), which a dense grid lays out as 5 contiguous runs of bodies. Cell
// coordinates are counted from the scene's lower corner, so a scene 10^7 m from the origin
// hashes like one at the origin. 'Large' bodies (radius above kLargeFactor x the median) would
// make every cell big; they are tested against every body instead, O(N) each, which costs
// little while they are few.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/contact.h"
#include "geometry/types.h"

namespace scatter {

class ThreadPool;

using BodyPair = std::pair<BodyId, BodyId>;

// A body's bounding sphere [1] in inertial axes, as the collision service keeps it for the
// pair loop: 32 bytes on a 32-byte boundary, so reading another body's sphere fills one cache
// line (a centre of 24 bytes and a radius in another array fill 2.4 on average).
struct alignas(32) InertialSphere {
  Vec3 center;
  double radius;
};

// The broadphase's input, read in place: N centres and N radii, each at a stride (in doubles),
// from plain arrays or from an array of InertialSphere.
class CenterArray {
 public:
  CenterArray() = default;
  CenterArray(std::span<const Vec3> centers)
      : data_(centers.empty() ? nullptr : centers.data()->data()),
        size_(centers.size()),
        stride_(3) {}
  CenterArray(const std::vector<Vec3>& centers) : CenterArray(std::span<const Vec3>(centers)) {}
  CenterArray(std::span<const InertialSphere> spheres)
      : data_(spheres.empty() ? nullptr : spheres.data()->center.data()),
        size_(spheres.size()),
        stride_(sizeof(InertialSphere) / sizeof(double)) {}
  std::size_t size() const { return size_; }
  Eigen::Map<const Vec3> operator[](std::size_t i) const {
    return Eigen::Map<const Vec3>(address(i));
  }
  const double* address(std::size_t i) const { return data_ + i * stride_; }

 private:
  const double* data_ = nullptr;
  std::size_t size_ = 0, stride_ = 3;
};

class RadiusArray {
 public:
  RadiusArray() = default;
  RadiusArray(std::span<const double> radii)
      : data_(radii.data()), size_(radii.size()), stride_(1) {}
  RadiusArray(const std::vector<double>& radii) : RadiusArray(std::span<const double>(radii)) {}
  RadiusArray(std::span<const InertialSphere> spheres)
      : data_(spheres.empty() ? nullptr : &spheres.data()->radius),
        size_(spheres.size()),
        stride_(sizeof(InertialSphere) / sizeof(double)) {}
  std::size_t size() const { return size_; }
  double operator[](std::size_t i) const { return data_[i * stride_]; }

 private:
  const double* data_ = nullptr;
  std::size_t size_ = 0, stride_ = 1;
};

struct BroadphaseStats {
  int largeBodies = 0;     // tested against every body
  std::int64_t cells = 0;  // cells of the dense grid, or occupied cells of the hash table
  double cellSize = 0.0;   // metres
  bool dense = false;      // an array of cells (else a hash table of the occupied ones)
};

// Bodies with a radius above kLargeFactor x the median radius are 'large'. With a factor of 4,
// a scene of equal bodies has none, and one huge body among small ones costs one O(N) pass
// instead of cells sized for it.
inline constexpr double kLargeFactor = 4.0;

// A dense grid (one array slot per cell, a row's bodies contiguous in memory) when it needs at
// most this many cells a body; a sparse or far-flung scene gets a hash table of its occupied
// cells instead (14 lookups a body, several times slower).
inline constexpr double kDenseCellsPerBody = 8.0;
// How much larger than 2 r_max a dense grid's cells may be made to stay within
// kDenseCellsPerBody (the side's factor; the volume's is its cube). Past kCheckCrowdingAbove,
// the grid is kept only if the sum of squared cell counts stays within kMaxCrowding x N (about
// N when the bodies are spread out; far clusters crowded into a few cells give far more).
inline constexpr double kMaxCellGrowth = 16.0;
inline constexpr double kCheckCrowdingAbove = 1.5;
inline constexpr double kMaxCrowding = 4.0;

// A box test |c_a - c_b|_k <= (r_a + r_b) (1 + kBoxSlack) on each axis k. The slack (2^-40,
// far above the few ulps of rounding) makes the box test pass wherever the sphere test's
// squared, rounded sum passes, so no pair the sphere test accepts is lost at the last bit.
inline constexpr double kBoxSlack = 0x1p-40;

// The grid's candidate test. Symmetric in (a, b): |x| of a difference and a sum do not depend
// on the order, so a pair gets the same answer from whichever side it is found. Written without
// branches (its outcome is unpredictable).
inline bool boxesOverlap(const Vec3& ca, double ra, const Vec3& cb, double rb) {
  const double reach = (ra + rb) * (1.0 + kBoxSlack);
  return (std::abs(ca.x() - cb.x()) <= reach) & (std::abs(ca.y() - cb.y()) <= reach) &
         (std::abs(ca.z() - cb.z()) <= reach);
}

// Normal bodies per chunk of chunkCandidates (in cell order): coarse enough that handing a
// chunk to a thread costs nothing measurable, fine enough that 2-16 threads share the work
// of 10^4 bodies evenly.
inline constexpr int kBodiesPerChunk = 1024;

// A step refused because its scene is too crowded for bodies that do not pass through one
// another (CoincidentBodiesError, CrowdedSceneError, TooManyContactsError), before any state
// is changed: the common base for a host that handles them alike (a scene given in the wrong
// units, bodies left at the origin or inside one another). what() says which and why.
class CrowdRefusedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bodies whose bounding spheres share one centre, bit for bit, this many or more: k of them
// make k (k - 1) / 2 pairs, every one a contact, and no scene of bodies that do not pass
// through one another has them (it takes nested shells). It is what a scene whose bodies
// were all left at the origin looks like: 6,000 such spheres took 32 s and 6 GB before the
// allocation failed. The grid refuses them when it is built, before a pair is listed.
inline constexpr int kMaxCoincidentBodies = 64;

// Thrown by GridBroadphase::build (so by the pair list and the collision service) for a crowd
// of kMaxCoincidentBodies or more at one centre. Of the first such centre in cell order: how
// many share it, the two smallest ids among them, and the centre (inertial, m).
class CoincidentBodiesError : public CrowdRefusedError {
 public:
  CoincidentBodiesError(int count, BodyId firstBody, BodyId secondBody, const Vec3& center);
  int count;
  BodyId firstBody, secondBody;
  Vec3 center;
};

// A scene so crowded that the grid would test more than kMaxTestedPairsPerBody pairs a body
// (and more than kMinTestedPairsRefused in all) among bodies that are not 'large': the pairs
// one of the bodies tests are the rest of its cell and the 13 forward cells around it, and
// their sum is known from the cells' counts before a pair is listed. Bodies that do not pass
// through one another are not that crowded: equal spheres test about 1-2 a body, rods ten
// times as long as they are thick, packed side by side, about 1,300 (their bounding spheres
// hold a hundred in a cell). A scene given in millimetres as metres, or with its positions
// scaled down, is: 72,200 spheres shrunk 1,000 times would list 2.6e9 pairs (21 GB) before
// their 10^9 contacts. Refused when the grid is built (CrowdedSceneError).
inline constexpr double kMaxTestedPairsPerBody = 4096.0;
inline constexpr double kMinTestedPairsRefused = 0x1p24;

// Thrown by GridBroadphase::build for such a scene: how many pairs the grid would test, among
// how many bodies, and the fullest cell (the first in cell order): its bodies, its centre
// (inertial, m) and its side (m).
class CrowdedSceneError : public CrowdRefusedError {
 public:
  CrowdedSceneError(double testedPairs, int bodies, int fullestCellBodies,
                    const Vec3& fullestCellCenter, double cellSize);
  double testedPairs;
  int bodies, fullestCellBodies;
  Vec3 fullestCellCenter;
  double cellSize;
};

class GridBroadphase {
 public:
  // Builds the grid of `centers` and `radii` (same length), on the pool's threads if one is
  // given. Scratch buffers are reused between builds; a build is independent of the previous.
  // Throws CoincidentBodiesError or CrowdedSceneError (see above); the grid then holds no
  // chunks.
  void build(CenterArray centers, RadiusArray radii, ThreadPool* pool = nullptr,
             BroadphaseStats* stats = nullptr);
  // After build(): the candidates fall into chunkCount() chunks; chunkCandidates(k, out)
  // appends chunk k's to `out` (a < b in each pair; order within a chunk unspecified). Safe
  // to call for different chunks from different threads at once.
  int chunkCount() const { return normalChunks_ + static_cast<int>(large_.size()); }
  void chunkCandidates(int chunk, std::vector<BodyPair>& out) const;

  // build() and every chunk, sorted by (a, b): for tests, benchmarks and small scenes.
  std::vector<BodyPair> pairs(std::span<const Vec3> centers, std::span<const double> radii,
                              BroadphaseStats* stats = nullptr);

  // Bytes of scratch held now (capacities), for the memory-per-body figures.
  std::size_t scratchBytes() const;

 private:
  struct Cell {  // hashed mode: one slot of the open-addressing table
    std::int64_t x, y, z;
    int first;  // start in the sorted arrays once counted; -1: empty slot
    int count;
  };
  struct SortedSphere {  // one body's sphere, as the scan reads it
    double x, y, z, r;
  };
  int findCell(std::int64_t x, std::int64_t y, std::int64_t z) const;
  int findOrAddCell(std::int64_t x, std::int64_t y, std::int64_t z);
  double buildDense(ThreadPool* pool);  // returns the sum of squared cell counts
  void buildHashed();
  BodyPair* scanRange(int first, int last, const SortedSphere& sa, int a, BodyPair* slot) const;
  // The dense grid's forward neighbourhood of cell c beyond the cell and the next one on its
  // row: the first cells of three runs of three (the row above, the three rows of the layer
  // above). The hash table's: each of the 13 forward cells that is occupied, fn(its slot).
  // What chunkCandidates scans, and what refuseCrowdedScene counts.
  std::array<std::int64_t, 4> forwardRunStarts(std::int64_t c) const {
    const std::int64_t row = dims_[0], layer = dims_[0] * dims_[1];
    return {c - 1 + row, c - 1 - row + layer, c - 1 + layer, c - 1 + row + layer};
  }
  template <class F>
  void forEachForwardCell(const Cell& own, F&& fn) const {
    const auto cell = [&](std::int64_t dx, std::int64_t dy, std::int64_t dz) {
      const int s = findCell(own.x + dx, own.y + dy, own.z + dz);
      if (s >= 0) fn(s);
    };
    cell(1, 0, 0);
    for (std::int64_t dx = -1; dx <= 1; ++dx) cell(dx, 1, 0);
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) cell(dx, dy, 1);
  }
  // fn(first, last) for each cell's run [first, last) of the sorted bodies, in cell order.
  template <class F>
  void forEachCellRun(F&& fn) const {
    const int count = static_cast<int>(sortedCell_.size());
    for (int p = 0; p < count;) {
      int last = p + 1;
      while (last < count && sortedCell_[last] == sortedCell_[p]) ++last;
      fn(p, last);
      p = last;
    }
  }
  void refuseCoincidentCrowds();
  void refuseCrowdedScene();
  void dropChunks();  // before a refusal: no chunk is handed out

  // The input of the last build (spans: the caller keeps them alive until the chunks are done).
  CenterArray centers_;
  RadiusArray radii_;
  double lo_[3] = {0, 0, 0};
  double h_ = 1.0;
  std::int64_t dims_[3] = {0, 0, 0};
  bool dense_ = false;
  int normalChunks_ = 0;
  int largestCell_ = 0;  // bodies in the fullest cell of the last build

  std::vector<Cell> table_;       // hashed: power-of-two size, linear probing
  std::vector<int> cellStart_;    // dense: sorted range of cell c: [start[c], start[c+1])
  std::vector<int> cellOf_;       // per body: its cell (dense index or table_ slot), -1 if large
  std::vector<int> large_;        // ids of the large bodies, increasing
  std::vector<int> sortedId_;     // their ids (increasing within a cell)
  std::vector<int> sortedCell_;   // their cells
  std::vector<double> scratchRadii_;
  std::vector<BodyPair> found_;
  std::vector<int> bucketStart_;
};

}  // namespace scatter
