// How far one species has moved from its start: the non-affine displacement of its grains,
//   u_i(t) = [r_i(t) - r_i(t0)] - <r_j(t) - r_j(t0)>_species,
// the species' own mean displacement removed (the whole species sways with the tray, which moves
// no grain from its neighbours). x is unwrapped by summing the minimum-image steps between
// consecutive frames, which is exact while no grain moves more than Lx/2 between two frames.
// rms(t) = sqrt(<|u_i(t)|^2>) in cm. A run whose rms stays below about a diameter is blocked in
// its starting configuration: the paper's "glassy" state (phases.hpp).
#pragma once
#include <vector>

#include "particles/configuration.hpp"

namespace granmix {

struct Mobility {
  std::vector<double> times;  // s, one per frame
  std::vector<double> rms;    // cm, sqrt(<|u_i|^2>) from the first frame
  double diameter = 0.0;      // cm, mean diameter of the species
  int grains = 0;
  double final_rms() const { return rms.empty() ? 0.0 : rms.back(); }
  // rms displacement at the last frame in diameters (0 with no grains)
  double final_in_diameters() const { return diameter > 0.0 ? final_rms() / diameter : 0.0; }
};

// frames of one run in time order, the same grains in the same order in each (as frames.xyz
// stores them); the species of each grain is read from the first frame. species < 0 means all
// grains. Throws std::invalid_argument when the frames hold different numbers of grains.
Mobility species_mobility(const std::vector<Configuration>& frames, int species);

}  // namespace granmix
