// DEM against model: the DEM's interface amplitudes over the comparison window, the model
// started from the first frame's measured interface, the fit of its parameters to the DEM's
// early growth, and the model run with the fitted parameters under each shear (measured Δv(t)
// of the DEM, prescribed by the tray). Plain values in and out; the only files written are the
// comparison's CSVs (amplitudes.csv, fit.csv, k_scan.csv) in the folder given.
#pragma once
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/analyze_run.hpp"
#include "compare/compare_params.hpp"
#include "compare/curves.hpp"
#include "compare/model_fit.hpp"
#include "continuum/shear_protocol.hpp"
#include "interface/interface_curve.hpp"
#include "interface/model_params.hpp"
#include "particles/configuration.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

// The comparison window holds fewer than 3 DEM frames (an input error of the case).
struct CompareWindowError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// The DEM's side of the comparison, measured on its frames inside compare.window.
struct DemAmplitudes {
  std::size_t first = 0;        // index of the window's first frame
  int mode = 1;                 // the compared mode m
  bool mode_at_cap = false;     // m is the DEM's dominant mode and the last one analysed
  std::vector<double> times;    // s, the frame times in the window
  Curve total, mode_amplitude;  // cm: (max h - min h)/2 and |h_m| at those times
  InterfaceCurve initial;       // the first frame's interface, Y relative to mean_h
  double mean_h = 0;            // cm, mean height of that interface
};

// Measures the DEM's amplitudes in the window; throws CompareWindowError when it holds fewer
// than 3 frames. dem_analysis is the analysis of all `frames` (its amplitudes per frame).
DemAmplitudes measure_dem_amplitudes(const std::vector<Configuration>& frames,
                                     const AnalysisResult& dem_analysis, const AnalysisParams& aparams,
                                     const CompareParams& cp);

// The prescribed drive when [model.shear] does not give one: the paper's choices, from the tray.
ShearProtocol prescribed_shear(const DemParams& p);

// The fit of the model's c and/or delta (and k, scanned over modes) to the DEM's early growth.
struct CompareFit {
  bool attempted = false;  // a fit was asked and its window holds at least 3 frames
  bool ok = false;
  std::string message;            // why it failed or was not attempted
  std::string shear;              // the variant whose shear the fit used
  double t_begin = 0, t_end = 0;  // s, the fit window's first and last frame times
  bool fit_c = false, fit_delta = false, fit_k = false;
  double c = 0, c_err = 0, delta = 0, delta_err = 0, rms_cm = 0;
  // fit_k: the scanned modes, their k and residual RMS (NaN where the fit failed) and the best.
  std::vector<int> scan_modes;
  std::vector<double> scan_k, scan_rms;
  int k_mode = 0;  // 0 when no mode could be fitted
  double k = 0, k_err = 0;
};

// The model with the fitted parameters under one shear.
struct CompareVariant {
  std::string name;  // "measured" or "prescribed"
  ShearProtocol shear;
  ModelCurves curves;
  double rms_total = 0, rms_mode = 0;  // normalised curves against the DEM's; NaN: no overlap
};

struct DemModelComparison {
  double k = 0;                         // 1/cm, k = 2 pi m / Lx of the compared mode (before any fit of k)
  Curve dem_total_norm, dem_mode_norm;  // the DEM's curves normalised over the window
  CompareFit fit;
  std::vector<CompareVariant> variants;
};

// Runs the comparison: the model from dem.initial in its periodic box (the tray's length),
// base_model's other parameters, the fit and the variants that cp.shear asks for. Writes
// amplitudes.csv, fit.csv and (fitting k) k_scan.csv into out_dir.
DemModelComparison compare_dem_model(const DemAmplitudes& dem, const ModelParams& base_model,
                                     const ShearProtocol& prescribed, const ShearProtocol& measured,
                                     const CompareParams& cp, const AnalysisParams& aparams,
                                     const std::string& out_dir);

}  // namespace granmix
