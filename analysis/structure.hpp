// Structure of one species in the tray. The radial distribution function, periodic in x,
//   g(r) = sum_i sum_{j != i} delta(r - r_ij) / (2 pi r f(r, y_i)) / sum_i rho_i,
// where f(r, y) = 1 - [acos(min(1, y/r)) + acos(min(1, (Ly - y)/r))] / pi is the fraction of the
// circle of radius r about a grain at height y that lies between the walls (so an ideal gas gives
// g = 1 up to the walls), and rho_i the density of the species around grain i: (N - 1) / A for the
// whole tray, or, with a local radius R, the count of the species' other grains within R of i
// over the part of that disc between the walls. The local form keeps g -> 1 inside a stripe of
// the species, where the tray-wide density would inflate g by the inverse of the area share the
// stripes cover. Also: the peaks of g; the paper's criterion (after Reis et al.): fluid = peaks
// at D and 2D, crystal = a new peak at sqrt(3) D; and the hexatic order
// psi6_i = (1/n_i) sum_j exp(6 i theta_ij) over neighbours closer than a cutoff.
#pragma once
#include <vector>

#include "particles/configuration.hpp"

namespace granmix {

struct RadialDistribution {
  std::vector<double> r;      // cm, bin centres
  std::vector<double> g;      // dimensionless
  std::vector<double> g_err;  // Poisson error of each bin, g / sqrt(unordered pair count)
  double bin = 0.0;           // cm
  double diameter = 0.0;      // cm, mean diameter of the species
  int frames = 0;
};

// Accumulates g(r) over frames (same species, r_max and bin throughout).
class RdfAccumulator {
 public:
  // species < 0 means all grains. local_radius (cm) > 0 normalises by the local density within
  // that radius, 0 by the tray-wide density. The norm sums the counts over all grains (not the
  // ratios), so it is unbiased for a uniform species whatever the radius; in stripes it is exact
  // for grains further than the radius from a stripe's edge. Throws std::invalid_argument for
  // bad sizes.
  RdfAccumulator(int species, double r_max, double bin, double local_radius = 0.0);
  void add(const Configuration& config);  // throws if r_max > Lx / 2
  RadialDistribution result() const;

 private:
  int species_;
  double r_max_, bin_, local_radius_;
  std::vector<double> weighted_, counts_;
  double norm_ = 0.0, diameter_sum_ = 0.0;
  long long grains_ = 0;
  int frames_ = 0;
};

RadialDistribution radial_distribution(const Configuration& config, int species, double r_max, double bin,
                                       double local_radius = 0.0);

struct Peak {
  double r = 0.0, height = 0.0, prominence = 0.0;
};
// Local maxima of g (after a running mean over +-0.05 D) whose local prominence (height above
// the higher of its two bounding dips, each searched up to 0.3 D away) exceeds min_prominence and z times the
// combined counting error of the peak and its dip.
std::vector<Peak> find_peaks(const RadialDistribution& rdf, double min_prominence = 0.1, double z = 3.0);

struct Psi6 {
  double local = 0.0;             // mean over grains of |psi6_i|, counting grains with < 4 neighbours as 0
  double global = 0.0;            // |mean over grains with >= 4 neighbours of psi6_i| (one-domain order)
  double ordered_fraction = 0.0;  // fraction of grains with >= 4 neighbours and |psi6_i| > 0.7
};
// Neighbours: same species, r < cutoff * D (D = the species' mean diameter; cutoff ~ 1.2-1.3,
// between the first shell at D and the sqrt(3) D shell).
Psi6 hexatic_order(const Configuration& config, int species, double cutoff = 1.3);

struct StructureResult {
  bool crystal = false;
  bool peak_at_D = false, peak_at_2D = false, peak_at_sqrt3D = false;
  double diameter = 0.0;
  std::vector<Peak> peaks;
};
// Peaks are matched to D, sqrt(3) D and 2D within +-window * D (default 0.1 D; the sqrt(3) D
// and 2D windows do not overlap). crystal = a peak at sqrt(3) D.
StructureResult classify_structure(const RadialDistribution& rdf, double min_prominence = 0.1,
                                   double window = 0.1);

}  // namespace granmix
