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
#include "compare/model_parameters.hpp"
#include "continuum/extract.hpp"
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
  std::size_t first = 0;                      // index of the window's first frame
  int mode = 1;                               // the compared mode m
  std::string mode_rule;                      // how m was chosen (compare.mode, or the largest mean |h_m|)
  bool mode_at_cap = false;                   // m was chosen automatically and is the last one analysed
  std::vector<double> times;                  // s, the frame times in the window
  Curve total, mode_amplitude;                // cm: (max h - min h)/2 and |h_m| at those times
  std::vector<Curve> modes;                   // cm: |h_m'| for m' = 1 … analysis.modes at those times
  InterfaceCurve initial;                     // the first frame's interface, Y relative to mean_h
  double mean_h = 0;                          // cm, mean height of that interface
  std::vector<MeasuredInterface> interfaces;  // of the frames in the window
  double period = 0;                          // s, the drive period (0: no drive)
};

// Measures the DEM's amplitudes in the window; throws CompareWindowError when it holds fewer
// than 3 frames. dem_analysis is the analysis of all `frames` (its amplitudes per frame);
// period the drive period (s, 0: none). The compared mode is compare.mode, else the mode with
// the largest mean |h_m| over the window's frames after its first drive period (a mean over
// frames, stabler than the extreme of fitted growth rates).
DemAmplitudes measure_dem_amplitudes(const std::vector<Configuration>& frames,
                                     const AnalysisResult& dem_analysis, const AnalysisParams& aparams,
                                     const CompareParams& cp, double period = 0);

// The model's δ, c (and the frames' U) measured on the window's frames (model_parameters.hpp):
// the normal velocity in a band of 2 kernel widths around the interface, the profile over
// ±0.4 Ly (the walls excluded).
MeasuredParameters measure_dem_parameters(const std::vector<Configuration>& frames, const DemAmplitudes& dem,
                                          const AnalysisParams& aparams);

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

// The model under one shear: "predicted" (every parameter measured, nothing fitted), or the
// fitted c under the "measured" or "prescribed" shear.
struct CompareVariant {
  std::string name;
  ShearProtocol shear;
  ModelCurves curves;
  double c = 0, delta = 0;  // cm/s, cm: the parameters it ran with
  // |h_m| of the model against the DEM's over the window: RMS difference (cm) and that divided
  // by the DEM's mean |h_m| there; NaN: no overlap (reported as such, never printed).
  double rms_cm = 0, rms_rel = 0;
  double scored_until = 0;  // s, the model curve's last time within the window (it may stop early)
  int mode = 0;             // the mode m it ran at and was scored on (a fitted k: the scan's)
};

struct DemModelComparison {
  double k = 0;              // 1/cm, k = 2 pi m / Lx of the compared mode (before any fit of k)
  double dem_mean_mode = 0;  // cm, the DEM's mean |h_m| over the window
  MeasuredParameters measured;
  bool predicted = false;       // the prediction ran (c and δ measured)
  std::string prediction_note;  // why not, or what was taken from the case instead
  CompareFit fit;
  std::vector<CompareVariant> variants;  // the prediction first, when it ran
};

// The modes other than the compared one that a variant ran at and was scored on (a fitted k's),
// each once, in the variants' order.
std::vector<int> other_scored_modes(const DemModelComparison& c, int compared_mode);

// Runs the comparison: the model from dem.initial (shifted in X so that its mode m is in phase
// with v_Y = c sin(kX), the configuration that the in-phase rate c measures) in its periodic box
// (the tray's length), base_model's other parameters. First the prediction: Δv(t) = `measured`
// (the DEM's half-jump), δ and c from `params`, k = 2 pi m / Lx. Then, when cp asks, the fit of
// c (and δ, k) on |h_m| after the window's first drive period, run under the shears cp.shear
// asks for. Writes amplitudes.csv, fit.csv, (fitting k) k_scan.csv and parameters.csv into
// out_dir.
DemModelComparison compare_dem_model(const DemAmplitudes& dem, const MeasuredParameters& params,
                                     const ModelParams& base_model, const ShearProtocol& prescribed,
                                     const ShearProtocol& measured, const CompareParams& cp,
                                     const AnalysisParams& aparams, const std::string& out_dir);

}  // namespace granmix
