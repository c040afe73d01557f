#include "core/broadphase.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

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

bool boxesOverlap(const Vec3& ca, double ra, const Vec3& cb, double rb) {
  const double reach = (ra + rb) * (1.0 + kBoxSlack);
  return std::abs(ca.x() - cb.x()) <= reach && std::abs(ca.y() - cb.y()) <= reach &&
         std::abs(ca.z() - cb.z()) <= reach;
}

}  // namespace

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

std::vector<BodyPair> GridBroadphase::pairs(std::span<const Vec3> centers,
                                            std::span<const double> radii,
                                            BroadphaseStats* stats) {
  assert(centers.size() == radii.size());
  const int n = static_cast<int>(centers.size());
  std::vector<BodyPair> out;
  if (stats) *stats = {};
  if (n < 2) return out;

  // Large bodies: radius above kLargeFactor x the median of the finite radii (or non-finite).
  std::vector<double> finiteRadii;
  finiteRadii.reserve(n);
  for (int i = 0; i < n; ++i)
    if (finite(centers[i], radii[i])) finiteRadii.push_back(radii[i]);
  double threshold = std::numeric_limits<double>::infinity();
  if (!finiteRadii.empty()) {
    auto mid = finiteRadii.begin() + finiteRadii.size() / 2;
    std::nth_element(finiteRadii.begin(), mid, finiteRadii.end());
    if (*mid > 0.0) threshold = kLargeFactor * *mid;  // median 0 (points): no body is large
  }
  large_.clear();
  cellOf_.assign(n, -1);
  double rMax = 0.0;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (int i = 0; i < n; ++i) {
    if (!finite(centers[i], radii[i]) || radii[i] > threshold) {
      large_.push_back(i);
      continue;
    }
    cellOf_[i] = 0;  // normal; its cell comes below
    rMax = std::max(rMax, radii[i]);
    lo = lo.cwiseMin(centers[i]);
    hi = hi.cwiseMax(centers[i]);
  }
  const int normalCount = n - static_cast<int>(large_.size());
  found_.clear();
  const auto addLargePartners = [&](int a) {
    for (int b : large_)
      if (b > a && boxesOverlap(centers[a], radii[a], centers[b], radii[b])) found_.push_back({a, b});
  };

  // Cell side: 2 r_max with room for the box slack, plus a few ulps of the scene's extent for
  // the rounding of (c - lo) / h, so centres at most 2 r_max (1 + kBoxSlack) apart always
  // fall in neighbouring cells. A scene of points in one place gets h = 1 (one cell).
  double h = 0.0;
  bool dense = false;
  std::int64_t cells = 0;
  if (normalCount > 0) {
    const double extent = (hi - lo).maxCoeff();
    h = 2.0 * rMax * (1.0 + 1e-9) + 16.0 * std::numeric_limits<double>::epsilon() * extent;
    if (!(h > 0.0)) h = 1.0;
    coords_.resize(3 * static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      if (cellOf_[i] < 0) continue;
      // (c - lo) >= 0 and (c - lo) / h <= extent / h < 1 / (16 eps): fits in 64 bits.
      std::int64_t* k = &coords_[3 * static_cast<std::size_t>(i)];
      for (int axis = 0; axis < 3; ++axis)
        k[axis] = static_cast<std::int64_t>((centers[i][axis] - lo[axis]) / h);
    }
    // Dense grid (an array of cells, a layer of empty ones around) when it has at most
    // kDenseCellsPerBody cells a body; else a hash table of the occupied cells.
    const double limit = kDenseCellsPerBody * static_cast<double>(normalCount) + 64.0;
    double total = 1.0;
    std::int64_t dims[3];
    for (int axis = 0; axis < 3; ++axis) {
      dims[axis] = static_cast<std::int64_t>((hi[axis] - lo[axis]) / h) + 3;
      total *= static_cast<double>(dims[axis]);
    }
    dense = total <= limit;
    if (dense)
      buildDense(dims, normalCount);
    else
      buildHashed(normalCount);
    cells = dense ? static_cast<std::int64_t>(total) : 0;
    if (!dense)
      for (const Cell& c : table_) cells += c.first >= 0;

    // The normal bodies' spheres copied in cell order, so a cell's neighbours are near in
    // memory; then body by body in that order: the b > a of the 27 cells around a's and the
    // large bodies.
    sorted_.resize(normalCount);
    for (int k = 0; k < normalCount; ++k) {
      const int i = bodiesByCell_[k];
      sorted_[k] = {centers[i].x(), centers[i].y(), centers[i].z(), radii[i], i};
    }
    for (const SortedSphere& sa : sorted_) {
      const int a = sa.id;
      const auto scan = [&](int p, int last) {
        for (; p != last; ++p) {
          const SortedSphere& sb = sorted_[p];
          const double reach = (sa.r + sb.r) * (1.0 + kBoxSlack);
          if (sb.id > a && std::abs(sa.x - sb.x) <= reach && std::abs(sa.y - sb.y) <= reach &&
              std::abs(sa.z - sb.z) <= reach)
            found_.push_back({a, sb.id});
        }
      };
      if (dense) {
        // Rows of three cells (x - 1, x, x + 1) are contiguous, and so are their bodies.
        const std::int64_t row = dims[0], layer = dims[0] * dims[1];
        for (std::int64_t dz = -1; dz <= 1; ++dz)
          for (std::int64_t dy = -1; dy <= 1; ++dy) {
            const std::int64_t first = cellOf_[a] - 1 + dy * row + dz * layer;
            scan(cellStart_[first], cellStart_[first + 3]);
          }
      } else {
        const std::int64_t* k = &coords_[3 * static_cast<std::size_t>(a)];
        for (std::int64_t dx = -1; dx <= 1; ++dx)
          for (std::int64_t dy = -1; dy <= 1; ++dy)
            for (std::int64_t dz = -1; dz <= 1; ++dz) {
              const int s = findCell(k[0] + dx, k[1] + dy, k[2] + dz);
              if (s < 0) continue;
              const Cell& c = table_[s];
              scan(c.first, c.first + c.count);
            }
      }
      addLargePartners(a);
    }
  }
  // A large a meets every b > a.
  for (int a : large_)
    for (int b = a + 1; b < n; ++b)
      if (boxesOverlap(centers[a], radii[a], centers[b], radii[b])) found_.push_back({a, b});
  if (stats) {
    stats->largeBodies = static_cast<int>(large_.size());
    stats->cellSize = h;
    stats->cells = cells;
    stats->dense = dense;
  }

  // Bucket by a (a counting sort, O(N + pairs)), then sort each bucket by b: (a, b) order
  // without a comparison sort of all the pairs.
  bucketStart_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const BodyPair& p : found_) ++bucketStart_[p.first + 1];
  for (int a = 0; a < n; ++a) bucketStart_[a + 1] += bucketStart_[a];
  out.resize(found_.size());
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

