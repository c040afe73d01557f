// Lanes of doubles for the batch forms of the hierarchy's tests (geometry/prefilter_batch.cpp,
// core/near_pairs.cpp): GCC's vector extensions, two doubles in an SSE2 register (the x86-64
// baseline), four in an AVX2 one, eight in an AVX-512 one. The build has no -march: code
// that uses the wider lanes lives in functions with target("avx2") or target("avx512f"),
// called only where the CPU has them, and these always-inline helpers take on the target of
// the function they are inlined into. Include from .cpp files only.
//
// Every helper does the IEEE operation the scalar code does (no FMA: the build has
// -ffp-contract=off), so a lane's results are the scalar test's, bit for bit.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)

#include <immintrin.h>  // declares the AVX builtins for the target("avx2") callers

#include <cstdint>
#include <cstring>

namespace scatter::lanes {

// (Four lanes on the baseline, as register pairs, ran out of registers: slower than one pair
// at a time.)
using Lanes2 = double __attribute__((vector_size(16)));
using Lanes4 = double __attribute__((vector_size(32)));
using Lanes8 = double __attribute__((vector_size(64)));  // AVX-512F
template <class Lanes>
using BitsOf = decltype(Lanes{} < Lanes{});  // the lanes as integers, for bit operations
template <class Lanes>
constexpr int kLaneCount = sizeof(Lanes) / sizeof(double);

#define SCATTER_LANES_INLINE __attribute__((always_inline)) inline
// Lanes pass by value only between always-inline functions, never across a call, so the
// baseline's and AVX2's different conventions for passing them never meet.
#pragma GCC diagnostic ignored "-Wpsabi"

// The comparisons: on two and four lanes a vector of lanes all ones (true) or all zeros; on
// eight, a bit per lane (AVX-512's mask register), since GCC 12 makes eight-lane comparisons
// with a vector result into scalar ones. Predicates 1 and 2 are the ordered, signalling < and
// <= that the vector operators compile to, so NaN compares false either way.
template <class Lanes>
SCATTER_LANES_INLINE BitsOf<Lanes> lessEqual(Lanes a, Lanes b) {
  return a <= b;
}
template <class Lanes>
SCATTER_LANES_INLINE BitsOf<Lanes> less(Lanes a, Lanes b) {
  return a < b;
}
SCATTER_LANES_INLINE unsigned lessEqual(Lanes8 a, Lanes8 b) {
  return __builtin_ia32_cmppd512_mask(a, b, 2, 0xff, 4);
}
SCATTER_LANES_INLINE unsigned less(Lanes8 a, Lanes8 b) {
  return __builtin_ia32_cmppd512_mask(a, b, 1, 0xff, 4);
}
template <class Lanes>
using MaskOf = decltype(less(Lanes{}, Lanes{}));

template <class Lanes>
SCATTER_LANES_INLINE Lanes load(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// |x| as std::abs gives it: the sign bit cleared (also for -0 and NaN).
template <class Lanes>
SCATTER_LANES_INLINE Lanes magnitude(Lanes x) {
  using Mask = BitsOf<Lanes>;
  const Lanes negativeZero = Lanes{} * -1.0;
  return reinterpret_cast<Lanes>(reinterpret_cast<Mask>(x) & ~reinterpret_cast<Mask>(negativeZero));
}

// Each lane's verdict as bit k of an integer (four lanes).
SCATTER_LANES_INLINE unsigned signBits(MaskOf<Lanes4> verdict) {
  return static_cast<unsigned>(__builtin_ia32_movmskpd256(reinterpret_cast<Lanes4>(verdict)));
}

// Each lane's verdict as a byte 0 or 1, one store for all lanes: the lanes' sign bits
// (movemask), then bit k moved to byte k by one multiply (x86 is little-endian). (Narrowing
// the lanes to bytes one by one took ~17 instructions of a ~150-instruction step.)
SCATTER_LANES_INLINE void storeVerdicts(MaskOf<Lanes2> verdict, unsigned char* pass) {
  const unsigned bits =
      static_cast<unsigned>(__builtin_ia32_movmskpd(reinterpret_cast<Lanes2>(verdict)));
  const std::uint16_t bytes = static_cast<std::uint16_t>((bits * 0x81u) & 0x0101u);
  std::memcpy(pass, &bytes, sizeof bytes);
}
// (GCC's builtins, not the intrinsics: an intrinsic's target would not inline into the lane
// templates, which get AVX2 only where batchAvx2 inlines them.)
SCATTER_LANES_INLINE void storeVerdicts(MaskOf<Lanes4> verdict, unsigned char* pass) {
  const unsigned bits =
      static_cast<unsigned>(__builtin_ia32_movmskpd256(reinterpret_cast<Lanes4>(verdict)));
  const std::uint32_t bytes = (bits * 0x00204081u) & 0x01010101u;
  std::memcpy(pass, &bytes, sizeof bytes);
}

// Eight lanes: the mask's bits four at a time, as above (one multiply for eight bits would
// carry between bytes).
SCATTER_LANES_INLINE void storeVerdicts(MaskOf<Lanes8> verdict, unsigned char* pass) {
  const std::uint32_t low = ((verdict & 0xfu) * 0x00204081u) & 0x01010101u;
  const std::uint32_t high = (((verdict >> 4) & 0xfu) * 0x00204081u) & 0x01010101u;
  std::memcpy(pass, &low, sizeof low);
  std::memcpy(pass + 4, &high, sizeof high);
}

}  // namespace scatter::lanes

#endif
