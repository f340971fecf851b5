// The word tables of the DEM's choices (particles/dem_params.hpp, particles/execution_options.hpp):
// every enumerator has one word, every word reads back as its enumerator, and an unknown word's
// error lists the table.
#include <catch2/catch.hpp>
#include <set>
#include <string>

#include "particles/dem_params.hpp"

using namespace granmix;

namespace {
template <class E, std::size_t N>
void check_round_trip(const WordTable<E, N>& table) {
  std::set<std::string> seen;
  for (const auto& row : table) {
    INFO(row.word);
    CHECK(seen.insert(row.word).second);  // words are distinct
    CHECK(find_word(table, row.word) == row.value);
    CHECK(std::string(word_of(table, row.value)) == row.word);
  }
  CHECK_FALSE(find_word(table, "none of these").has_value());
}
}  // namespace

TEST_CASE("the choices' word tables read back what they print", "[params]") {
  check_round_trip(kInitialStateWords);
  check_round_trip(kNoiseDistributionWords);
  check_round_trip(kIntegratorWords);
  check_round_trip(kPairKernelWords);
  check_round_trip(kSkewModeWords);
  CHECK(to_string(InitialState::file) == "file");
  CHECK(to_string(NoiseDistribution::gaussian) == "gaussian");
  CHECK(to_string(Integrator::ou_split) == "ou_split");
}

TEST_CASE("an unknown word's error names the setting and every word", "[params]") {
  CHECK_THROWS_WITH(parse_word(kIntegratorWords, "euler", "integrator"),
                    Catch::Equals("integrator 'euler': expected ou_split or verlet"));
  CHECK_THROWS_WITH(parse_word(kInitialStateWords, "", "init"),
                    Catch::Equals("init '': expected segregated, mixed or file"));
  CHECK(parse_word(kNoiseDistributionWords, "gaussian", "noise") == NoiseDistribution::gaussian);
}
