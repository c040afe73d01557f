#include "geometry/chain_contact.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "geometry/contact_average.h"
#include "geometry/sphere_pair_contact.h"
#include "geometry/tolerances.h"

namespace scatter {
namespace {


// A's spheres seen from B's axis, relative to B's c.g. (relative first: positions far from 0
// keep their digits). Sphere k of A is at v_k = d + x_k a_A with d = R_A - R_B [8]; along B's
// axis t_k = v_k.a_B = t0 + x_k c, across it w_k = v_k - t_k a_B = p0 + x_k n' with
// n' = a_A - c a_B [5]. Spheres k and l touch iff (x_l - t_k)^2 + |w_k|^2 <= (rho_k + rho_l)^2.
struct AxialFrame {
  double t0, c;            // t_k = t0 + x_k c
  double p0x, p0y, p0z;    // w_k = p0 + x_k n'
  double npx, npy, npz;
  double grow;             // 1 + kBoundingInflation: every cull compares with inflated sums
  double reachB;           // B's largest sphere radius, inflated
  double bLo, bHi;         // B's first and last sphere centres
};

// Pass 1 over m <= kBlock of A's spheres (x, radius): stores t_k and |w_k|^2 and returns the
// bit mask of those that can reach one of B's spheres (radially within rho_k + max rho_B of
// B's axis, axially within that of B's first to last centre). Branch-free; SSE2 (the x86-64
// baseline) does two spheres at a time, because -O2's very-cheap vectoriser leaves a loop
// with a run-time trip count scalar. The SIMD and scalar lanes do the same IEEE operations in
// the same order, so both paths give the same bits.
constexpr int kBlock = 64;

inline std::uint64_t placeOnAxis(const AxialFrame& f, const double* x, const double* radius,
                                 int m, double* t, double* radial2) {
  std::uint64_t reachable = 0;
  int j = 0;
#if defined(__SSE2__)
  const __m128d t0 = _mm_set1_pd(f.t0), c = _mm_set1_pd(f.c);
  const __m128d p0x = _mm_set1_pd(f.p0x), p0y = _mm_set1_pd(f.p0y), p0z = _mm_set1_pd(f.p0z);
  const __m128d npx = _mm_set1_pd(f.npx), npy = _mm_set1_pd(f.npy), npz = _mm_set1_pd(f.npz);
  const __m128d grow = _mm_set1_pd(f.grow), reachB = _mm_set1_pd(f.reachB);
  const __m128d bLo = _mm_set1_pd(f.bLo), bHi = _mm_set1_pd(f.bHi);
  for (; j + 2 <= m; j += 2) {
    const __m128d xj = _mm_loadu_pd(x + j);
    const __m128d tj = _mm_add_pd(t0, _mm_mul_pd(xj, c));
    const __m128d wx = _mm_add_pd(p0x, _mm_mul_pd(xj, npx));
    const __m128d wy = _mm_add_pd(p0y, _mm_mul_pd(xj, npy));
    const __m128d wz = _mm_add_pd(p0z, _mm_mul_pd(xj, npz));
    const __m128d r2 =
        _mm_add_pd(_mm_add_pd(_mm_mul_pd(wx, wx), _mm_mul_pd(wy, wy)), _mm_mul_pd(wz, wz));
    const __m128d reach = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(radius + j), grow), reachB);
    _mm_storeu_pd(t + j, tj);
    _mm_storeu_pd(radial2 + j, r2);
    const __m128d in = _mm_and_pd(_mm_and_pd(_mm_cmple_pd(r2, _mm_mul_pd(reach, reach)),
                                             _mm_cmpge_pd(_mm_add_pd(tj, reach), bLo)),
                                  _mm_cmple_pd(_mm_sub_pd(tj, reach), bHi));
    reachable |= static_cast<std::uint64_t>(_mm_movemask_pd(in)) << j;
  }
#endif
  for (; j < m; ++j) {
    const double xj = x[j];
    const double tj = f.t0 + xj * f.c;
    const double wx = f.p0x + xj * f.npx, wy = f.p0y + xj * f.npy, wz = f.p0z + xj * f.npz;
    const double r2 = wx * wx + wy * wy + wz * wz;
    const double reach = radius[j] * f.grow + f.reachB;
    t[j] = tj;
    radial2[j] = r2;
    const bool in = (r2 <= reach * reach) & (tj + reach >= f.bLo) & (tj - reach <= f.bHi);
    reachable |= static_cast<std::uint64_t>(in) << j;
  }
  return reachable;
}

// Pass 2 for one of A's spheres (t_k, |w_k|^2, inflated radius): the bit mask of B's spheres
// (x, radius; m <= kBlock of them) it may touch. Branch-free as above.
inline std::uint64_t nearSpheres(const double* x, const double* radius, int m, double tk,
                                 double r2, double radiusKGrown, double grow) {
  std::uint64_t near = 0;
  int i = 0;
#if defined(__SSE2__)
  const __m128d t = _mm_set1_pd(tk), rr = _mm_set1_pd(r2), rk = _mm_set1_pd(radiusKGrown),
                g = _mm_set1_pd(grow);
  for (; i + 2 <= m; i += 2) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(x + i), t);
    const __m128d sum = _mm_add_pd(rk, _mm_mul_pd(_mm_loadu_pd(radius + i), g));
    const __m128d in = _mm_cmple_pd(_mm_add_pd(_mm_mul_pd(dx, dx), rr), _mm_mul_pd(sum, sum));
    near |= static_cast<std::uint64_t>(_mm_movemask_pd(in)) << i;
  }
