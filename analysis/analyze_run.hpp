// The analysis of a run: per frame the coarse-grained heavy fraction, the interface h(x, t) and
// its mode amplitudes |h_m|(t) (spectrum.hpp), the stripe profile c(x, t) with lambda and
// contrast; per mode the growth rate sigma_m from log|h_m| = a + sigma t (growth_fit.hpp); the
// final stripe spectrum, g(r) and the phase label (phases.hpp). Writes the CSV files under
// analysis/ and returns the same numbers for plots and summary.json.
#pragma once
#include <string>
#include <vector>

#include "analysis/growth_fit.hpp"
#include "analysis/phases.hpp"
#include "analysis/spectrum.hpp"
#include "particles/configuration.hpp"

namespace granmix {

struct AnalysisParams {
  int heavy_species = 0;        // species index whose fraction is coarse-grained
  bool heavy_below = true;      // heavy grains start at y = 0
  int modes = 8;                // M, modes m = 1..M of h(x)
  double kernel_width = 1.0;    // cm, Gaussian standard deviation of the coarse-graining
  double cell = 0.5;            // cm, grid cell
  std::string window = "auto";  // "auto" or "given" (then t0, t1)
  double t0 = 0.0, t1 = 0.0;    // s, the given fit window
  double fit_tolerance = 0.1;   // max |log residual| in the automatic window
  int fit_min_points = 6;
  double fit_min_rise = 1.0;  // the window must grow by at least e^fit_min_rise
  double gr_r_max = 5.0;      // cm
  double gr_bin = 0.05;       // cm
  int gr_species = 0;         // species of g(r), psi6 and the crystal criterion
  int curve_points = 256;     // uniform samples for model curves (analyze_curves)
  // The species order the indices above refer to (the case's). When given, every frame must name
  // its species in this order (analyze_frames refuses one that does not, instead of analysing the
  // wrong species); empty: the frames' own order is trusted.
  std::vector<std::string> species_names;
  // Thresholds of the phase classification; its species, kernel, cell and g(r) fields are
  // overwritten from the fields above by analyze_frames.
  PhaseParams phase;
};

struct StripeRow {
  double t = 0.0;
  bool ok = false;  // false when c(x) is flat or within counting noise (C = 0): no wavelength
  double lambda_peak = 0.0, lambda_mean = 0.0, contrast = 0.0;
};

struct AnalysisResult {
  int modes = 0;
  double L = 0.0;                               // cm, period of h(x)
  std::vector<double> times;                    // s, one per frame / curve
  std::vector<std::vector<double>> amplitudes;  // [frame][m - 1], cm
  std::vector<GrowthFit> fits;                  // one per mode, fits[m - 1].mode == m
  // Whole-series descriptions of each mode (all samples): logistic growth to a plateau and
  // linear growth, index m - 1; check .ok before use.
  std::vector<LogisticFit> logistic;
  std::vector<LinearGrowthFit> linear;
  int dominant_mode = 0;  // fastest-growing fitted mode, 0 if none fitted
  bool dominant_ok = false;
  double dominant_k = 0.0, dominant_wavelength = 0.0, dominant_sigma = 0.0, dominant_sigma_err = 0.0;
  int final_largest_mode = 0;      // largest |h_m| in the last frame
  double noise_floor = 0.0;        // cm, shuffled_mode_floor of the first frame's interface heights
  std::vector<StripeRow> stripes;  // per frame
  std::vector<double> spectrum_k, spectrum_S;                // final stripe spectrum
  std::vector<double> gr_r, gr_g;                            // over the final frames
  std::vector<double> final_x, final_h, final_mixing_width;  // last interface (cm)
  std::vector<int> final_crossings;
  bool has_phase = false;
  PhaseResult phase;
  std::vector<std::string> files;  // paths written
};

// frames in time order, same tray; out_dir exists. Writes modes.csv (t, m1..mM), growth.csv
// (mode, k, sigma, sigma_err, r2, t_begin, t_end, points, ok; numbers left empty for a failed
// fit), stripes.csv (t, lambda_peak, lambda_mean, contrast; lambdas empty where the contrast is 0),
// spectrum_final.csv (k, S), gr.csv (r, g, g_err) and interface_final.csv (x, h, mixing_width,
// crossings), growth_models.csv (per mode the logistic K, A0, sigma and the linear a, b with
// their errors over the whole series), wavelength.csv (mode, k, S, S_floor: the late-window
// stripe spectrum and its shuffled floor) and mobility.csv (t, displacement_rms of the crystal
// species), each through AtomicFile. out_dir = "" writes nothing.
AnalysisResult analyze_frames(const std::vector<Configuration>& frames, const AnalysisParams& params,
                              const std::string& out_dir);

// The same mode analysis for model interfaces: curve s at time t[s] given as heights h[s] at
// abscissae x[s] (any order, period L; resampled onto params.curve_points uniform points, so a
// curve that folds over in x is not meaningful here). Writes <prefix>modes.csv,
// <prefix>growth.csv and <prefix>growth_models.csv when out_dir is not empty.
AnalysisResult analyze_curves(const std::vector<double>& t, const std::vector<std::vector<double>>& x,
                              const std::vector<std::vector<double>>& h, double L,
                              const AnalysisParams& params, const std::string& out_dir,
                              const std::string& prefix = "model_");

// Growth fits of amplitudes[frame][m - 1] per mode with the window rule of params.
// With noise_floor > 0 (cm) a mode's window starts above 3 × the floor and a mode that never
// gets there reports "no growth measured" (fit_exponential_above_floor).
std::vector<GrowthFit> fit_modes(const std::vector<double>& t,
                                 const std::vector<std::vector<double>>& amplitudes, double L,
                                 const AnalysisParams& params, double noise_floor = 0.0);

}  // namespace granmix
