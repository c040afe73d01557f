// The broadphase in front of the relative distance test (issue 5, first step): a uniform grid
// over the bodies' inertial bounding spheres, O(N) for scenes of similar bodies.
//
// Contract:
// - Input: one bounding sphere per body (centre, radius; inertial frame, metres), ids 0..N-1.
// - Output: every pair (a, b), a < b, whose spheres' axis-aligned boxes overlap (touching
//   counts), each once, sorted by (a, b). A pair whose spheres overlap by relativeDistanceTest
//   is always among them, even at the last bit (kBoxSlack below). The output is a pure
//   function of the input: no hash order, no scheduling, reaches it.
// - The candidates are filtered by the box test only, not by the sphere test: that stays the
//   next stage of the hierarchy (model.md [1]-[2]) and keeps its counters meaningful.
// - Bodies with a non-finite centre or radius never make a pair unless the box test, done on
//   them directly, passes (an infinite radius around a finite centre meets everything).
//
// How: each 'normal' body goes into one cell by its centre; cells are cubes of side
// h >= 2 r_max (r_max the largest normal radius), so two normal bodies whose boxes overlap have
// centres at most h apart on each axis and lie in neighbouring cells: the 27 cells around a
// body's own are all it searches. Cell coordinates are 64-bit and counted from the scene's
// lower corner, so a scene 10^7 m from the origin hashes like one at the origin. 'Large'
// bodies (radius above kLargeFactor x the median) would make every cell big; they are tested
// against every body instead, O(N) each, which costs little while they are few.
// Pairs found in cell order are bucketed by a (a counting sort) and each bucket sorted by b, so
// the output comes out sorted without a comparison sort of all the pairs.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "core/contact.h"
#include "geometry/types.h"

namespace scatter {

using BodyPair = std::pair<BodyId, BodyId>;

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

// A dense grid (one array slot per cell, neighbours' bodies contiguous in memory by rows of
// three cells) when it needs at most this many cells a body; a sparse or far-flung scene gets
// a hash table of its occupied cells instead (27 lookups a body, about 3x slower measured).
inline constexpr double kDenseCellsPerBody = 8.0;

// A box test |c_a - c_b|_k <= (r_a + r_b) (1 + kBoxSlack) on each axis k. The slack (2^-40,
// far above the few ulps of rounding) makes the box test pass wherever the sphere test's
// squared, rounded sum passes, so no pair the sphere test accepts is lost at the last bit.
inline constexpr double kBoxSlack = 0x1p-40;

// The candidate pairs of `centers` and `radii` (same length). Scratch buffers are reused
// between calls of one object; a call is independent of the previous ones.
class GridBroadphase {
 public:
  std::vector<BodyPair> pairs(std::span<const Vec3> centers, std::span<const double> radii,
                              BroadphaseStats* stats = nullptr);

 private:
  struct Cell {
    std::int64_t x, y, z;
    int first;  // index into bodiesByCell_ once counted; -1: empty slot
    int count;
  };
  int findCell(std::int64_t x, std::int64_t y, std::int64_t z) const;
  int findOrAddCell(std::int64_t x, std::int64_t y, std::int64_t z);
  void buildDense(const std::int64_t dims[3], int normalCount);
  void buildHashed(int normalCount);

  std::vector<Cell> table_;  // hashed: open addressing, power-of-two size, linear probing
  std::vector<int> cellStart_;  // dense: bodiesByCell_ range of cell c: [start[c], start[c+1])
  std::vector<int> cellOf_;  // per body: its cell (dense index or table_ slot), -1 if large
  std::vector<std::int64_t> coords_;  // per body: 3 cell coordinates
  std::vector<int> bodiesByCell_;
  std::vector<int> large_;
  struct SortedSphere {
    double x, y, z, r;
    int id;
  };
  std::vector<SortedSphere> sorted_;  // the normal bodies in cell order
  std::vector<BodyPair> found_;  // in the order found, before bucketing
  std::vector<int> bucketStart_;
};

}  // namespace scatter
