// What each module adds to a report (see module_report.hpp).
#include "app/report/module_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/report/pictures.hpp"
#include "app/report/plot.hpp"

namespace granmix {

using nlohmann::json;

std::string time_label(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", std::round(t * 1000.0) / 1000.0);
  return buf;
}

// ---------------------------------------------------------------- DEM

void dem_velocity_plot(const DemParams& p, const std::map<std::string, std::vector<double>>& series,
                       Report& report) {
  PlotSpec plot;
  plot.title = "bulk velocities of the species";
  plot.xlabel = "t (s)";
  plot.ylabel = "velocity (cm/s)";
  Series dv{
      "delta_v = <vx>_" + p.species[0].name + " - <vx>_" + (p.species.size() > 1 ? p.species[1].name : "?"),
      series.at("t"), series.at("delta_v")};
  plot.series.push_back(dv);
  for (const auto& s : p.species) {
    const std::string col = "vx_" + s.name;
    if (series.count(col)) plot.series.push_back(Series{"<vx> " + s.name, series.at("t"), series.at(col)});
  }
  // Oscillating trays: the last few periods are readable, 320 s of 12 Hz are not.
  const double f = p.tray.frequency_hz();
  if (f > 0 && p.t_end * f > 20) plot.xmin = p.t_end - 10.0 / f;
  write_line_plot(plot, report.path("dem/velocities.png"));
  report.add("dem/velocities.png",
             "Mean x-velocity per species and their difference delta_v(t) (series.csv)");
}

json dem_work_precision_report(const std::vector<DemWorkPrecisionRow>& rows, Report& report) {
  PlotSpec plot;
  plot.title = "DEM error against run time (relative to dt = " + time_label(rows.front().dt * 1e6) + " us)";
  plot.xlabel = "wall time (s)";
  plot.ylabel = "relative error";
  plot.log_x = plot.log_y = true;
  Series maxe{"largest of the observables", {}, {}, Series::LinePoints, 0};
  Series rest{"restitution", {}, {}, Series::Points, 1};
  Series ke{"kinetic energy per grain", {}, {}, Series::Points, 2};
  Series dva{"Delta v amplitude", {}, {}, Series::Points, 3};
  Series ifa{"interface amplitude", {}, {}, Series::Points, 4};
  json wp = json::array();
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& r = rows[i];
    for (auto* se : {&maxe, &rest, &ke, &dva, &ifa}) se->x.push_back(r.wall_s);
    maxe.y.push_back(r.max_error);
    rest.y.push_back(r.restitution_error);
    ke.y.push_back(r.kinetic_energy_error);
    dva.y.push_back(r.delta_v_error);
    ifa.y.push_back(r.interface_error);
    wp.push_back(
        {{"dt", r.label}, {"dt_s", r.dt}, {"wall_s", r.wall_s}, {"max_error", finite_or_null(r.max_error)}});
  }
  plot.series = {maxe, rest, ke, dva, ifa};
  write_line_plot(plot, report.path("dem/work_precision.png"));
  report.add("dem/work_precision.png",
             "DEM work-precision: relative error of each observable against wall time, one point per dt");
  return wp;
}

// ---------------------------------------------------------------- analysis

json analysis_summary(const AnalysisResult& a) {
  json j;
  if (a.dominant_mode > 0) {
    j["dominant_mode"] = a.dominant_mode;
  } else {  // say why, not "0"
    j["dominant_mode"] = nullptr;
    std::string why = "no mode could be fitted";
    for (const auto& f : a.fits)
      if (!f.ok && !f.message.empty()) {
        why = "no mode's growth was fitted (mode " + std::to_string(f.mode) + ": " + f.message + ")";
        break;
      }
    j["growth_message"] = why;
  }
  if (a.dominant_ok) {
    j["dominant_wavelength"] = finite_or_null(a.dominant_wavelength);
    j["growth_rate"] = finite_or_null(a.dominant_sigma);
    j["growth_rate_err"] = finite_or_null(a.dominant_sigma_err);
  }
  j["final_largest_mode"] = a.final_largest_mode;
  if (!a.stripes.empty() && a.stripes.back().ok) {
    j["lambda_peak"] = finite_or_null(a.stripes.back().lambda_peak);
    j["lambda_mean"] = finite_or_null(a.stripes.back().lambda_mean);
    j["stripe_contrast"] = finite_or_null(a.stripes.back().contrast);
  }
  if (a.has_phase && a.phase.wavelength.ok) {  // the late-window lambda, the one Fig. 3b, c plot
    j["lambda"] = finite_or_null(a.phase.wavelength.lambda);
    j["lambda_frames_err"] = finite_or_null(a.phase.wavelength.lambda_frames_err);
  }
  if (a.has_phase) {
    j["phase"] = a.phase.label;
    for (const auto& [name, value] : phase_numbers(a.phase)) j["phase_numbers"][name] = finite_or_null(value);
  }
  return j;
}

