// Initial states of the tray: `segregated` (one band per species stacked in y, band heights in
// proportion to each species' grain area so all bands have the same packing), `mixed` (species at
// random on one lattice) and `file`. Grains start on a hexagonal lattice with jitter; overlaps are
// then removed by iterated pairwise push-apart, FIRE where it stalls, and swaps of sizes within
// polydisperse species where the random packing is jammed, until none exceeds 0.5 % (0.75 % after
// swaps) of the smaller diameter, or refused above p.init_max_overlap.
#pragma once
#include <cstdint>
#include <random>
#include <vector>

#include "particles/configuration.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

// Diameters (cm) of one species: Gaussian with relative standard deviation `polydispersity`,
// redrawn outside [min_relative_diameter, max_relative_diameter]·D (i.e. ±3σ, and ≥ 0.1 D).
double draw_diameter(const SpeciesParams& s, std::mt19937_64& rng);

// The configuration in p.init_file in the case's tray (p.tray's Lx, Ly), checked: every centre
// within the walls and no pair overlapping by more than half the smaller diameter. Throws
// FormatError naming the file and the grains.
Configuration read_initial_file(const DemParams& p);

// Builds the initial configuration of p (init = segregated | mixed | file), velocities zero.
// Throws std::invalid_argument when the packing cannot be reached (total φ too high).
Configuration make_initial_configuration(const DemParams& p);

// Largest overlap δ_ij / min(D_i, D_j) over all pairs (and walls, δ relative to D), O(N) cell list.
double max_relative_overlap(const Configuration& c);

// The pair with the largest δ_ij / min(D_i, D_j) (i < j; relative = 0 and i = j = -1 when no
// pair overlaps). Walls are not counted.
struct WorstOverlap {
  int i = -1, j = -1;
  double relative = 0;
};
WorstOverlap deepest_pair_overlap(const Configuration& c);

// Pushes overlapping grains apart (and away from the walls) until the largest relative overlap is
// below tol; returns the overlap reached. Periodic in x.
double relax_overlaps(Configuration& c, double tol, int max_iterations = 20000);

// FIRE minimisation of the soft-disk overlap energy until the largest relative overlap is below tol
// (or max_steps); returns the overlap reached. Periodic in x, walls at y = 0, Ly.
double minimise_overlaps(Configuration& c, double tol, int max_steps = 200000);

// Zero-temperature swap moves: exchanges the radii (and masses) of pairs of grains of one species
// where that lowers the soft-disk overlap energy; each overlapping grain tries `partners` random
// partners. Positions and the species' set of sizes are unchanged. Returns the number of swaps.
int swap_diameters(Configuration& c, std::uint64_t seed, int partners);

}  // namespace granmix
