// Why by hand: GCC vectorises Philox2x32::generate over grains, but keeps the words in 32-bit
// lanes and reshuffles them around every 32×32→64 multiply (measured: 5.5 ns per grain in the
// AVX2 clone, 4.2 ns in SSE2, against ≈ 1 ns of arithmetic). Here each grain's (c0, c1) sit in
// the low halves of 64-bit lanes, where pmuludq reads its 32-bit operand and leaves the 64-bit
// product in place: per round one multiply, one shift (hi), two xors; lo is the product itself,
// whose high half is never read (pmuludq ignores it, the output keeps the low 32 bits).
// Measured on this project's Zen 4 VM, 5120 grains: AVX-512 0.52–0.57 ns per grain, AVX2
// 1.35 ns, SSE2 2.8 ns.
#include "particles/philox_block.hpp"

#include <cstring>

#include "particles/philox.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define GRANMIX_X86 1
#endif

namespace granmix {

namespace {

void block_scalar(const std::int32_t* id, std::size_t n, std::uint32_t c1, std::uint32_t key,
                  std::uint32_t* w0, std::uint32_t* w1) {
  for (std::size_t i = 0; i < n; ++i)
    Philox2x32::generate(static_cast<std::uint32_t>(id[i]), c1, key, w0[i], w1[i]);
}

#ifdef GRANMIX_X86
constexpr int kRounds = 10;
// Independent vectors in flight per iteration: each round's multiply waits for the previous
// round, so several grains' chains are interleaved to fill the pipeline (measured best at 4).
constexpr int kLanes = 4;

void block_sse2(const std::int32_t* id, std::size_t n, std::uint32_t c1, std::uint32_t key, std::uint32_t* w0,
                std::uint32_t* w1) {
  const __m128i M = _mm_set1_epi64x(Philox2x32::kM), zero = _mm_setzero_si128();
  __m128i K[kRounds];
  for (int r = 0; r < kRounds; ++r)
    K[r] = _mm_set1_epi64x(static_cast<std::uint32_t>(key + r * Philox2x32::kW));
  const __m128i C1 = _mm_set1_epi64x(c1);
  constexpr std::size_t kStep = 2 * kLanes;
  std::size_t i = 0;
  for (; i + kStep <= n; i += kStep) {
    __m128i a[kLanes], b[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      a[l] = _mm_unpacklo_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(id + i + 2 * l)), zero);
      b[l] = C1;
    }
    for (int r = 0; r < kRounds; ++r)
      for (int l = 0; l < kLanes; ++l) {
        const __m128i p = _mm_mul_epu32(a[l], M);
        a[l] = _mm_xor_si128(_mm_xor_si128(_mm_srli_epi64(p, 32), b[l]), K[r]);
        b[l] = p;
      }
    for (int l = 0; l < kLanes; ++l) {  // low words of the two 64-bit lanes
      _mm_storel_epi64(reinterpret_cast<__m128i*>(w0 + i + 2 * l), _mm_shuffle_epi32(a[l], 0x08));
      _mm_storel_epi64(reinterpret_cast<__m128i*>(w1 + i + 2 * l), _mm_shuffle_epi32(b[l], 0x08));
    }
  }
  block_scalar(id + i, n - i, c1, key, w0 + i, w1 + i);
}

__attribute__((target("avx2"))) void block_avx2(const std::int32_t* id, std::size_t n, std::uint32_t c1,
                                                std::uint32_t key, std::uint32_t* w0, std::uint32_t* w1) {
  const __m256i M = _mm256_set1_epi64x(Philox2x32::kM);
  const __m256i low_words = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
  __m256i K[kRounds];
  for (int r = 0; r < kRounds; ++r)
    K[r] = _mm256_set1_epi64x(static_cast<std::uint32_t>(key + r * Philox2x32::kW));
  const __m256i C1 = _mm256_set1_epi64x(c1);
  constexpr std::size_t kStep = 4 * kLanes;
  std::size_t i = 0;
  for (; i + kStep <= n; i += kStep) {
    __m256i a[kLanes], b[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      a[l] = _mm256_cvtepu32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(id + i + 4 * l)));
      b[l] = C1;
    }
    for (int r = 0; r < kRounds; ++r)
      for (int l = 0; l < kLanes; ++l) {
        const __m256i p = _mm256_mul_epu32(a[l], M);
        a[l] = _mm256_xor_si256(_mm256_xor_si256(_mm256_srli_epi64(p, 32), b[l]), K[r]);
        b[l] = p;
      }
    for (int l = 0; l < kLanes; ++l) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(w0 + i + 4 * l),
                       _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(a[l], low_words)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(w1 + i + 4 * l),
                       _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(b[l], low_words)));
    }
  }
  block_scalar(id + i, n - i, c1, key, w0 + i, w1 + i);
}