void analysis_plots(const AnalysisResult& a, Report& report, const std::string& who) {
  PlotSpec modes;
  modes.title = who + ": interface mode amplitudes |h_m|(t) and growth fits";
  modes.xlabel = "t (s)";
  modes.ylabel = "|h_m| (cm)";
  modes.log_y = true;
  const int shown = std::min(a.modes, 6);
  for (int m = 1; m <= shown; ++m) {
    Series s;
    s.label = "m = " + std::to_string(m);
    s.color = m - 1;
    for (std::size_t f = 0; f < a.times.size(); ++f) {
      s.x.push_back(a.times[f]);
      s.y.push_back(a.amplitudes[f][static_cast<std::size_t>(m - 1)]);
    }
    modes.series.push_back(s);
    const GrowthFit& g = a.fits[static_cast<std::size_t>(m - 1)];
    if (g.ok) {
      Series fit;
      fit.label = "fit m = " + std::to_string(m) + ", sigma = " + time_label(g.sigma) + "/s";
      fit.color = m - 1;
      fit.dashed = true;
      for (double t : {g.t_begin, g.t_end}) {
        fit.x.push_back(t);
        fit.y.push_back(std::exp(g.intercept + g.sigma * t));
      }
      modes.series.push_back(fit);
    }
  }
  write_line_plot(modes, report.path("analysis/modes.png"));
  report.add(
      "analysis/modes.png",
      "Interface mode amplitudes on a log axis, with the exponential fits (dashed) over their windows");

  if (!a.spectrum_k.empty()) {
    PlotSpec s;
    s.title = who + ": final stripe spectrum S(k)";
    s.xlabel = "k (1/cm)";
    s.ylabel = "S(k)";
    s.series.push_back(Series{"S(k)", a.spectrum_k, a.spectrum_S, Series::LinePoints});
    write_line_plot(s, report.path("analysis/spectrum.png"));
    report.add("analysis/spectrum.png", "Stripe spectrum of the heavy fraction c(x) in the last frame");
  }
  PlotSpec l;
  l.title = who + ": stripe wavelength";
  l.xlabel = "t (s)";
  l.ylabel = "lambda (cm)";
  Series peak{"lambda at the peak of S(k)", {}, {}, Series::LinePoints};
  Series mean{"lambda = 2 pi / <k>", {}, {}, Series::LinePoints};
  for (const auto& r : a.stripes)
    if (r.ok) {
      peak.x.push_back(r.t);
      peak.y.push_back(r.lambda_peak);
      mean.x.push_back(r.t);
      mean.y.push_back(r.lambda_mean);
    }
  l.series = {peak, mean};
  write_line_plot(l, report.path("analysis/lambda.png"));
  report.add("analysis/lambda.png",
             "Stripe wavelength lambda(t), at the spectral peak and from the first moment");
  if (!a.gr_r.empty()) {
    PlotSpec g;
    g.title = who + ": pair distribution g(r) (last frames)";
    g.xlabel = "r (cm)";
    g.ylabel = "g(r)";
    g.series.push_back(Series{"g(r)", a.gr_r, a.gr_g});
    write_line_plot(g, report.path("analysis/gr.png"));
    report.add("analysis/gr.png",
               "g(r) of the analysed species: fluid = peaks at D, 2D; crystal = a peak at sqrt(3) D");
  }
}

