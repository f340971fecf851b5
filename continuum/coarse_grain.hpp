// Coarse-grained concentration fields from a DEM Configuration: area densities
//   rho_s(r) = sum_{i in s} pi R_i^2 W(r - r_i),  W = 2D Gaussian of standard deviation w,
// periodic in x, mirrored at the walls y = 0, Ly (so no area leaks out), and the heavy fraction
// c(r) = rho_heavy / (rho_heavy + rho_other). Where no grain is near (rho < empty_density) c = 0.5.
#pragma once
#include <vector>

#include "particles/configuration.hpp"

namespace granmix {

// A field on an nx x ny grid of cells of size (Lx/nx) x (Ly/ny); values at cell centres
// ((ix + 1/2) Lx/nx, (iy + 1/2) Ly/ny), row-major index iy * nx + ix.
struct ConcentrationField {
  double Lx = 0.0, Ly = 0.0;  // cm
  int nx = 0, ny = 0;
  double time = 0.0;                   // s, copied from the configuration
  std::vector<double> heavy_fraction;  // dimensionless in [0, 1]; 0.5 where empty
  std::vector<double> density;         // total area fraction (grain area per tray area)
  std::vector<double> heavy_density;   // area fraction of the heavy species
  double dx() const { return Lx / nx; }
  double dy() const { return Ly / ny; }
  double x_at(int ix) const { return (ix + 0.5) * dx(); }
  double y_at(int iy) const { return (iy + 0.5) * dy(); }
  double c(int ix, int iy) const { return heavy_fraction[static_cast<std::size_t>(iy) * nx + ix]; }
};

// Area density below which a cell counts as empty and gets heavy fraction 0.5 (undecided).
inline constexpr double empty_density = 1e-3;

// kernel_width: Gaussian standard deviation w in cm (about one grain); cell: target cell size in
// cm (the grid uses nx = round(Lx / cell), ny = round(Ly / cell), at least 1). Grains further
// than 4 w from a cell centre are not counted (weight < 4e-4 of the peak). Throws
// std::invalid_argument for non-positive sizes or an out-of-range species.
ConcentrationField coarse_grain(const Configuration& config, int heavy_species, double kernel_width,
                                double cell);

// The stripe profile c(x): heavy fraction averaged over y, weighted by the total density,
//   c(x) = sum_y rho_heavy(x, y) / sum_y rho(x, y)   (0.5 for an empty column).
std::vector<double> stripe_profile(const ConcentrationField& field);

// The same profile computed directly from the grains with the y-integrated (1D Gaussian) kernel,
// c(x_j) = sum_i a_i s_i g(x_j - x_i) / sum_i a_i g(x_j - x_i), together with, per column, the
// variance c(1 - c) * sum w^2 / (sum w)^2 that a random mixture of the same grains would give
// (binomial noise of the weighted mean). Used to tell stripes from counting noise.
struct StripeProfile {
  double Lx = 0.0;
  std::vector<double> x, c;       // cm, fraction
  std::vector<double> noise_var;  // expected variance of c(x_j) for a random mixture
  double mean_fraction = 0.5;     // heavy area / total area of the whole tray
};
StripeProfile stripe_profile(const Configuration& config, int heavy_species, double kernel_width, int nx);

}  // namespace granmix
