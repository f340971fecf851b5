// Philox2x32-10 (Salmon et al., SC'11; the Random123 algorithm), written out so that a loop over
// particles vectorises: each round is one 32×32→64 multiply. Counter = (particle id, step low 32
// bits), key = a hash of (seed, step high 32 bits): a stream per grain and step, any thread order.
#pragma once
#include <cstdint>

namespace granmix {

struct Philox2x32 {
  static constexpr std::uint32_t kM = 0xD256D193u;
  static constexpr std::uint32_t kW = 0x9E3779B9u;
  // Returns the two 32-bit outputs of Philox2x32 with 10 rounds.
  static inline void generate(std::uint32_t c0, std::uint32_t c1, std::uint32_t key, std::uint32_t& o0,
                              std::uint32_t& o1) {
    for (int r = 0; r < 10; ++r) {
      const std::uint64_t p = static_cast<std::uint64_t>(kM) * c0;
      const std::uint32_t hi = static_cast<std::uint32_t>(p >> 32);
      const std::uint32_t lo = static_cast<std::uint32_t>(p);
      c0 = hi ^ key ^ c1;
      c1 = lo;
      key += kW;
    }
    o0 = c0;
    o1 = c1;
  }
  // Key for a step: SplitMix64 of (seed, high bits of the step), folded to 32 bits.
  static inline std::uint32_t step_key(std::uint64_t seed, std::uint64_t step) {
    std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + (step >> 32) + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<std::uint32_t>(z ^ (z >> 32));
  }
};

// A 32-bit random word as a uniform number in (−1/2, 1/2), symmetric about 0 (variance 1/12).
inline double centred_uniform(std::uint32_t u) {
  return (static_cast<double>(static_cast<std::int32_t>(u)) + 0.5) * (1.0 / 4294967296.0);
}
// A 32-bit random word as a uniform number in (0, 1].
inline double open_uniform(std::uint32_t u) { return (static_cast<double>(u) + 1.0) * (1.0 / 4294967296.0); }

}  // namespace granmix