// ---------------------------------------------------------------- model

json model_summary(const ModelResult& r) {
  json j;
  j["completed"] = r.completed;
  if (!r.stop_reason.empty()) j["stop_reason"] = r.stop_reason;
  if (!r.rows.empty()) {
    j["final_amplitude"] = finite_or_null(r.rows.back().amplitude);
    j["final_mode_amplitude"] = finite_or_null(r.rows.back().mode_amplitude);
    j["final_length"] = finite_or_null(r.rows.back().length);
    j["markers"] = r.rows.back().markers;
    j["steps"] = r.rows.back().steps;
    j["rhs_evals"] = r.rows.back().rhs_evals;
  }
  // The model's own error: psi drift (constant shear, relative to c/k) and the remeshing estimate.
  j["psi_error"] = r.max_psi_error >= 0 ? finite_or_null(r.max_psi_error) : json();
  j["remesh_error_cm"] = finite_or_null(r.remesh_error);
  j["placed_markers"] = r.placement.placed;
  j["advected_marker_s"] = finite_or_null(r.placement.marker_seconds);
  j["wall_s"] = r.wall_s;
  return j;
}

void model_pictures(const ModelParams& p, const ModelResult& r, Report& report, const std::string& dir_rel,
                    const std::string& what) {
  PlotSpec a;
  a.title = what + ": interface amplitude";
  a.xlabel = "t (s)";
  a.ylabel = "amplitude (cm)";
  a.log_y = true;
  Series total{"(max Y - min Y)/2", {}, {}}, mode{"fundamental mode", {}, {}};
  mode.dashed = true;
  for (const auto& row : r.rows) {
    total.x.push_back(row.t);
    total.y.push_back(row.amplitude);
    mode.x.push_back(row.t);
    mode.y.push_back(row.mode_amplitude);
  }
  a.series = {total, mode};
  write_line_plot(a, report.path(dir_rel + "/amplitude.png"));
  report.add(dir_rel + "/amplitude.png", what + ": amplitude of the interface against time (amplitude.csv)");
  std::vector<CurvePanel> panels;
  double ymin = 0, ymax = 0;
  for (const auto& c : r.snapshots) {
    panels.push_back({"t = " + time_label(c.time) + " s", c.X, c.Y});
    for (double y : c.Y)
      if (std::isfinite(y)) {
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
  }
  if (!panels.empty()) {
    const double pad = std::max(0.05 * (ymax - ymin), 1e-3);
    write_interface_panels_png(panels, p.box_length(), ymin - pad, ymax + pad,
                               report.path(dir_rel + "/interface.png"));
    report.add(dir_rel + "/interface.png",
               what + ": the interface at the snapshot times (like the paper's upper small panels)");
  }
}

json model_work_precision_report(const std::vector<WorkPrecisionRow>& rows, Report& report) {
  PlotSpec plot;
  plot.title = "model work-precision: interface error (remeshed, vs rtol 1e-12) against run time";
  plot.xlabel = "wall time (s)";
  plot.ylabel = "interface error (cm); dashed: mode amplitude error (cm)";
  plot.log_x = plot.log_y = true;
  std::vector<std::string> methods;
  for (const auto& r : rows)
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) methods.push_back(r.method);
  for (const auto& m : methods) {
    Series s{m, {}, {}, Series::LinePoints}, d{m + " mode", {}, {}, Series::LinePoints};
    d.dashed = true;
    for (const auto& r : rows) {
      if (r.method != m || !(r.interface_wall_s > 0)) continue;
      if (r.interface_error > 0) {
        s.x.push_back(r.interface_wall_s);
        s.y.push_back(r.interface_error);
      }
      if (r.mode_error > 0) {
        d.x.push_back(r.interface_wall_s);
        d.y.push_back(r.mode_error);
      }
    }
    plot.series.push_back(s);
    plot.series.push_back(d);
  }
  write_line_plot(plot, report.path("model/work_precision.png"));
  report.add(
      "model/work_precision.png",
      "Work-precision of the model: error of the remeshed interface against a run at rtol 1e-12 (one point "
      "per rtol; the ODE-only error is in work_precision.csv)");
  json wp = json::array();
  for (const auto& row : rows)
    wp.push_back({{"method", row.method},
                  {"rtol", row.rtol},
                  {"steps", row.steps},
                  {"rhs_evals", row.rhs_evals},
                  {"wall_s", row.wall_s},
                  {"error", row.error >= 0 ? json(row.error) : json()},
                  {"error_kind", row.error_kind},
                  {"interface_error", row.interface_error >= 0 ? json(row.interface_error) : json()},
                  {"mode_error", row.mode_error >= 0 ? json(row.mode_error) : json()}});
  return wp;
}

