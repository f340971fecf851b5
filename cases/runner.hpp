// The case runner: runs the modules a case asks for, in order DEM → analysis → model → compare,
// into one report folder, then writes report.md and summary.json (last). Sweeps run their points
// as child processes of this program, one per core, each in points/<index>/.
#pragma once
#include <string>
#include <vector>

#include "analysis/analyze_run.hpp"
#include "cases/case_spec.hpp"
#include "cases/compare.hpp"
#include "interface/interface_curve.hpp"
#include "interface/model_params.hpp"

namespace granmix {

struct RunOptions {
  std::string out_dir;                 // -o
  std::vector<std::string> overrides;  // --set, as given (passed on to sweep points)
  int threads = 0;                     // --threads; 0 = default
  bool resume = false, force = false, quiet = false;
  bool sweep_point = false;            // this process runs one point of a sweep
  std::string shard;                   // --shard i/n
  std::string self_exe;                // path of this program, for sweep children
};

// Returns the exit code (0 ok, 1 a run failed). Throws schema::InputError for bad input.
int run_case(const CaseSpec& spec, const RunOptions& options);

// The model run from `initial` (time initial.time) sampled at `times` (increasing, the first
// >= initial.time): total amplitude (max Y - min Y)/2 and the amplitude of mode m of Y(X)
// (analysis normalisation), as used by [compare]. ok = false (with stop_reason) if it failed.
struct ModelCurves {
  bool ok = false;
  std::string stop_reason;
  Curve total, mode;
  std::vector<InterfaceCurve> snapshots;
};
ModelCurves model_curves(ModelParams mp, const InterfaceCurve& initial, const std::vector<double>& times, int m,
                         const AnalysisParams& aparams);

// Least-squares fit of the model's c and/or delta so that its total amplitude matches
// total_amplitude at `times` (cm).
ParameterFit fit_model(const ModelParams& mp, const InterfaceCurve& initial, const std::vector<double>& times,
                       const std::vector<double>& total_amplitude, bool fit_c, bool fit_delta, int m,
                       const AnalysisParams& aparams);

// "Fit" of k = 2πm/L: k is a mode of the periodic box, so it is scanned over the modes
// m_lo … m_hi (c and/or delta fitted at each), and the mode with the smallest residual RMS wins.
struct ModeScan {
  int best_mode = 0;                 // 0 when no mode could be fitted
  ParameterFit best;                 // the fit at best_mode
  std::vector<int> modes;            // scanned modes
  std::vector<double> rms;           // residual RMS (cm) per scanned mode; NaN where the fit failed
};
ModeScan scan_model_mode(const ModelParams& mp, const InterfaceCurve& initial, const std::vector<double>& times,
                         const std::vector<double>& total_amplitude, bool fit_c, bool fit_delta, int m_lo,
                         int m_hi, const AnalysisParams& aparams);

// Merges sweep folders (whole sweeps or shards) into one sweep summary in out_dir.
int gather_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir, bool quiet);

}  // namespace granmix
