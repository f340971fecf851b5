// The vectorisable Philox2x32-10 in particles/philox.hpp must be the Random123 algorithm
// (known-answer comparison against r123::Philox2x32), and its uniforms must be centred.
#include <Random123/philox.h>

#include <catch2/catch.hpp>
#include <vector>

#include "particles/philox.hpp"
#include "particles/philox_block.hpp"

using namespace granmix;

TEST_CASE("Philox2x32-10 matches Random123", "[rng]") {
  r123::Philox2x32 ref;
  for (std::uint32_t a : {0u, 1u, 12345u, 0xFFFFFFFFu})
    for (std::uint32_t b : {0u, 7u, 0xDEADBEEFu})
      for (std::uint32_t k : {0u, 0x9E3779B9u, 42u}) {
        r123::Philox2x32::ctr_type c = {{a, b}};
        r123::Philox2x32::key_type key = {{k}};
        const auto want = ref(c, key);
        std::uint32_t o0, o1;
        Philox2x32::generate(a, b, k, o0, o1);
        CHECK(o0 == want[0]);
        CHECK(o1 == want[1]);
      }
}

TEST_CASE("centred uniforms have mean 0 and variance 1/12", "[rng]") {
  double s1 = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    std::uint32_t o0, o1;
    Philox2x32::generate(static_cast<std::uint32_t>(i), 3, 99, o0, o1);
    const double u = centred_uniform(o0);
    CHECK((u >= -0.5 && u < 0.5));
    s1 += u;
    s2 += u * u;
  }
  // Sampling errors: σ_mean = √(1/12/n) ≈ 6.5e-4, σ_var ≈ 0.3/√n/… ≈ 1.5e-4; 5σ bounds.
  CHECK(std::abs(s1 / n) < 3.5e-3);
  CHECK(std::abs(s2 / n - 1.0 / 12) < 1e-3);
}

// The hand-vectorised block generator must give Philox2x32::generate's words bit for bit in every
// variant this CPU runs, including the scalar tail of a block whose length is no multiple of the
// vector width (1, 7, 33, 517 grains), for ids that use the top bit and for any counter and key.
TEST_CASE("philox_block equals Philox2x32::generate in every variant", "[rng]") {
  std::vector<std::int32_t> id(517);
  for (std::size_t i = 0; i < id.size(); ++i)
    id[i] = static_cast<std::int32_t>(static_cast<std::uint32_t>(i) * 2654435761u);  // spread, some negative
  int variants = 0;
  for (const char* v : {"scalar", "sse2", "avx2", "avx512"}) {
    const PhiloxBlockFn fn = philox_block_named(v);
    if (!fn) continue;
    ++variants;
    for (std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{33}, id.size()})
      for (std::uint32_t c1 : {0u, 5u, 0xFFFFFFFFu})
        for (std::uint32_t key : {0u, 0x12345678u}) {
          std::vector<std::uint32_t> w0(n + 1, 0xAAAAAAAAu), w1(n + 1, 0xAAAAAAAAu);
          fn(id.data(), n, c1, key, w0.data(), w1.data());
          std::size_t bad = 0;
          for (std::size_t i = 0; i < n; ++i) {
            std::uint32_t o0, o1;
            Philox2x32::generate(static_cast<std::uint32_t>(id[i]), c1, key, o0, o1);
            bad += (w0[i] != o0) + (w1[i] != o1);
          }
          INFO("variant " << v << ", n = " << n << ", c1 = " << c1 << ", key = " << key);
          CHECK(bad == 0);
          CHECK(w0[n] == 0xAAAAAAAAu);  // nothing written past the block
          CHECK(w1[n] == 0xAAAAAAAAu);
        }
  }
#if defined(__x86_64__)
  CHECK(variants >= 2);  // the scalar reference and at least SSE2, which every x86-64 runs
#endif
  CHECK(philox_block_named(philox_block_variant()) != nullptr);  // the one in use was compared
}
