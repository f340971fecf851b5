// Philox2x32-10 for a block of grains, hand-vectorised: one call gives the two 32-bit words of
// every grain id[0..n) for the same (counter high word, key). The words are those of
// Philox2x32::generate (the Random123 algorithm) bit for bit; only the speed depends on the CPU.
#pragma once
#include <cstddef>
#include <cstdint>

namespace granmix {

// w0[i], w1[i] = Philox2x32-10((id[i], c1), key). The variant (AVX-512, AVX2, SSE2, scalar) is
// chosen once at run time from the CPU; all give the same words.
void philox_block(const std::int32_t* id, std::size_t n, std::uint32_t c1, std::uint32_t key,
                  std::uint32_t* w0, std::uint32_t* w1);

// The name of the variant philox_block uses on this CPU ("avx512", "avx2", "sse2" or "scalar").
const char* philox_block_variant();

// One named variant, for the tests; nullptr where this CPU or build cannot run it.
using PhiloxBlockFn = void (*)(const std::int32_t*, std::size_t, std::uint32_t, std::uint32_t, std::uint32_t*,
                               std::uint32_t*);
PhiloxBlockFn philox_block_named(const char* variant);

}  // namespace granmix
