// DEM against model (see dem_vs_model.hpp).
#include "compare/dem_vs_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "common/atomic_file.hpp"
#include "compare/alignment.hpp"
#include "continuum/coarse_grain.hpp"
#include "continuum/extract.hpp"

namespace granmix {

namespace {

namespace fs = std::filesystem;

// The interface of one DEM frame: heights h(x) on the analysis grid.
MeasuredInterface interface_of(const Configuration& c, const AnalysisParams& a) {
  const ConcentrationField field = coarse_grain(c, a.heavy_species, a.kernel_width, a.cell);
  return extract_interface(field, a.heavy_below);
}

// The compared mode: compare.mode, else the mode with the largest mean |h_m| over the window's
// frames from one drive period in (all of them when that leaves fewer than 3).
int compared_mode(const CompareParams& cp, const AnalysisResult& dem_analysis, std::size_t first,
                  std::size_t last, double t_from, std::string& rule) {
  if (cp.mode > 0) {
    rule = "compare.mode";
    return std::min(cp.mode, dem_analysis.modes);
  }
  std::size_t from = first;
  while (from < last && dem_analysis.times[from] < t_from - 1e-9) ++from;
  if (last - from < 3) from = first;
  int best = 1;
  double best_mean = -1;
  for (int m = 1; m <= dem_analysis.modes; ++m) {
    double s = 0;
    for (std::size_t f = from; f < last; ++f)
      s += dem_analysis.amplitudes[f][static_cast<std::size_t>(m - 1)];
    if (s > best_mean) {
      best_mean = s;
      best = m;
    }
  }
  rule = "largest mean |h_m| over the window";
  return best;
}

// The model started from the measured interface of the first frame, Y relative to its mean, in
// a periodic box of the tray's length; k is set to the compared mode, k = 2 pi m / Lx, since the
// chain is periodic over Lx.
ModelParams comparison_model(const ModelParams& base_model, const DemAmplitudes& dem) {
  ModelParams mp = base_model;
  mp.L = dem.initial.L;
  mp.k = 2 * M_PI * dem.mode / dem.initial.L;
  mp.init = "file";
  mp.markers = static_cast<int>(dem.initial.X.size());
  // A comparison needs the interface while it is still a wavy line: once the model folds it
  // (strong oscillating shear, or a fit's trial c far too large) remeshing multiplies the markers
  // and one run can take many minutes. 50× the measured markers stops such a run early; the
  // curves keep what was reached, and a fit treats the trial as failed and steps back.
  mp.max_markers = std::min(mp.max_markers, std::max(20000, 50 * mp.markers));
  // The DEM box is much longer than the model scene's own: its h_max/h_min would be far too fine
  // here, so the comparison uses the default mesh for L = Lx and the measured markers.
  mp.h_max = mp.h_min = 0;
  return mp;
}

// k = 2 pi m' / Lx over the modes m - 3 ... m + 3 around the DEM's compared mode m, with c
// and/or delta fitted at each; writes k_scan.csv and sets mp.k to the best mode's.
ParameterFit fit_mode_scan(const ModelParams& fp, const DemAmplitudes& dem,
                           const std::vector<double>& fit_times, const std::vector<double>& fit_data,
                           const CompareParams& cp, const AnalysisParams& aparams, const std::string& out_dir,
                           ModelParams& mp, CompareFit& out) {
  const double L = dem.initial.L;
  const int m = dem.mode;
  const ModeScan scan =
      scan_model_mode(fp, dem.initial, fit_times, fit_data, cp.fit_c, cp.fit_delta, m - 3,
                      std::min(m + 3, static_cast<int>(dem.modes.size())), aparams);
  std::ostringstream ks;
  ks << "mode,k,rms_cm\n";
  for (std::size_t q = 0; q < scan.modes.size(); ++q) {
    const double kq = 2 * M_PI * scan.modes[q] / L;
    ks << scan.modes[q] << "," << kq << "," << (std::isfinite(scan.rms[q]) ? std::to_string(scan.rms[q]) : "")
       << "\n";
    out.scan_modes.push_back(scan.modes[q]);
    out.scan_k.push_back(kq);
    out.scan_rms.push_back(scan.rms[q]);
  }
  write_file_atomic((fs::path(out_dir) / "k_scan.csv").string(), ks.str());
  ParameterFit fit = scan.best;
  if (scan.best_mode > 0) {
    mp.k = 2 * M_PI * scan.best_mode / L;
    out.k = mp.k;
    out.k_mode = scan.best_mode;
    // One mode step either side is the resolution of a k fitted in a periodic box.
    out.k_err = 2 * M_PI / L;
  } else {
    fit.ok = false;
    fit.message = "no mode m - 3 ... m + 3 could be fitted";
  }
  return fit;
}

// Fits c (and delta, and k) to the DEM's early growth of the total amplitude, in cm; the fitted
// values go into mp; writes fit.csv.
CompareFit fit_to_dem(const DemAmplitudes& dem, const InterfaceCurve& initial,
                      const CompareVariant& first_variant, const CompareParams& cp,
                      const AnalysisParams& aparams, const std::string& out_dir, ModelParams& mp) {
  CompareFit out;
  out.fit_c = cp.fit_c;
  out.fit_delta = cp.fit_delta;
  out.fit_k = cp.fit_k;
  const std::vector<double>& times = dem.times;
  const double fit_end = cp.fit_t1 > 0 ? cp.fit_t1 : times.back();
  // The first drive period is the jump from rest, which the model does not describe. The k scan
  // compares the total amplitude (one DEM curve for every scanned mode); c and δ fit |h_m|.
  const double fit_begin = times.front() + dem.period - 1e-9;
  std::vector<double> fit_times;
  std::vector<double> fit_data;
  for (std::size_t i = 0; i < times.size(); ++i)
    if (times[i] >= fit_begin && times[i] <= fit_end + 1e-12) {
      fit_times.push_back(times[i]);
      fit_data.push_back(cp.fit_k ? dem.total.a[i] : dem.mode_amplitude.a[i]);
    }
  if (!((cp.fit_c || cp.fit_delta || cp.fit_k) && fit_times.size() >= 3)) {
    out.message = "no fit asked, or fewer than 3 frames in the fit window";
    return out;
  }
  out.attempted = true;
  ModelParams fp = mp;
  fp.shear = first_variant.shear;
  // A fit needs tens of model runs; 1e-4 relative is far below the DEM's amplitude noise (a few
  // % of the amplitude) and, with a measured Δv(t) that kinks every series sample, ~10× cheaper
  // than 1e-6 (full Fig. 1a: 3 min instead of over 20).
  fp.rtol = std::max(fp.rtol, 1e-4);
  fp.atol = std::max(fp.atol, 1e-6);
  const ParameterFit fit =
      cp.fit_k ? fit_mode_scan(fp, dem, fit_times, fit_data, cp, aparams, out_dir, mp, out)
               : fit_model(fp, initial, fit_times, fit_data, cp.fit_c, cp.fit_delta, dem.mode, aparams, true);
  out.ok = fit.ok;
  out.shear = first_variant.name;
  out.t_begin = fit_times.front();
  out.t_end = fit_times.back();
  out.message = fit.message;
  std::ostringstream csv;
  csv << "parameter,value,error\n";
  std::size_t i = 0;
  if (fit.ok) {
    if (cp.fit_c) {
      out.c = fit.values[i];
      out.c_err = fit.errors[i];
      csv << "c," << fit.values[i] << "," << fit.errors[i] << "\n";
      mp.c = fit.values[i++];
    }
    if (cp.fit_delta) {
      out.delta = fit.values[i];
      out.delta_err = fit.errors[i];
      csv << "delta," << fit.values[i] << "," << fit.errors[i] << "\n";
      mp.delta = fit.values[i++];
    }
    out.rms_cm = fit.rms;
    if (cp.fit_k) csv << "k," << mp.k << "," << 2 * M_PI / dem.initial.L << "\n";
  }
  write_file_atomic((fs::path(out_dir) / "fit.csv").string(), csv.str());
  return out;
}

// Every curve at the DEM frame times, in cm.
void write_amplitudes_csv(const DemAmplitudes& dem, const DemModelComparison& c, const std::string& path) {
  const std::vector<double>& times = dem.times;
  std::ostringstream csv;
  csv.precision(6);
  // The DEM's |h_m'| of any other mode a variant ran at (a fitted k), beside its own mode's.
  const std::vector<int> other_modes = other_scored_modes(c, dem.mode);
  csv << "t,dem_amplitude,dem_mode_amplitude";
  for (int m : other_modes) csv << ",dem_mode_" << m << "_amplitude";
  for (const auto& v : c.variants)
    csv << ",model_" << v.name << "_amplitude,model_" << v.name << "_mode_amplitude";
  csv << "\n";
  auto cell = [](double x) {
    std::ostringstream o;
    o.precision(6);
    if (std::isfinite(x)) o << x;
    return o.str();
  };
  for (std::size_t i = 0; i < times.size(); ++i) {
    csv << times[i] << "," << cell(dem.total.a[i]) << "," << cell(dem.mode_amplitude.a[i]);
    for (int m : other_modes) csv << "," << cell(dem.modes[static_cast<std::size_t>(m - 1)].a[i]);
    for (const auto& v : c.variants) {
      if (!v.curves.ok) {
        csv << ",,";
        continue;
      }
      csv << "," << cell(interpolate(v.curves.total, times[i])) << ","
          << cell(interpolate(v.curves.mode, times[i]));
    }
    csv << "\n";
  }
  write_file_atomic(path, csv.str());
}

// |h_m| of a model run against the DEM's at the same mode (v.mode), in cm and relative to the
// DEM's mean |h_m| over the window.
void score(CompareVariant& v, const DemAmplitudes& dem) {
  const double t0 = dem.times.front(), t1 = dem.times.back();
  const Curve& ref = dem.modes.at(static_cast<std::size_t>(v.mode - 1));
  v.scored_until = v.curves.mode.t.empty() ? t0 : std::min(t1, v.curves.mode.t.back());
  // The DEM's mean over the frames scored (all of them unless the model stopped early).
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < ref.t.size(); ++i)
    if (ref.t[i] <= v.scored_until + 1e-9 * (1.0 + std::fabs(v.scored_until))) {
      sum += ref.a[i];
      ++n;
    }
  const double dem_mean = n ? sum / static_cast<double>(n) : 0.0;
  v.rms_cm = rms_difference(ref, v.curves.mode, t0, t1);
  v.rms_rel = dem_mean > 0 ? v.rms_cm / dem_mean : NAN;
}

}  // namespace