// ---------------------------------------------------------------- compare

namespace {

json compare_fit_summary(const CompareFit& fit) {
  json j;
  if (!fit.attempted) {
    j["ok"] = false;
    j["message"] = fit.message;
    return j;
  }
  if (fit.fit_k) {
    json kj = json::array();
    for (std::size_t q = 0; q < fit.scan_modes.size(); ++q)
      kj.push_back(
          {{"mode", fit.scan_modes[q]}, {"k", fit.scan_k[q]}, {"rms_cm", finite_or_null(fit.scan_rms[q])}});
    j["k_scan"] = kj;
    if (fit.k_mode > 0) {
      j["k"] = fit.k;
      j["k_mode"] = fit.k_mode;
      j["k_err"] = fit.k_err;
    }
  }
  j["ok"] = fit.ok;
  j["shear"] = fit.shear;
  j["window"] = {fit.t_begin, fit.t_end};
  if (!fit.message.empty()) j["message"] = fit.message;
  if (fit.ok) {
    if (fit.fit_c) {
      j["c"] = fit.c;
      j["c_err"] = fit.c_err;
    }
    if (fit.fit_delta) {
      j["delta"] = fit.delta;
      j["delta_err"] = fit.delta_err;
    }
    j["rms_cm"] = fit.rms_cm;
  }
  return j;
}

}  // namespace

json compare_summary(const DemAmplitudes& dem, const DemModelComparison& c, int analysis_modes) {
  json out;
  const int m = dem.mode;
  out["mode"] = m;
  out["mode_rule"] = dem.mode_rule;
  out["mode_at_cap"] = dem.mode_at_cap;
  if (dem.mode_at_cap)
    out["note"] =
        "the compared mode m = " + std::to_string(m) +
        " is the last analysed (analysis.modes = " + std::to_string(analysis_modes) +
        "): the selected wavelength may be shorter than analysed; raise analysis.modes or set compare.mode";
  out["k"] = c.k;
  out["window"] = {dem.times.front(), dem.times.back()};
  out["dem_mean_mode_cm"] = c.dem_mean_mode;
  const MeasuredParameters& p = c.measured;
  json& mj = out["measured"];
  mj["delta_ok"] = p.delta_ok;
  if (p.delta_ok) {
    mj["delta"] = p.delta;
    mj["delta_err"] = p.delta_err;
    mj["U_rms"] = p.U_rms;
  } else {
    mj["delta_message"] = p.delta_message;
  }
  mj["delta_frames"] = p.delta_frames;
  mj["c_growth_ok"] = p.c_growth.ok;
  mj["c_growth"] = p.c_growth.c;  // also when below 2 errors, as c
  mj["c_growth_err"] = p.c_growth.err;
  mj["c_growth_rho"] = p.c_growth.rho;
  mj["c_growth_frames"] = p.c_growth.frames;
  if (!p.c_growth.ok) mj["c_growth_message"] = p.c_growth.message;
  mj["c_ok"] = p.c_ok;
  mj["c"] = p.c;  // also when below 2 errors: the value and its error say how far
  mj["c_err"] = p.c_err;
  if (!p.c_ok) mj["c_message"] = p.c_message;
  mj["c_abs"] = p.c_abs;
  mj["c_floor"] = p.c_floor;
  mj["c_frames"] = p.c_frames;
  out["prediction_ok"] = c.predicted;
  if (!c.prediction_note.empty()) out["prediction_note"] = c.prediction_note;
  out["fit"] = compare_fit_summary(c.fit);
  for (const auto& v : c.variants) {
    json& j = out[v.name];
    if (!v.curves.ok) {
      j["ok"] = false;
      j["message"] = v.curves.stop_reason.empty() ? "model run failed" : v.curves.stop_reason;
      continue;
    }
    j["ok"] = true;
    j["c"] = v.c;
    j["delta"] = v.delta;
    j["mode"] = v.mode;  // the mode it ran at and was scored on
    if (!v.curves.stop_reason.empty()) {
      j["stop_reason"] = v.curves.stop_reason;
      j["scored_until"] = v.scored_until;  // the RMS covers the window up to here
    }
    j["rms_cm"] = finite_or_null(v.rms_cm);
    j["rms_rel"] = finite_or_null(v.rms_rel);
  }
  return out;
}

