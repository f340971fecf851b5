// Text forms of the execution options and their environment-variable overrides.
#include "particles/execution_options.hpp"

#include <cstdio>
#include <stdexcept>

namespace granmix {

PairKernel parse_pair_kernel(const std::string& word) {
  return word.empty() ? PairKernel::fastest : parse_word(kPairKernelWords, word, "pair kernel");
}

SkewMode parse_skew_mode(const std::string& word) {
  return word.empty() ? SkewMode::automatic : parse_word(kSkewModeWords, word, "time-skewed blocks");
}

namespace {
const char* const kShapeRanges =
    "expected G,W,L (cell columns per slab ≥ 1, slabs per tile ≥ 1, steps per block 2 ≤ L ≤ 256)";
bool shape_ok(const SkewShape& s) { return s.columns >= 1 && s.width >= 1 && s.steps >= 2 && s.steps <= 256; }
}  // namespace

SkewShape parse_skew_shape(const std::string& text) {
  SkewShape s;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d%c", &s.columns, &s.width, &s.steps, &tail) != 3 || !shape_ok(s))
    throw std::invalid_argument("time-skewed block shape '" + text + "': " + kShapeRanges);
  return s;
}

int parse_extra_refilters(const std::string& text) {
  int every = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d%c", &every, &tail) != 1 || every < 1)
    throw std::invalid_argument("extra refilters '" + text + "': expected a whole number of steps ≥ 1");
  return every;
}

std::string to_string(PairKernel k) { return word_of(kPairKernelWords, k); }

std::string to_string(SkewMode m) { return word_of(kSkewModeWords, m); }

std::string to_string(const SkewShape& s) {
  return std::to_string(s.columns) + "," + std::to_string(s.width) + "," + std::to_string(s.steps);
}

void validate(const ExecutionOptions& o) {
  if (!shape_ok(o.skew_shape))
    throw std::invalid_argument("time-skewed block shape " + to_string(o.skew_shape) + ": " + kShapeRanges);
  if (o.extra_refilters < 0)
    throw std::invalid_argument("extra refilters " + std::to_string(o.extra_refilters) +
                                ": expected 0 (none) or a whole number of steps ≥ 1");
}

void apply_environment(ExecutionOptions& o, const EnvironmentLookup& lookup) {
  const auto with_name = [](const char* name, auto&& parse) {
    try {
      parse();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(name) + ": " + e.what());
    }
  };
  if (const char* v = lookup("GRANMIX_PAIR_KERNEL"))
    with_name("GRANMIX_PAIR_KERNEL", [&] { o.pair_kernel = parse_pair_kernel(v); });
  if (const char* v = lookup("GRANMIX_SKEW")) with_name("GRANMIX_SKEW", [&] { o.skew = parse_skew_mode(v); });
  if (const char* v = lookup("GRANMIX_SKEW_SHAPE"))
    with_name("GRANMIX_SKEW_SHAPE", [&] { o.skew_shape = parse_skew_shape(v); });
  if (const char* v = lookup("GRANMIX_EXTRA_REFILTERS"))
    with_name("GRANMIX_EXTRA_REFILTERS", [&] { o.extra_refilters = parse_extra_refilters(v); });
}

}  // namespace granmix
