// The model started from a measured interface and sampled at the DEM's frame times, and the
// least-squares fits of its c, delta and k = 2 pi m / L to a DEM amplitude curve.
#pragma once
#include <string>
#include <vector>

#include "analysis/analyze_run.hpp"
#include "compare/curves.hpp"
#include "interface/interface_curve.hpp"
#include "interface/model_params.hpp"

namespace granmix {

// The model run from `initial` (time initial.time) sampled at `times` (increasing, the first
// >= initial.time): total amplitude (max Y - min Y)/2 and the amplitude of mode m of Y(X)
// (analysis normalisation), as used by [compare]. ok = false (with stop_reason) if it failed.
struct ModelCurves {
  bool ok = false;
  std::string stop_reason;
  Curve total, mode;
  std::vector<InterfaceCurve> snapshots;
};
ModelCurves model_curves(ModelParams mp, const InterfaceCurve& initial, const std::vector<double>& times,
                         int m, const AnalysisParams& aparams);

// Least-squares fit of the model's c and/or delta so that its amplitude matches `amplitude` at
// `times` (cm): the total amplitude (max − min)/2, or with on_mode the amplitude |h_m| of mode m.
ParameterFit fit_model(const ModelParams& mp, const InterfaceCurve& initial, const std::vector<double>& times,
                       const std::vector<double>& amplitude, bool fit_c, bool fit_delta, int m,
                       const AnalysisParams& aparams, bool on_mode = false);

// "Fit" of k = 2πm/L: k is a mode of the periodic box, so it is scanned over the modes
// m_lo … m_hi (c and/or delta fitted at each), and the mode with the smallest residual RMS wins.
// `initial` is the measured interface: each scanned mode starts from it aligned to that mode
// (alignment.hpp).
struct ModeScan {
  int best_mode = 0;        // 0 when no mode could be fitted
  ParameterFit best;        // the fit at best_mode
  std::vector<int> modes;   // scanned modes
  std::vector<double> rms;  // residual RMS (cm) per scanned mode; NaN where the fit failed
};
ModeScan scan_model_mode(const ModelParams& mp, const InterfaceCurve& initial,
                         const std::vector<double>& times, const std::vector<double>& total_amplitude,
                         bool fit_c, bool fit_delta, int m_lo, int m_hi, const AnalysisParams& aparams);

}  // namespace granmix