void GridBroadphase::buildDense(const std::int64_t dims[3], int normalCount) {
  const std::size_t total = static_cast<std::size_t>(dims[0] * dims[1] * dims[2]);
  cellStart_.assign(total + 1, 0);
  const int n = static_cast<int>(cellOf_.size());
  for (int i = 0; i < n; ++i) {
    if (cellOf_[i] < 0) continue;
    const std::int64_t* k = &coords_[3 * static_cast<std::size_t>(i)];
    cellOf_[i] = static_cast<int>((k[0] + 1) + dims[0] * ((k[1] + 1) + dims[1] * (k[2] + 1)));
    ++cellStart_[cellOf_[i]];
  }
  // Ends by prefix sums, then filled from the top down: starts, and ids increasing in a cell.
  for (std::size_t c = 1; c <= total; ++c) cellStart_[c] += cellStart_[c - 1];
  bodiesByCell_.resize(normalCount);
  for (int i = n - 1; i >= 0; --i)
    if (cellOf_[i] >= 0) bodiesByCell_[--cellStart_[cellOf_[i]]] = i;
}

void GridBroadphase::buildHashed(int normalCount) {
  std::size_t size = 16;
  while (size < 2 * static_cast<std::size_t>(normalCount)) size *= 2;
  table_.assign(size, Cell{0, 0, 0, -1, 0});
  const int n = static_cast<int>(cellOf_.size());
  for (int i = 0; i < n; ++i) {
    if (cellOf_[i] < 0) continue;
    const std::int64_t* k = &coords_[3 * static_cast<std::size_t>(i)];
    cellOf_[i] = findOrAddCell(k[0], k[1], k[2]);
    ++table_[cellOf_[i]].count;
  }
  // Counting sort of the normal bodies by cell; within a cell in increasing id.
  int next = 0;
  for (Cell& c : table_) {
    if (c.first < 0) continue;
    c.first = next;
    next += c.count;
    c.count = 0;
  }
  bodiesByCell_.resize(normalCount);
  for (int i = 0; i < n; ++i) {
    if (cellOf_[i] < 0) continue;
    Cell& c = table_[cellOf_[i]];
    bodiesByCell_[c.first + c.count++] = i;
  }
}

}  // namespace scatter
