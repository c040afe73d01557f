#include "core/pair_list.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/thread_pool.h"

namespace scatter {
namespace {

constexpr int kCheckBlock = 4096;  // bodies per task of the validity check (18 at 72,200)

template <class F>
void forEach(ThreadPool* pool, int count, F&& fn) {
  if (pool)
    pool->parallelFor(count, fn);
  else
    for (int k = 0; k < count; ++k) fn(k);
}

}  // namespace

DisplacementSpread PairList::spreadOf(int begin, int end, CenterArray centers, RadiusArray radii,
                                      bool vectorized) const {
  DisplacementSpread s;
  const double halfSkin = 0.5 * skin_;
  int i = begin;
#if defined(__SSE2__)
  if (vectorized) {
    // x and y in one register, z in the low lane of another: the scalar loop's operations,
    // lane for lane. _mm_min_pd and _mm_max_pd differ from std::min and std::max only for a
    // NaN (which fails the finite check, so the verdict does not read the spread) and for
    // ties of -0 and +0 (equal in every use of the spread).
    const __m128d anchorXy = _mm_loadu_pd(anchor_.data());
    const __m128d anchorZ = _mm_set_sd(anchor_.z());
    const __m128d zero = _mm_setzero_pd();
    __m128d loXy = _mm_set1_pd(DisplacementSpread::kInfinity);
    __m128d hiXy = _mm_set1_pd(-DisplacementSpread::kInfinity);
    __m128d loZ = loXy, hiZ = hiXy;
    __m128d finiteXy = _mm_cmpeq_pd(zero, zero), finiteZ = finiteXy;  // all ones
    bool radiiOk = true;
    for (; i < end; ++i) {
      const double* c = centers.address(static_cast<std::size_t>(i));
      const float* o = builtOffsets_[i].data();
      // The two floats of x and y as one 8-byte load (_mm_loadl_epi64 may alias them).
      const __m128d offsetXy = _mm_cvtps_pd(
          _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(o))));
      const __m128d offsetZ = _mm_cvtss_sd(zero, _mm_load_ss(o + 2));
      const __m128d dXy = _mm_sub_pd(_mm_loadu_pd(c), _mm_add_pd(anchorXy, offsetXy));
      const __m128d dZ = _mm_sub_sd(_mm_load_sd(c + 2), _mm_add_sd(anchorZ, offsetZ));
      // d - d is 0 only for a finite d.
      finiteXy = _mm_and_pd(finiteXy, _mm_cmpeq_pd(_mm_sub_pd(dXy, dXy), zero));
      finiteZ = _mm_and_pd(finiteZ, _mm_cmpeq_sd(_mm_sub_sd(dZ, dZ), zero));  // low lane
      radiiOk &= radii[i] + halfSkin == grownRadii_[i];
      loXy = _mm_min_pd(loXy, dXy);
      hiXy = _mm_max_pd(hiXy, dXy);
      loZ = _mm_min_sd(loZ, dZ);
      hiZ = _mm_max_sd(hiZ, dZ);
    }
    _mm_storeu_pd(s.lo, loXy);
    _mm_storeu_pd(s.hi, hiXy);
    s.lo[2] = _mm_cvtsd_f64(loZ);
    s.hi[2] = _mm_cvtsd_f64(hiZ);
    s.ok = radiiOk && _mm_movemask_pd(finiteXy) == 3 && (_mm_movemask_pd(finiteZ) & 1) == 1;
    return s;
  }
#else
  (void)vectorized;
#endif
  bool ok = true;
  for (; i < end; ++i) {
    const Vec3 d = centers[i] - (anchor_ + builtOffsets_[i].cast<double>());
    // d - d is 0 only for a finite d; the grown radius, formed again, catches a changed (or
    // NaN) radius.
    ok &= (d.x() - d.x() == 0.0) & (d.y() - d.y() == 0.0) & (d.z() - d.z() == 0.0) &
          (radii[i] + halfSkin == grownRadii_[i]);
    for (int axis = 0; axis < 3; ++axis) {
      s.lo[axis] = std::min(s.lo[axis], d[axis]);
      s.hi[axis] = std::max(s.hi[axis], d[axis]);
    }
  }
  s.ok = ok;
  return s;
}

bool PairList::holds(CenterArray centers, RadiusArray radii, ThreadPool* pool) const {
  const int n = static_cast<int>(centers.size());
  const int blocks = (n + kCheckBlock - 1) / kCheckBlock;
  std::vector<DisplacementSpread> spreads(static_cast<std::size_t>(blocks));
  forEach(pool, blocks, [&](int k) {
    spreads[k] = spreadOf(k * kCheckBlock, std::min(n, (k + 1) * kCheckBlock), centers, radii);
  });
  // min and max are exact, so any grouping of the blocks gives the same verdict.
  DisplacementSpread all;
  double (&lo)[3] = all.lo;
  double (&hi)[3] = all.hi;
  for (const DisplacementSpread& s : spreads) {
    if (!s.ok) return false;
    for (int axis = 0; axis < 3; ++axis) {
      lo[axis] = std::min(lo[axis], s.lo[axis]);
      hi[axis] = std::max(hi[axis], s.hi[axis]);
    }
  }
  // Every |c| now is within builtLargest_ + max |d|. The displacements, the separations of the
  // box test and the grown radii are each rounded within an ulp of that scale: 16 of them
  // cover every rounding the argument of the header meets. Each stored offset is off by at
  // most offsetRounding_, which can widen the spread by twice that.
  double largest = builtLargest_;
  for (int axis = 0; axis < 3; ++axis)
    largest = std::max(largest, builtLargest_ + std::max(std::abs(lo[axis]), std::abs(hi[axis])));
  const double allowance =
      16.0 * std::numeric_limits<double>::epsilon() * largest + 2.0 * offsetRounding_;
  for (int axis = 0; axis < 3; ++axis)
    if (!(hi[axis] - lo[axis] + allowance <= skin_)) return false;
  return true;
}

