// The hand-written AVX-512 contact law gives the generic loop's trajectory bit for bit, for
// monodisperse species (radii from the species-pair tables) and for the Fig. 3 scenes'
// polydisperse small grains (each grain's own radius). The reference workload's kernels are also
// compared through dem_bench's state hash (tests/CMakeLists.txt); that workload is monodisperse.
#include <catch2/catch.hpp>
#include <set>

#include "dem_test_util.hpp"
#include "particles/initial_state.hpp"

using namespace granmix;
using namespace granmix::test;

namespace {

bool cpu_has_avx512() {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512dq");
#else
  return false;
#endif
}

// Runs p from start for `steps` with the given distance-test kernel; returns the final state and
// the kernels that ran.
std::pair<Configuration, std::string> run_with(DemParams p, const Configuration& start, PairKernel kernel,
                                               std::int64_t steps, double& contacts_per_grain) {
  p.execution.pair_kernel = kernel;
  Simulation s(p, start);
  s.advance(steps);
  contacts_per_grain = static_cast<double>(s.contacts()) / static_cast<double>(s.size());
  return {s.configuration(), s.kernels()};
}

// The dense driven strip (φ = 0.78) for 3000 steps from one start, portable loops against the
// fastest kernels; both runs must have many contacts, or the contact law was hardly exercised.
void check_same_trajectory(const DemParams& p) {
  const Configuration start = make_initial_configuration(p);
  double c_fast = 0, c_portable = 0;
  const auto [fast, fast_kernels] = run_with(p, start, PairKernel::fastest, 3000, c_fast);
  const auto [portable, portable_kernels] = run_with(p, start, PairKernel::portable, 3000, c_portable);
  CHECK(portable_kernels == "portable/generic");
  if (cpu_has_avx512())
    CHECK(fast_kernels == "avx512/avx512");
  else
    WARN("this CPU has no AVX-512: the hand-written contact law is not compared (" << fast_kernels << ")");
  // The driven strip at φ = 0.78 keeps about 0.5 contacts per grain; 0.2 leaves a wide margin
  // and still means thousands of contact evaluations per step.
  CHECK(c_fast > 0.2);
  CHECK(c_fast == c_portable);
  CHECK(same_state(fast, portable));
}

}  // namespace

TEST_CASE("the AVX-512 contact law and the generic loop: one trajectory, monodisperse species", "[kernels]") {
  check_same_trajectory(paper_driven_strip(30));
}

TEST_CASE("the AVX-512 contact law and the generic loop: one trajectory, polydisperse small grains",
          "[kernels]") {
  DemParams p = paper_driven_strip(30);
  with_paper_small_grains(p);  // 17 % polydispersity; masses stay the species' (the default)
  const Configuration start = make_initial_configuration(p);
  REQUIRE(std::set<double>(start.radius.begin(), start.radius.end()).size() > 100);
  check_same_trajectory(p);
}
