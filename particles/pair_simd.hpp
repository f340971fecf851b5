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

}  // namespace granmix
#endif
