// How the DEM step loop runs, as opposed to what it computes: the distance-test kernel, the
// time-skewed blocks and a test hook. No choice here changes a trajectory (tests compare the
// state hashes); part of DemParams, filled from a case's [dem.execution] table and, for the
// command-line tools only, from the GRANMIX_* environment variables (apply_environment).
#pragma once
#include <functional>
#include <string>

#include "common/word_table.hpp"

namespace granmix {

// The distance test of the listed pairs: the fastest this CPU runs, or a forced one (a kernel the
// CPU lacks falls back to the portable loop). Every kernel gives the same results bit for bit.
enum class PairKernel { fastest, portable, avx2, avx512 };

// Time-skewed blocks (one thread, several steps per pass over cache-sized tiles; see
// particles/skew_blocks.cpp): from 5·10⁴ grains (automatic), always, or never.
enum class SkewMode { automatic, on, off };

// The words of these choices ([dem.execution] pair_kernel and time_skewed_blocks, GRANMIX_PAIR_KERNEL
// and GRANMIX_SKEW), one row each.
inline constexpr WordTable<PairKernel, 4> kPairKernelWords{{{"fastest", PairKernel::fastest},
                                                            {"portable", PairKernel::portable},
                                                            {"avx2", PairKernel::avx2},
                                                            {"avx512", PairKernel::avx512}}};
inline constexpr WordTable<SkewMode, 3> kSkewModeWords{
    {{"auto", SkewMode::automatic}, {"on", SkewMode::on}, {"off", SkewMode::off}}};

// The blocks' shape: cell columns per slab (G ≥ 1), slabs per tile (W ≥ 1), steps per block
// (2 ≤ L ≤ 256).
struct SkewShape {
  int columns = 8, width = 32, steps = 64;
  bool operator==(const SkewShape& o) const {
    return columns == o.columns && width == o.width && steps == o.steps;
  }
};

struct ExecutionOptions {
  PairKernel pair_kernel = PairKernel::fastest;
  SkewMode skew = SkewMode::automatic;
  SkewShape skew_shape;
  // A check that refilters change no result (tests, diagnostics): with N > 0 the plain loop also
  // refilters the list after every step st with (st + 1) % N = 0. 0: none.
  int extra_refilters = 0;
};

// Parsers of the settings' text forms (a word of the tables above, "" meaning the default;
// "G,W,L"; a whole number ≥ 1). They throw std::invalid_argument naming what is expected.
PairKernel parse_pair_kernel(const std::string& word);
SkewMode parse_skew_mode(const std::string& word);
SkewShape parse_skew_shape(const std::string& text);
int parse_extra_refilters(const std::string& text);
std::string to_string(PairKernel k);
std::string to_string(SkewMode m);
std::string to_string(const SkewShape& s);
// Throws std::invalid_argument for a shape or refilter period outside the ranges above.
void validate(const ExecutionOptions& o);

// Overrides the options from GRANMIX_PAIR_KERNEL, GRANMIX_SKEW, GRANMIX_SKEW_SHAPE and
// GRANMIX_EXTRA_REFILTERS as `lookup` reports them (null: unset). The library never reads the
// environment itself: a command-line tool passes std::getenv. Errors name the variable.
using EnvironmentLookup = std::function<const char*(const char*)>;
void apply_environment(ExecutionOptions& o, const EnvironmentLookup& lookup);

}  // namespace granmix