#endif
  for (; i < m; ++i) {
    const double dx = x[i] - tk;
    const double sum = radiusKGrown + radius[i] * grow;
    near |= static_cast<std::uint64_t>(dx * dx + r2 <= sum * sum) << i;
  }
  return near;
}

// Above this many spheres in B, the run of B's spheres that sphere k can reach is found by
// binary search before pass 2, which bounds the work for long chains. Up to it (the
// benchmark's 12-sphere chains, bench/element_bench.cpp) pass 2 runs over all of B, a few
// SSE2 steps with no data-dependent branch; the crossover has not been measured.
constexpr int kWindowSearchAbove = 16;

}  // namespace

Vec3 chainFallbackNormal(const Vec3& originA, const Vec3& originB, double scale) {
  const Vec3 d = originA - originB;
  const double length = d.norm();
  if (length > tolerance::kCoincidentCenters * scale) return d / length;
  return Vec3::UnitZ();
}

// A's spheres k are visited in ascending order and, for each, B's spheres l in ascending
// order: the order of chainContactAllPairs, so the touching pairs are summed in the same order
// and the average (and the deepest pair's tie-break) come out bit for bit the same. The culls
// only decide which pairs reach spherePairContact, and they are conservative: the axial frame
// rounds differently from the inertial centres the decision uses, so every cull compares
// with sums inflated by kBoundingInflation (the prefilters' own margin, far above the few
// ulps at stake). The decision is spherePairContact's, on the same centres as the all-pairs
// loop.
std::optional<ElementContact> chainContact(const ChainPlacement& a, const ChainPlacement& b) {
  const SphereChain& ca = *a.chain;
  const SphereChain& cb = *b.chain;
  if (ca.size() == 1 && cb.size() == 1) return singleSpheresContact(a, b);
  const double* xa = ca.x.data();
  const double* ra = ca.radius.data();
  const double* xb = cb.x.data();
  const double* rb = cb.radius.data();
  const int na = ca.size();
  const int nb = cb.size();

  const Vec3 d = a.origin - b.origin;
  AxialFrame f;
  f.t0 = d.dot(b.axis);
  f.c = a.axis.dot(b.axis);
  f.p0x = d.x() - f.t0 * b.axis.x();
  f.p0y = d.y() - f.t0 * b.axis.y();
  f.p0z = d.z() - f.t0 * b.axis.z();
  f.npx = a.axis.x() - f.c * b.axis.x();
  f.npy = a.axis.y() - f.c * b.axis.y();
  f.npz = a.axis.z() - f.c * b.axis.z();
  f.grow = 1.0 + tolerance::kBoundingInflation;
  f.reachB = cb.maxRadius * f.grow;
  f.bLo = xb[0];
  f.bHi = xb[nb - 1];

  chain_detail::LazyFallback fallback{a.origin, b.origin, chain_detail::lengthScale(a, b)};
  ContactAverage average;
  double t[kBlock], radial2[kBlock];
  for (int base = 0; base < na; base += kBlock) {
    std::uint64_t reachable =
        placeOnAxis(f, xa + base, ra + base, std::min(kBlock, na - base), t, radial2);
    while (reachable != 0) {
      const int j = std::countr_zero(reachable);
      reachable &= reachable - 1;
      const int k = base + j;
      const double tk = t[j], r2 = radial2[j];
      const double radiusKGrown = ra[k] * f.grow;
      int lBegin = 0, lEnd = nb;
      if (nb > kWindowSearchAbove) {  // B is sorted by x: only |x_l - t_k| <= reach can touch
        const double reach = radiusKGrown + f.reachB;
        lBegin = static_cast<int>(std::lower_bound(xb, xb + nb, tk - reach) - xb);
        lEnd = static_cast<int>(std::upper_bound(xb + lBegin, xb + nb, tk + reach) - xb);
      }
      for (int lBase = lBegin; lBase < lEnd; lBase += kBlock) {
        std::uint64_t near = nearSpheres(xb + lBase, rb + lBase, std::min(kBlock, lEnd - lBase),
                                         tk, r2, radiusKGrown, f.grow);
        while (near != 0) {
          const int l = lBase + std::countr_zero(near);
          near &= near - 1;
          const Vec3 centerA = d + xa[k] * a.axis;  // relative to B's c.g.
          const Vec3 centerB = xb[l] * b.axis;
          const SpherePairContact pair =
              spherePairContact(centerA, ra[k], centerB, rb[l],
                                fallback.get(centerA - centerB, ra[k] + rb[l]));
          if (pair.touching) average.add(pair.point, pair.normal, pair.depth);
        }
      }
    }
  }
  return average.finish(b.origin);
}

std::optional<ElementContact> chainContactAllPairs(const ChainPlacement& a,
                                                   const ChainPlacement& b) {
  const Vec3 fallback = chainFallbackNormal(a.origin, b.origin, chain_detail::lengthScale(a, b));
  const Vec3 d = a.origin - b.origin;  // centres relative to B's c.g., as in chainContact
  ContactAverage average;
  for (int k = 0; k < a.chain->size(); ++k) {
    for (int l = 0; l < b.chain->size(); ++l) {
      const SpherePairContact c = spherePairContact(d + a.chain->x[k] * a.axis, a.chain->radius[k],
                                                    b.chain->x[l] * b.axis, b.chain->radius[l],
                                                    fallback);
      if (c.touching) average.add(c.point, c.normal, c.depth);
    }
  }
  return average.finish(b.origin);
}

}  // namespace scatter