std::vector<int> other_scored_modes(const DemModelComparison& c, int compared_mode) {
  std::vector<int> modes;
  for (const auto& v : c.variants)
    if (v.curves.ok && v.mode != compared_mode && v.mode > 0 &&
        std::find(modes.begin(), modes.end(), v.mode) == modes.end())
      modes.push_back(v.mode);
  return modes;
}

DemAmplitudes measure_dem_amplitudes(const std::vector<Configuration>& frames,
                                     const AnalysisResult& dem_analysis, const AnalysisParams& aparams,
                                     const CompareParams& cp, double period) {
  DemAmplitudes out;
  const double t_last = frames.back().time;
  const double t0 = cp.t0, t1 = cp.t1 > 0 ? std::min(cp.t1, t_last) : t_last;
  std::size_t first = 0;
  while (first < frames.size() && frames[first].time < t0) ++first;
  out.first = first;
  out.period = period;
  std::size_t last = first;
  while (last < frames.size() && frames[last].time <= t1 + 1e-12) ++last;
  const int m = compared_mode(cp, dem_analysis, first, last, t0 + period, out.mode_rule);
  out.mode = m;
  // The DEM's dominant mode may be the last one analysed because the instability selects a
  // shorter wavelength than the analysis resolves; the model then runs, and c is fitted, at the
  // wrong k (the 8-seed Fig. 1a sweep: seed 4's m = 32 = analysis.modes gave c = 1.74 ± 0.88, the
  // others 0.12–1.33). Flagged, not refused: the user may have chosen the modes on purpose.
  out.mode_at_cap = cp.mode <= 0 && m == dem_analysis.modes;
  std::vector<MeasuredInterface> interfaces;
  for (std::size_t f = first; f < frames.size() && frames[f].time <= t1 + 1e-12; ++f) {
    MeasuredInterface mi = interface_of(frames[f], aparams);
    double lo = INFINITY, hi = -INFINITY;
    for (double h : mi.h)
      if (std::isfinite(h)) {
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
    out.times.push_back(frames[f].time);
    out.total.t.push_back(frames[f].time);
    out.total.a.push_back(hi >= lo ? 0.5 * (hi - lo) : 0.0);
    out.mode_amplitude.t.push_back(frames[f].time);
    out.mode_amplitude.a.push_back(dem_analysis.amplitudes[f][static_cast<std::size_t>(m - 1)]);
    out.modes.resize(static_cast<std::size_t>(dem_analysis.modes));
    for (std::size_t q = 0; q < out.modes.size(); ++q) {
      out.modes[q].t.push_back(frames[f].time);
      out.modes[q].a.push_back(dem_analysis.amplitudes[f][q]);
    }
    interfaces.push_back(std::move(mi));
  }
  if (out.times.size() < 3) throw CompareWindowError("compare.window holds fewer than 3 DEM frames");

  const MeasuredInterface& mi0 = interfaces.front();
  double mean_h = 0;
  std::size_t nh = 0;
  for (double h : mi0.h)
    if (std::isfinite(h)) {
      mean_h += h;
      ++nh;
    }
  mean_h = nh ? mean_h / static_cast<double>(nh) : 0.0;
  out.mean_h = mean_h;
  out.initial.L = frames.front().Lx;
  out.initial.time = out.times.front();
  for (std::size_t i = 0; i < mi0.x.size(); ++i)
    if (std::isfinite(mi0.h[i])) {
      out.initial.X.push_back(mi0.x[i]);
      out.initial.Y.push_back(mi0.h[i] - mean_h);
    }
  out.interfaces = std::move(interfaces);
  return out;
}

MeasuredParameters measure_dem_parameters(const std::vector<Configuration>& frames, const DemAmplitudes& dem,
                                          const AnalysisParams& aparams) {
  std::vector<const Configuration*> window;
  for (std::size_t i = 0; i < dem.times.size(); ++i) window.push_back(&frames[dem.first + i]);
  const double Ly = frames.front().Ly;
  MeasuredParameters p = measure_model_parameters(window, dem.interfaces, dem.mode, dem.period,
                                                  2 * aparams.kernel_width, 0.4 * Ly);
  // c from the growth of |h_m| after the first drive period (the jump from rest, which the model
  // does not describe), over the rest of the window.
  p.c_growth = growth_rate_c(dem.mode_amplitude.t, dem.mode_amplitude.a, dem.times.front() + dem.period,
                             dem.times.back());
  return p;
}

ShearProtocol prescribed_shear(const DemParams& p) {
  ShearProtocol s;
  if (p.tray.A > 0 && p.tray.nu > 0)
    s += ShearProtocol::oscillating(p.tray.peak_speed(), p.tray.frequency_hz());
  if (p.tray.theta_deg > 0 && p.species.size() >= 2) {
    // Terminal velocities g tau sin(theta) of free grains: Delta v0 = v_b - v_s (paper, Fig. 2).
    const double tau0 = p.species[0].mu > 0 ? p.species[0].mass / p.species[0].mu : 0.0;
    const double tau1 = p.species[1].mu > 0 ? p.species[1].mass / p.species[1].mu : 0.0;
    s += ShearProtocol::constant(p.tray.g * std::sin(p.tray.theta_deg * M_PI / 180.0) * (tau0 - tau1));
  }
  if (s.empty()) s += ShearProtocol::constant(0.0);
  return s;
}

DemModelComparison compare_dem_model(const DemAmplitudes& dem, const MeasuredParameters& params,
                                     const ModelParams& base_model, const ShearProtocol& prescribed,
                                     const ShearProtocol& measured, const CompareParams& cp,
                                     const AnalysisParams& aparams, const std::string& out_dir) {
  const std::vector<double>& times = dem.times;
  ModelParams mp = comparison_model(base_model, dem);
  const InterfaceCurve initial = aligned_initial(dem.initial, dem.mode);
  DemModelComparison out;
  out.k = mp.k;
  out.measured = params;
  double sum = 0;
  for (double a : dem.mode_amplitude.a) sum += a;
  out.dem_mean_mode = sum / static_cast<double>(times.size());
  write_parameters_csv(params, out_dir);
  if (params.delta_ok) mp.delta = params.delta;

  // One model run at mode m, sampled at the DEM's frames and scored on its |h_m|.
  auto run_variant = [&](CompareVariant& v, const ModelParams& q, int m) {
    v.mode = m;
    v.curves = model_curves(q, m == dem.mode ? initial : aligned_initial(dem.initial, m), times, m, aparams);
    if (v.curves.ok) score(v, dem);
  };

  // The prediction: every parameter measured on the DEM; c from the interface's growth, else
  // from the normal velocity (model_parameters.hpp says why).
  const bool have_c = params.c_growth.ok || params.c_ok;
  if (have_c) {
    const double c = params.c_growth.ok ? params.c_growth.c : params.c;
    CompareVariant v{"predicted", measured, {}, c, mp.delta, 0, 0};
    ModelParams q = mp;
    q.shear = measured;
    q.c = c;
    run_variant(v, q, dem.mode);
    out.predicted = v.curves.ok;
    if (!params.delta_ok) out.prediction_note = "delta from [model] (" + params.delta_message + ")";
    if (!v.curves.ok) out.prediction_note = "the model run failed: " + v.curves.stop_reason;
    out.variants.push_back(std::move(v));
  } else {
    out.prediction_note =
        "no prediction: c not measured (" + params.c_growth.message + "; " + params.c_message + ")";
  }

  std::vector<CompareVariant> fitted;
  if (cp.shear != "prescribed") fitted.push_back({"measured", measured, {}, 0, 0, 0, 0});
  if (cp.shear != "measured") fitted.push_back({"prescribed", prescribed, {}, 0, 0, 0, 0});
  if (cp.fit_c || cp.fit_delta || cp.fit_k) {
    out.fit = fit_to_dem(dem, initial, fitted.front(), cp, aparams, out_dir, mp);
    if (out.fit.ok)
      for (auto& v : fitted) {
        ModelParams q = mp;
        q.shear = v.shear;
        v.c = q.c;
        v.delta = q.delta;
        v.name = "fitted_" + v.name;
        // A fitted k is the scan's mode m': the model runs there from the interface aligned
        // to m', and is scored on the DEM's |h_m'|.
        run_variant(v, q, cp.fit_k && out.fit.k_mode > 0 ? out.fit.k_mode : dem.mode);
        out.variants.push_back(std::move(v));
      }
  } else {
    out.fit.message = "no fit asked (compare.fit = [])";
  }
  // Neither a prediction nor a fit: the model with the case's c (and the measured δ), so that
  // the comparison still shows what the case's parameters give.
  if (std::none_of(out.variants.begin(), out.variants.end(),
                   [](const CompareVariant& v) { return v.curves.ok; })) {
    CompareVariant v{"case_c", measured, {}, mp.c, mp.delta, 0, 0};
    ModelParams q = mp;
    q.shear = measured;
    run_variant(v, q, dem.mode);
    out.variants.push_back(std::move(v));
  }
  write_amplitudes_csv(dem, out, (fs::path(out_dir) / "amplitudes.csv").string());
  return out;
}

}  // namespace granmix