void compare_figures(const std::vector<Configuration>& frames, const DemAmplitudes& dem,
                     const DemModelComparison& c, const AnalysisParams& aparams, Report& report) {
  PlotSpec plot;
  std::ostringstream title;
  title.precision(3);
  title << "interface mode m = " << dem.mode << " (k = " << c.k << " 1/cm): DEM and model";
  plot.title = title.str();
  plot.xlabel = "t (s)";
  plot.ylabel = "|h_m| (cm)";
  plot.series.push_back(
      Series{"DEM |h_m|", dem.mode_amplitude.t, dem.mode_amplitude.a, Series::LinePoints, 0});
  int color = 1;
  // The DEM's |h_m'| of any other mode a fitted run was scored on (a fitted k).
  const std::vector<int> other_modes = other_scored_modes(c, dem.mode);
  for (int m : other_modes) {
    const Curve& d = dem.modes.at(static_cast<std::size_t>(m - 1));
    plot.series.push_back(Series{"DEM |h_m| at the fitted m = " + std::to_string(m), d.t, d.a, Series::Points, color++});
  }
  bool any_fit = false;
  for (const auto& v : c.variants) {
    if (!v.curves.ok) continue;
    const bool fitted = v.name.rfind("fitted_", 0) == 0;
    std::string label = fitted               ? "model, c fitted (" + v.name.substr(7) + " shear)"
                        : v.name == "case_c" ? "model, the case's c (not measured)"
                                             : "model predicted (c, delta measured)";
    if (v.mode != dem.mode) label += ", its |h_m| at the fitted m = " + std::to_string(v.mode);
    Series s{label, v.curves.mode.t, v.curves.mode.a, Series::Line, color++};
    s.dashed = fitted;
    any_fit = any_fit || fitted;
    plot.series.push_back(s);
  }
  write_line_plot(plot, report.path("compare/amplitudes.png"));
  report.add("compare/amplitudes.png",
             std::string("Amplitude of the compared interface mode in cm: DEM (points), the model predicted "
                         "from the measured parameters (solid)") +
                 (any_fit ? ", the model with c fitted (dashed)" : "") +
                 (other_modes.empty() ? "" : "; a fitted k's runs beside the DEM's amplitude of that mode"));

  // The last DEM frame with the model interface (first variant) drawn over it.
  for (const auto& v : c.variants) {
    if (!v.curves.ok || v.curves.snapshots.empty()) continue;
    const InterfaceCurve& curve = v.curves.snapshots.back();
    std::vector<double> cy(curve.Y);
    for (auto& y : cy) y += dem.mean_h;
    std::size_t f = dem.first;
    for (std::size_t i = dem.first; i < frames.size(); ++i)
      if (std::fabs(frames[i].time - curve.time) < std::fabs(frames[f].time - curve.time)) f = i;
    SnapshotStyle style;
    style.heavy_species = aparams.heavy_species;
    style.strips = frames[f].Lx > 100 ? 4 : (frames[f].Lx > 40 ? 2 : 1);
    style.title =
        "DEM at t = " + time_label(frames[f].time) + " s with the model interface (" + v.name + " shear)";
    write_configuration_with_curve_png(frames[f], curve.X, cy, style, report.path("compare/overlay.png"));
    report.add("compare/overlay.png", "DEM snapshot with the model interface (black) at the same time");
    break;
  }
}

}  // namespace granmix
