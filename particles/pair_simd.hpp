// What the hand-written pair kernels share (simulation.cpp's distance tests, neighbour_list.cpp's
// refilter). They are compiled in every GCC x86-64 build, -march=native included, and chosen at
// run time from the CPU. The SSE2-only twin of the tests (GRANMIX_NO_CLONES) leaves them out, so
// that it checks the portable loops.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(GRANMIX_NO_CLONES)
#define GRANMIX_X86_DISPATCH 1
#else
#define GRANMIX_X86_DISPATCH 0
#endif

#if GRANMIX_X86_DISPATCH
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace granmix {

// Four grains' (x, y) from the interleaved positions into one register, lanes (x, y) per pair
// (four 16-byte loads: hardware gathers ran slower here).
__attribute__((target("avx512f,avx512vl,avx512dq"), always_inline)) inline __m512d load4(
    const double* __restrict XY, const std::int32_t* __restrict P) {
  __m512d v = _mm512_castpd128_pd512(_mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(P[0])));
  v = _mm512_insertf64x2(v, _mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(P[1])), 1);
  v = _mm512_insertf64x2(v, _mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(P[2])), 2);
  return _mm512_insertf64x2(v, _mm_loadu_pd(XY + 2 * static_cast<std::ptrdiff_t>(P[3])), 3);
}

// Eight listed pairs' separations from the interleaved positions: dx = x_i − x_j + shift,
// dy = y_i − y_j and r² = dx² + dy², the portable loops' IEEE operations in their order (the
// distance test and the refilter keep the same pairs as those loops).
struct Separations8 {
  __m512d dx, dy, r2;
};
__attribute__((target("avx512f,avx512vl,avx512dq"), always_inline)) inline Separations8 separations8(
    const double* __restrict XY, const std::int32_t* __restrict I, const std::int32_t* __restrict J,
    __m512d shift) {
  const __m512i even = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14),
                odd = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
  const __m512d d0 = _mm512_sub_pd(load4(XY, I), load4(XY, J));          // pairs 0 … 3
  const __m512d d1 = _mm512_sub_pd(load4(XY, I + 4), load4(XY, J + 4));  // pairs 4 … 7
  const __m512d dx = _mm512_add_pd(_mm512_permutex2var_pd(d0, even, d1), shift);
  const __m512d dy = _mm512_permutex2var_pd(d0, odd, d1);
  return {dx, dy, _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy))};
}

}  // namespace granmix
#endif
