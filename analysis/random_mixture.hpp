// A random mixture of a frame's own grains: the same places, each grain's species, radius and mass
// taken together to a random one of them: the reference of the stripe spectrum's noise floor
// (stripe_wavelength.hpp). A species' grains keep their sizes, so the heavy area fraction is the
// frame's; shuffling the labels alone gives the heavy grains the light ones' sizes in a two-size
// mixture (Fig. 3's), a heavy area fraction near the number fraction and a floor ≈ 11 % low.
#pragma once
#include <cstdint>

#include "particles/configuration.hpp"

namespace granmix {

// Permutes (species, radius, mass) among the grains of c in place. Fisher-Yates with a 64-bit
// Mersenne twister, whose output the standard fixes (unlike std::shuffle's use of it), so a
// re-analysis draws the same mixtures.
void shuffle_grains(Configuration& c, std::uint64_t seed);

}  // namespace granmix
