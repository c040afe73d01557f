// The broadphase's candidate pairs kept from one step to the next (issue 5): a Verlet list, as
// molecular-dynamics codes keep their neighbour lists and as Bullet keeps fat AABBs.
//
// The list holds every pair whose bounding spheres' boxes overlap once each radius is grown by
// half a skin (found by GridBroadphase), sorted by (a, b). A step filters it with the grid's
// own box test on the true spheres, so the candidates of a step are exactly the pairs
// GridBroadphase would give for that step, in (a, b) order, whatever the list's history: only
// the cost depends on when it was built.
//
// When the list still holds: with d_i = c_i(now) - c_i(at build), on every axis k
//   max_i d_ik - min_i d_ik + (rounding allowance) <= skin.
// Then one common shift D_k puts every |d_ik - D_k| within skin / 2, so no pair's separation
// changed by more than the skin on any axis, which the grown radii cover. The cloud's common
// drift costs nothing; its expansion, or bodies overtaking one another, spends the skin. A
// step past it (or a body added, a radius changed, a non-finite centre) rebuilds the list.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "core/broadphase.h"

namespace scatter {

class ThreadPool;

// The displacements d_i of some bodies since the build (see above): per axis the least and the
// greatest, and whether every d_i is finite and every radius unchanged. min and max are exact,
// so the spreads of blocks combine in any grouping to the same verdict.
struct DisplacementSpread {
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();
  double lo[3] = {kInfinity, kInfinity, kInfinity};
  double hi[3] = {-kInfinity, -kInfinity, -kInfinity};
  bool ok = true;
};

// Pairs of the list per chunk handed out by chunkPairs (a chunk per task of a step).
inline constexpr int kListPairsPerChunk = 2048;

class PairList {
 public:
  // Makes the list hold for these spheres (ids 0..N-1), rebuilding it if it does not. `skin`:
  // metres of relative motion a list may absorb; 0 rebuilds it every call. Returns true if it
  // was rebuilt.
  bool update(CenterArray centers, RadiusArray radii, double skin, ThreadPool* pool = nullptr);

  // After update(): the list in chunks, chunk k's pairs in (a, b) order and before chunk
  // k + 1's. Filtered by boxesOverlap at the spheres passed to update(), they are the grid's
  // candidates for those spheres (the collision service filters them in its pair loop).
  int chunkCount() const {
    return static_cast<int>((pairs_.size() + kListPairsPerChunk - 1) / kListPairsPerChunk);
  }
  std::span<const BodyPair> chunkPairs(int chunk) const;

  // The spread of bodies [begin, end) at these centres and radii, against the last build (same
  // body count). `vectorized`: two axes a register where the target has SSE2, else (and with
  // false) one axis at a time; the verdicts are the same (tested).
  DisplacementSpread spreadOf(int begin, int end, CenterArray centers, RadiusArray radii,
                              bool vectorized = true) const;

  std::size_t listedPairs() const { return pairs_.size(); }
  std::int64_t rebuilds() const { return rebuilds_; }
  std::size_t scratchBytes() const;

 private:
  bool holds(CenterArray centers, RadiusArray radii, ThreadPool* pool) const;
  void rebuild(CenterArray centers, RadiusArray radii, ThreadPool* pool);

  double skin_ = 0.0;
  double builtLargest_ = 0.0;
  bool reusable_ = false;  // built with a positive skin
  std::int64_t rebuilds_ = 0;
  Vec3 anchor_ = Vec3::Zero();                 // one finite centre of the build
  std::vector<Eigen::Vector3f> builtOffsets_;  // the build's centres - anchor_
  double offsetRounding_ = 0.0;
  std::vector<double> grownRadii_;
  std::vector<BodyPair> pairs_;  // sorted by (a, b)
  GridBroadphase grid_;
  std::vector<std::vector<BodyPair>> gridChunks_;
  std::vector<int> bucketStart_;
};

}  // namespace scatter
