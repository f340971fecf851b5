// The vectorisable Philox2x32-10 in particles/philox.hpp must be the Random123 algorithm
// (known-answer comparison against r123::Philox2x32), and its uniforms must be centred.
#include <Random123/philox.h>

#include <catch2/catch.hpp>

#include "particles/philox.hpp"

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
