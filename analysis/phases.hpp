// Segregation and the late-stage phase of a run (paper, Fig. 3a):
//   like-neighbour order  Phi = (f_like - f_rand) / (1 - f_rand), f_like = fraction of touching
//     pairs (r < factor (R_i + R_j)) of equal species, f_rand = sum_s N_s (N_s - 1) / (N (N - 1))
//     its value for a random labelling of one size (0 mixed, 1 fully segregated; a random
//     packing of two sizes reads below 0: Fig. 3's glassy starts −0.08 to −0.11);
//   stripe contrast  C = sqrt(max(0, var_x c(x) - noise) / (cbar (1 - cbar))) with c(x) the
//     heavy fraction across y and noise the variance a random mixture of the same grains gives;
//   band contrast  B, the same across y: c in layers ≈ band_cell high between the walls (each the
//     heavy share of the grain area whose centres lie in it), so bands parallel to the drive
//     (Fig. 1a's start) read B ≈ 1 and a mixture, or stripes across x, B ≈ 0;
//   glassy = blocked in the starting configuration (the paper: "the system is blocked in its
//     starting disordered configuration"): the rms non-affine displacement of the large species
//     from the first frame to the last stays below blocked_displacement diameters (mobility.hpp);
//     a state that coarsens, however slowly, has moved its grains into stripes and is not glassy;
//   crystal = g(r) of the large species, normalised by its local density, has a peak at sqrt(3) D
//     (structure.hpp); every other state that is not blocked is fluid, its peaks at D and 2D
//     reported beside the label (the paper's dilute corner, which it draws as fluid, has no
//     resolved 2D peak);
//   lambda = the period of the stripes from the late-window spectrum less its noise floor
//     (stripe_wavelength.hpp).
// Whether Phi is still drifting over the last third (|slope| > drift_sigmas * its standard error
// and |slope| * duration > drift_noise_factor * the scatter about the line) is reported as
// `stationary`; it does not decide the label.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "analysis/mobility.hpp"
#include "analysis/spectrum.hpp"
#include "analysis/stripe_wavelength.hpp"
#include "analysis/structure.hpp"
#include "particles/configuration.hpp"

namespace granmix {

struct PhaseParams {
  int heavy_species = 0;                 // species whose stripes are measured
  int crystal_species = 0;               // species whose g(r) decides fluid / crystal (paper: large)
  double kernel_width = 1.0;             // cm, 1D kernel of the stripe profile
  double cell = 0.5;                     // cm, profile grid spacing
  double neighbour_factor = 1.2;         // touching pairs: r < factor (R_i + R_j)
  double final_fraction = 0.1;           // the final state averages the last fraction of frames (>= 1)
  double contrast_min = 0.35;            // stripes need C >= contrast_min (bands B >= it) ...
  double segregation_min = 0.2;          // ... and Phi >= segregation_min
  double band_cell = 2.0;                // cm, layer height of the band profile across y
  double gr_r_max = 5.0, gr_bin = 0.05;  // cm
  double gr_local_radius = 2.0;          // cm, g(r) normalised by the density within it (0: tray-wide)
  double gr_min_prominence = 0.1;
  double blocked_displacement = 1.0;  // glassy below this rms displacement, in diameters
  double lambda_window = 0.25;        // lambda from the last fraction of the run's duration
  int lambda_shuffles = 4;            // labellings per frame for lambda's noise floor
  double lambda_false_alarm = 0.01;   // chance that a random mixture reports a lambda
  double psi6_cutoff = 1.3;           // in units of D
  double drift_window = 1.0 / 3.0;    // last fraction of the run tested for drift
  double drift_sigmas = 3.0;
  double drift_noise_factor = 1.0;
  int drift_min_frames = 6;  // fewer frames in the window: stationarity not tested
};

struct SegregationMeasure {
  double like_fraction = 0.0, random_like_fraction = 0.0;
  double order = 0.0;                           // Phi
  int pairs = 0;                                // touching pairs counted
  double contrast_raw = 0.0;                    // sqrt(var c / (cbar (1 - cbar))), noise included
  double contrast = 0.0;                        // C, noise removed
  double band_contrast = 0.0;                   // B, noise removed
  double lambda_peak = 0.0, lambda_mean = 0.0;  // cm, from the stripe spectrum (0 if flat)
  bool lambda_ok = false;
};
SegregationMeasure segregation(const Configuration& config, const PhaseParams& params);

struct StationarityResult {
  bool tested = false;  // enough frames in the window
  bool stationary = true;
  double slope = 0.0, slope_err = 0.0;  // per s
  double drift = 0.0;                   // |slope| * window duration
  double noise = 0.0;                   // rms scatter about the fitted line
  double t_begin = 0.0, t_end = 0.0;
};
StationarityResult stationarity(const std::vector<double>& t, const std::vector<double>& value,
                                const PhaseParams& params);

struct PhaseResult {
  // blocked (glassy) needs two frames or more; with one, mobility is not tested
  // The paper's "mixed-fluid", "stripes-fluid", "stripes-crystal", "glassy"; and states outside
  // its diagram, reported rather than forced into it: "bands-fluid" / "bands-crystal" (Phi >=
  // segregation_min and B >= contrast_min, not in stripes across x: the bands parallel to the
  // drive of the initial state of Fig. 1a), "clusters-fluid" / "clusters-crystal" (Phi >=
  // segregation_min, like grains touching more often than at random, but neither stripes nor
  // bands) and "mixed-crystal". Stripes take precedence over bands where both contrasts pass.
  std::string label;
  bool stripes = false, crystal = false;
  bool blocked = false, mobility_tested = false;
  SegregationMeasure final_state;  // averaged over the final frames
  StationarityResult drift;        // of Phi
  Mobility mobility;               // of the crystal species from the first frame
  StripeWavelength wavelength;     // over the late window
  StructureResult structure;       // from g(r) of the crystal species over the final frames
  RadialDistribution gr;
  Psi6 psi6;                                   // averaged over the final frames
  std::vector<double> times, order, contrast;  // per frame
};

// frames in time order (throws std::invalid_argument if empty or out of order).
PhaseResult classify_run(const std::vector<Configuration>& frames, const PhaseParams& params);

// The numbers behind a label as (name, value) pairs in a fixed order, for summary.json:
// segregation_order, segregation_order_initial, like_fraction, random_like_fraction, contrast,
// contrast_raw, band_contrast, lambda_moment (only when a peak is found; lambda and its frame error are the
// analysis summary's headline entries, app/report/module_report.cpp),
// lambda_frames, lambda_signal_to_noise, lambda_threshold, lambda_peak and lambda_mean of the
// final frames on the grid (only when defined), stripes, crystal, blocked, mobility_tested
// (0/1), displacement_rms (cm), displacement_in_diameters, peak_at_D, peak_at_sqrt3D, peak_at_2D
// (0/1), psi6_local, psi6_global, drift_tested, stationary (0/1), drift_slope, drift_slope_err,
// drift, drift_noise.
std::vector<std::pair<std::string, double>> phase_numbers(const PhaseResult& phase);

}  // namespace granmix