bool PairList::update(CenterArray centers, RadiusArray radii, double skin, ThreadPool* pool) {
  assert(centers.size() == radii.size());
  if (pool && pool->threadCount() < 2) pool = nullptr;
  const bool sameBodies = builtOffsets_.size() == centers.size();
  if (reusable_ && sameBodies && skin == skin_ && holds(centers, radii, pool)) return false;
  skin_ = skin > 0.0 && std::isfinite(skin) ? skin : 0.0;
  rebuild(centers, radii, pool);
  return true;
}

void PairList::rebuild(CenterArray centers, RadiusArray radii, ThreadPool* pool) {
  ++rebuilds_;
  const int n = static_cast<int>(centers.size());
  // The build's centres, kept as single-precision offsets from one of them (12 bytes a body
  // instead of 24): holds() allows for their rounding, 2^-24 of the largest offset.
  anchor_ = Vec3::Zero();
  for (int i = 0; i < n; ++i)
    if (centers[i].allFinite()) {
      anchor_ = centers[i];
      break;
    }
  builtOffsets_.resize(static_cast<std::size_t>(n));
  double largestOffset = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec3 offset = centers[i] - anchor_;
    builtOffsets_[i] = offset.cast<float>();
    largestOffset = std::max(largestOffset, offset.cwiseAbs().maxCoeff());
  }
  offsetRounding_ = 0x1p-24 * largestOffset;
  grownRadii_.resize(static_cast<std::size_t>(n));
  builtLargest_ = 0.0;  // of |c| and the grown radii, finite ones (else the list never holds)
  for (int i = 0; i < n; ++i) {
    grownRadii_[i] = radii[i] + 0.5 * skin_;
    builtLargest_ = std::max({builtLargest_, centers[i].cwiseAbs().maxCoeff(), grownRadii_[i]});
  }
  // Reusable only once built: a build that throws (CoincidentBodiesError) leaves a list that
  // the next update() must not take for this one.
  reusable_ = false;
  pairs_.clear();
  grid_.build(centers, grownRadii_, pool);
  reusable_ = skin_ > 0.0;
  const int chunks = grid_.chunkCount();
  if (static_cast<int>(gridChunks_.size()) < chunks)
    gridChunks_.resize(static_cast<std::size_t>(chunks));
  forEach(pool, chunks, [&](int k) {
    gridChunks_[k].clear();
    grid_.chunkCandidates(k, gridChunks_[k]);
  });

  // Counting sort by a (O(N + pairs)), then each bucket by b: the (a, b) order without a
  // comparison sort of all the pairs.
  std::size_t total = 0;
  for (int k = 0; k < chunks; ++k) total += gridChunks_[k].size();
  pairs_.resize(total);
  bucketStart_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int k = 0; k < chunks; ++k)
    for (const BodyPair& p : gridChunks_[k]) ++bucketStart_[p.first + 1];
  for (int a = 0; a < n; ++a) bucketStart_[a + 1] += bucketStart_[a];
  for (int k = 0; k < chunks; ++k)
    for (const BodyPair& p : gridChunks_[k]) pairs_[bucketStart_[p.first]++] = p;
  int begin = 0;  // bucketStart_[a] is now the end of a's bucket
  for (int a = 0; a < n; ++a) {
    const int end = bucketStart_[a];
    if (end - begin > 1) std::sort(pairs_.begin() + begin, pairs_.begin() + end);
    begin = end;
  }
}

std::span<const BodyPair> PairList::chunkPairs(int chunk) const {
  assert(chunk >= 0 && chunk < chunkCount());
  const std::size_t begin = static_cast<std::size_t>(chunk) * kListPairsPerChunk;
  const std::size_t end = std::min(pairs_.size(), begin + kListPairsPerChunk);
  return std::span<const BodyPair>(pairs_).subspan(begin, end - begin);
}

std::size_t PairList::scratchBytes() const {
  std::size_t bytes =
      builtOffsets_.capacity() * sizeof(Eigen::Vector3f) + grownRadii_.capacity() * sizeof(double) +
      pairs_.capacity() * sizeof(BodyPair) + grid_.scratchBytes() +
      gridChunks_.capacity() * sizeof(gridChunks_[0]) + bucketStart_.capacity() * sizeof(int);
  for (const auto& c : gridChunks_) bytes += c.capacity() * sizeof(BodyPair);
  return bytes;
}

}  // namespace scatter