// AVX-512 adds the three-way xor in one instruction (ternary logic 0x96 = a ^ b ^ c).
// GCC 12 warns that the "undefined" pass-through operand inside _mm512_cvtepu32_epi64 may be
// uninitialised; with no mask it is never read.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
__attribute__((target("avx512f"))) void block_avx512(const std::int32_t* id, std::size_t n, std::uint32_t c1,
                                                     std::uint32_t key, std::uint32_t* w0,
                                                     std::uint32_t* w1) {
  const __m512i M = _mm512_set1_epi64(Philox2x32::kM);
  __m512i K[kRounds];
  for (int r = 0; r < kRounds; ++r)
    K[r] = _mm512_set1_epi64(static_cast<std::uint32_t>(key + r * Philox2x32::kW));
  const __m512i C1 = _mm512_set1_epi64(c1);
  constexpr std::size_t kStep = 8 * kLanes;
  std::size_t i = 0;
  for (; i + kStep <= n; i += kStep) {
    __m512i a[kLanes], b[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      a[l] = _mm512_cvtepu32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(id + i + 8 * l)));
      b[l] = C1;
    }
    for (int r = 0; r < kRounds; ++r)
      for (int l = 0; l < kLanes; ++l) {
        const __m512i p = _mm512_mul_epu32(a[l], M);
        a[l] = _mm512_ternarylogic_epi64(_mm512_srli_epi64(p, 32), b[l], K[r], 0x96);
        b[l] = p;
      }
    for (int l = 0; l < kLanes; ++l) {  // vpmovqd: the low word of each 64-bit lane
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(w0 + i + 8 * l), _mm512_cvtepi64_epi32(a[l]));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(w1 + i + 8 * l), _mm512_cvtepi64_epi32(b[l]));
    }
  }
  block_scalar(id + i, n - i, c1, key, w0 + i, w1 + i);
}
#pragma GCC diagnostic pop
#endif

struct Variant {
  const char* name;
  PhiloxBlockFn fn;
};

Variant best_variant() {
#ifdef GRANMIX_X86
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return {"avx512", block_avx512};
  if (__builtin_cpu_supports("avx2")) return {"avx2", block_avx2};
  return {"sse2", block_sse2};
#else
  return {"scalar", block_scalar};
#endif
}

const Variant& chosen() {
  static const Variant v = best_variant();
  return v;
}

}  // namespace

void philox_block(const std::int32_t* id, std::size_t n, std::uint32_t c1, std::uint32_t key,
                  std::uint32_t* w0, std::uint32_t* w1) {
  chosen().fn(id, n, c1, key, w0, w1);
}

const char* philox_block_variant() { return chosen().name; }

PhiloxBlockFn philox_block_named(const char* variant) {
  if (std::strcmp(variant, "scalar") == 0) return block_scalar;
#ifdef GRANMIX_X86
  __builtin_cpu_init();
  if (std::strcmp(variant, "sse2") == 0) return block_sse2;
  if (std::strcmp(variant, "avx2") == 0) return __builtin_cpu_supports("avx2") ? block_avx2 : nullptr;
  if (std::strcmp(variant, "avx512") == 0) return __builtin_cpu_supports("avx512f") ? block_avx512 : nullptr;
#endif
  return nullptr;
}

}  // namespace granmix
