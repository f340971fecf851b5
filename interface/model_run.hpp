// One run of the kinematic interface model (paper Eq. 1): a periodic marker chain advected by
// v_X = Δv(t) tanh(Y/δ), v_Y = c sin(kX) with CVODE (or GSL), remeshed as it stretches; writes
// model/amplitude.csv and model/interface_t<time>.csv snapshots.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "interface/interface_curve.hpp"
#include "interface/material_curve.hpp"
#include "interface/model_params.hpp"

namespace granmix {

struct AmplitudeRow {
  double t = 0;               // s
  double amplitude = 0;       // cm, (max Y − min Y)/2
  double mode_amplitude = 0;  // cm, fundamental mode k = 2π/L
  double length = 0;          // cm
  long markers = 0;
  long steps = 0;      // integrator steps so far
  long rhs_evals = 0;  // right-hand-side evaluations so far
  // Constant shear: max_i |ψ(X_i, Y_i) − ψ(P0(a_i))|/(c/k), each marker against the initial point
  // of its label a_i (so a misplaced inserted marker counts); −1 for a time-dependent shear.
  double psi_error = -1;
  double remesh_error = 0;  // cm, largest estimated position error of an inserted marker so far
};

struct ModelRunOptions {
  std::string out_dir;  // the model/ folder; "" → write nothing
  std::function<void(const InterfaceCurve&)> on_snapshot;
  std::function<void(double t, double t_end)> on_progress;
  // Asked after each integration stretch (≤ check interval): true stops the run as a failed one
  // (completed = false, output up to there kept). The runner stops a model running beside the
  // DEM or the comparison when the run ends early.
  std::function<bool()> should_stop;
};

struct ModelResult {
  std::vector<AmplitudeRow> rows;
  std::vector<InterfaceCurve> snapshots;  // at the requested times, plus the last state if stopped
  std::string stop_reason;                // "" or why the run stopped early
  bool completed = false;
  double wall_s = 0;
  double max_psi_error = -1;  // over the rows; −1 for a time-dependent shear
  double remesh_error = 0;    // cm, as in the rows, at the end
  PlacementStats placement;   // insert = "label": how the new markers were placed
};

// The initial chain described by params (flat, sine or file).
InterfaceCurve initial_curve(const ModelParams& params);

ModelResult run_model(const ModelParams& params, const ModelRunOptions& options = {});
// Starts from `initial` (e.g. the interface measured from a DEM frame); time runs from
// initial.time to initial.time + t_end and the snapshot times are relative to initial.time.
// The material curve is the periodic spline through `initial` (labels: its chord length);
// run_model uses the exact flat or sine line instead (labels: X).
ModelResult run_model_from_curve(const ModelParams& params, InterfaceCurve initial,
                                 const ModelRunOptions& options = {});

// "interface_t<time>.csv" with the time in plain decimals (no exponent, trailing zeros dropped).
std::string snapshot_file_name(double t);
void write_curve_csv(const InterfaceCurve& c, const std::string& path);
void write_amplitude_csv(const std::vector<AmplitudeRow>& rows, const std::string& path);

}  // namespace granmix
