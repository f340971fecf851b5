#include "analysis/random_mixture.hpp"

#include <random>
#include <utility>

namespace granmix {

void shuffle_grains(Configuration& c, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const bool masses = c.mass.size() == c.species.size();
  for (std::size_t i = c.species.size(); i > 1; --i) {
    const std::size_t j = rng() % i;
    std::swap(c.species[i - 1], c.species[j]);
    std::swap(c.radius[i - 1], c.radius[j]);
    if (masses) std::swap(c.mass[i - 1], c.mass[j]);
  }
}

}  // namespace granmix
