// The case runner (see runner.hpp). Pictures and plots are drawn here from the modules' plain
// results; the modules themselves write only their CSV/XYZ/checkpoint files.
#include "cases/runner.hpp"

#include <gsl/gsl_errno.h>
#include <omp.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/analyze_run.hpp"
#include "cases/compare.hpp"
#include "cases/dem_work_precision.hpp"
#include "cases/pictures.hpp"
#include "cases/plot.hpp"
#include "cases/progress.hpp"
#include "cases/report.hpp"
#include "cases/sweep.hpp"
#include "cases/version.hpp"
#include "continuum/coarse_grain.hpp"
#include "interface/extract.hpp"
#include "interface/model_run.hpp"
#include "interface/work_precision.hpp"
#include "particles/atomic_file.hpp"
#include "particles/dem_params.hpp"
#include "particles/dem_run.hpp"
#include "particles/frames_io.hpp"

namespace granmix {

namespace fs = std::filesystem;
using nlohmann::json;

// The model's curves sampled at the DEM frame times: total amplitude and mode-m amplitude.
ModelCurves model_curves(ModelParams mp, const InterfaceCurve& initial, const std::vector<double>& times,
                         int m, const AnalysisParams& aparams) {
  ModelCurves out;
  mp.snapshots.clear();
  for (double t : times) mp.snapshots.push_back(t - initial.time);
  mp.t_end = times.back() - initial.time;
  mp.output_every = mp.t_end / std::max<std::size_t>(1, times.size() - 1);
  ModelResult r;
  try {
    r = run_model_from_curve(mp, initial, {});
  } catch (const std::exception& e) {
    out.stop_reason = e.what();
    return out;
  }
  out.stop_reason = r.stop_reason;
  std::vector<double> ts;
  std::vector<std::vector<double>> xs, ys;
  for (const auto& c : r.snapshots) {
    if (c.X.empty()) continue;
    double lo = c.Y.front(), hi = c.Y.front();
    for (double y : c.Y) {
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    out.total.t.push_back(c.time);
    out.total.a.push_back(0.5 * (hi - lo));
    ts.push_back(c.time);
    xs.push_back(c.X);
    ys.push_back(c.Y);
  }
  out.snapshots = r.snapshots;
  if (ts.size() < 2) return out;
  AnalysisParams ap = aparams;
  ap.modes = std::max(ap.modes, m);
  const AnalysisResult ar = analyze_curves(ts, xs, ys, initial.L, ap, "", "");
  for (std::size_t i = 0; i < ar.times.size(); ++i) {
    out.mode.t.push_back(ar.times[i]);
    out.mode.a.push_back(ar.amplitudes[i][static_cast<std::size_t>(m - 1)]);
  }
  out.ok = true;
  return out;
}


ParameterFit fit_model(const ModelParams& mp, const InterfaceCurve& initial, const std::vector<double>& times,
                       const std::vector<double>& total_amplitude, bool fit_c, bool fit_delta, int m,
                       const AnalysisParams& aparams) {
  std::vector<double> initial_p;
  if (fit_c) initial_p.push_back(mp.c);
  if (fit_delta) initial_p.push_back(mp.delta);
  auto residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    ModelParams q = mp;
    std::size_t i = 0;
    if (fit_c) q.c = p[i++];
    if (fit_delta) q.delta = p[i++];
    const ModelCurves mc = model_curves(q, initial, times, m, aparams);
    if (mc.total.a.size() != times.size()) return false;
    for (std::size_t j = 0; j < times.size(); ++j) r[j] = mc.total.a[j] - total_amplitude[j];
    return true;
  };
  return fit_positive_parameters(residuals, initial_p, times.size(), 40);
}

ModeScan scan_model_mode(const ModelParams& mp, const InterfaceCurve& initial, const std::vector<double>& times,
                         const std::vector<double>& total_amplitude, bool fit_c, bool fit_delta, int m_lo,
                         int m_hi, const AnalysisParams& aparams) {
  ModeScan out;
  double best_rms = INFINITY;
  for (int m = std::max(1, m_lo); m <= m_hi; ++m) {
    ModelParams q = mp;
    q.k = 2 * M_PI * m / initial.L;
    ParameterFit f;
    if (fit_c || fit_delta) {
      f = fit_model(q, initial, times, total_amplitude, fit_c, fit_delta, m, aparams);
    } else {  // k alone: the residual of the model as given
      const ModelCurves mc = model_curves(q, initial, times, m, aparams);
      f.ok = mc.ok && mc.total.a.size() == times.size();
      if (f.ok) {
        double s2 = 0;
        for (std::size_t j = 0; j < times.size(); ++j) s2 += std::pow(mc.total.a[j] - total_amplitude[j], 2);
        f.rms = std::sqrt(s2 / static_cast<double>(times.size()));
      }
    }
    out.modes.push_back(m);
    out.rms.push_back(f.ok ? f.rms : NAN);
    if (f.ok && f.rms < best_rms) {
      best_rms = f.rms;
      out.best_mode = m;
      out.best = f;
    }
  }
  return out;
}

namespace {

extern "C" void stop_signal_handler(int) { request_stop(); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = stop_signal_handler;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string time_label(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", std::round(t * 1000.0) / 1000.0);
  return buf;
}

json toml_to_json(const toml::node& n) {
  if (auto t = n.as_table()) {
    json j = json::object();
    for (auto&& [k, v] : *t) j[std::string(k.str())] = toml_to_json(v);
    return j;
  }
  if (auto a = n.as_array()) {
    json j = json::array();
    for (auto&& v : *a) j.push_back(toml_to_json(v));
    return j;
  }
  if (auto s = n.as_string()) return s->get();
  if (auto i = n.as_integer()) return i->get();
  if (auto f = n.as_floating_point()) return finite_or_null(f->get());
  if (auto b = n.as_boolean()) return b->get();
  return "?";  // dates and times do not occur in case files
}

// A CSV with a header row → columns by name (numbers only; empty cells are NaN).
std::map<std::string, std::vector<double>> read_csv_columns(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) names.push_back(cell);
  }
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream s(line);
    std::string cell;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (!std::getline(s, cell, ',')) cell.clear();
      cols[names[i]].push_back(cell.empty() ? std::nan("") : std::strtod(cell.c_str(), nullptr));
    }
  }
  return cols;
}

struct Report {
  std::string folder;
  std::vector<Figure> figures;
  void add(const std::string& rel, const std::string& caption) { figures.push_back({rel, caption}); }
  std::string path(const std::string& rel) const { return (fs::path(folder) / rel).string(); }
};

// The interface of one DEM frame: heights h(x) on the analysis grid.
MeasuredInterface interface_of(const Configuration& c, const AnalysisParams& a) {
  const ConcentrationField field = coarse_grain(c, a.heavy_species, a.kernel_width, a.cell);
  return extract_interface(field, a.heavy_below);
}

// ---------------------------------------------------------------- DEM

struct DemOutcome {
  bool ran = false, interrupted = false;
  std::string dir;
  std::vector<Configuration> frames;
};

// With OMP_PROC_BIND set, OpenMP pins the main thread to its first place, and a thread it starts
// inherits that pin: a model thread beside the DEM or the comparison would share their core (the
// Fig. 1a model took 36 s beside the DEM instead of 18, and the DEM ran at half its one-thread
// rate). It moves to the last place, which a team lent one thread fewer leaves free.
void leave_first_place() {
  if (omp_get_proc_bind() == omp_proc_bind_false) return;
  const int places = omp_get_num_places();
  if (places < 2) return;
  std::vector<int> ids(static_cast<std::size_t>(omp_get_place_num_procs(places - 1)));
  omp_get_place_proc_ids(places - 1, ids.data());
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int id : ids)
    if (id >= 0 && id < CPU_SETSIZE) CPU_SET(id, &set);
  if (CPU_COUNT(&set) > 0)
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);  // a hint: errors ignored
}

// A model run on its own thread during the DEM (it does not read the DEM's Δv): the DEM lends it
// one of its threads until it ends (the trajectory does not depend on the team size), and the
// DEM's progress line shows how far it is.
struct ModelBeside {
  std::atomic<bool> running{false};
  std::atomic<bool> stop{false};         // the run is ending (an error, an interrupted DEM)
  std::atomic<int> percent{0};           // of the model's simulated time
  std::atomic<bool> dem_running{false};  // the DEM's progress line shows the model's meanwhile
};
// Clears `running` when the model's run ends, also by an exception: the DEM takes its thread back.
struct ModelEnded {
  ModelBeside& state;
  ~ModelEnded() { state.running = false; }
};

DemOutcome run_dem_module(const CaseSpec& spec, const RunOptions& opt, bool resuming, Report& report,
                          json& results, json& wall, ModelBeside* model) {
  DemOutcome out;
  out.dir = module_folder(report.folder, "dem");
  DemParams p = *spec.dem;
  if (opt.threads > 0) p.threads = opt.threads;
  SnapshotStyle style;
  style.heavy_species = spec.analysis ? spec.analysis->heavy_species : 0;
  style.strips = p.tray.Lx > 100 ? 4 : (p.tray.Lx > 40 ? 2 : 1);
  DemRunOptions o;
  o.out_dir = out.dir;
  o.resume = resuming;
  o.case_hash = spec.hash;
  Progress progress("dem " + spec.name, opt.quiet);
  o.on_progress = [&](double t, double t_end, double rate) {
    const std::string note =
        model && model->running ? "  (model beside: " + std::to_string(model->percent) + " %)" : "";
    progress.update(t, t_end, rate, "steps/s", note);
  };
  if (model) {
    const int threads = resolved_threads(p);
    o.threads_now = [model, threads] { return model->running ? threads - 1 : 0; };
  }
  o.on_snapshot = [&](const Configuration& c) {
    const std::string rel = "dem/snapshot_t" + time_label(c.time) + ".png";
    style.title = spec.name + ", DEM, t = " + time_label(c.time) + " s";
    write_configuration_png(c, style, report.path(rel));
  };
  const auto t0 = std::chrono::steady_clock::now();
  const DemRunResult r = run_dem(p, o);
  // Past the DEM nothing needs a checkpoint: Ctrl-C and SIGTERM stop the program at once again
  // (outputs are written atomically, and summary.json is absent until the end).
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  progress.done();
  wall["dem"] = seconds_since(t0);
  if (r.interrupted) {
    out.interrupted = true;
    return out;
  }
  out.ran = true;
  for (double t : p.snapshots) {
    const std::string rel = "dem/snapshot_t" + time_label(t) + ".png";
    if (fs::exists(report.path(rel)))
      report.add(rel, "DEM snapshot at t = " + time_label(t) + " s (heavy grains red, light blue; the tray cut into " +
                          std::to_string(style.strips) + " strips)");
  }
  // Series plot: the bulk relative velocity that drives the model.
  const auto series = read_csv_columns(out.dir + "/series.csv");
  if (series.count("t") && series.count("delta_v")) {
    PlotSpec plot;
    plot.title = "bulk velocities of the species";
    plot.xlabel = "t (s)";
    plot.ylabel = "velocity (cm/s)";
    Series dv{"delta_v = <vx>_" + p.species[0].name + " - <vx>_" + (p.species.size() > 1 ? p.species[1].name : "?"),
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
    report.add("dem/velocities.png", "Mean x-velocity per species and their difference delta_v(t) (series.csv)");
  }
  out.frames = read_xyz_frames(out.dir + "/frames.xyz");
  json& d = results["dem"];
  d["grains"] = r.particles;
  d["steps"] = r.steps;
  d["wall_s"] = r.wall_s;
  d["particle_steps_per_s"] = finite_or_null(r.wall_s > 0 ? static_cast<double>(r.steps) * r.particles / r.wall_s
                                                          : std::nan(""));
  d["frames"] = out.frames.size();
  if (model) d["model_beside_s"] = r.lent_s;  // wall seconds on one thread fewer, lent to the model
  if (series.count("delta_v")) {
    double m = 0;
    for (double v : series.at("delta_v"))
      if (std::isfinite(v)) m = std::max(m, std::fabs(v));
    d["delta_v_max"] = m;
  }
  return out;
}

// ---------------------------------------------------------------- analysis

json analysis_summary(const AnalysisResult& a) {
  json j;
  j["dominant_mode"] = a.dominant_mode;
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
  report.add("analysis/modes.png", "Interface mode amplitudes on a log axis, with the exponential fits (dashed) over their windows");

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
  report.add("analysis/lambda.png", "Stripe wavelength lambda(t), at the spectral peak and from the first moment");
  if (!a.gr_r.empty()) {
    PlotSpec g;
    g.title = who + ": pair distribution g(r) (last frames)";
    g.xlabel = "r (cm)";
    g.ylabel = "g(r)";
    g.series.push_back(Series{"g(r)", a.gr_r, a.gr_g});
    write_line_plot(g, report.path("analysis/gr.png"));
    report.add("analysis/gr.png", "g(r) of the analysed species: fluid = peaks at D, 2D; crystal = a peak at sqrt(3) D");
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
  // The model's own error: ψ drift (constant shear, relative to c/k) and the remeshing estimate.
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
    write_interface_panels_png(panels, p.box_length(), ymin - pad, ymax + pad, report.path(dir_rel + "/interface.png"));
    report.add(dir_rel + "/interface.png", what + ": the interface at the snapshot times (like the paper's upper small panels)");
  }
}

// ---------------------------------------------------------------- compare

// The prescribed drive when [model.shear] does not give one: the paper's choices, from the tray.
ShearProtocol prescribed_shear(const DemParams& p) {
  ShearProtocol s;
  if (p.tray.A > 0 && p.tray.nu > 0) s += ShearProtocol::oscillating(p.tray.peak_speed(), p.tray.frequency_hz());
  if (p.tray.theta_deg > 0 && p.species.size() >= 2) {
    // Terminal velocities g tau sin(theta) of free grains: Delta v0 = v_b - v_s (paper, Fig. 2).
    const double tau0 = p.species[0].mu > 0 ? p.species[0].mass / p.species[0].mu : 0.0;
    const double tau1 = p.species[1].mu > 0 ? p.species[1].mass / p.species[1].mu : 0.0;
    s += ShearProtocol::constant(p.tray.g * std::sin(p.tray.theta_deg * M_PI / 180.0) * (tau0 - tau1));
  }
  if (s.empty()) s += ShearProtocol::constant(0.0);
  return s;
}

json run_compare(const CaseSpec& spec, const DemOutcome& dem, const AnalysisResult& dem_analysis,
                 const AnalysisParams& aparams, const ModelParams& base_model, Report& report) {
  const CompareParams& cp = *spec.compare;
  const auto& frames = dem.frames;
  const double t_last = frames.back().time;
  const double t0 = cp.t0, t1 = cp.t1 > 0 ? std::min(cp.t1, t_last) : t_last;
  std::size_t first = 0;
  while (first < frames.size() && frames[first].time < t0) ++first;
  std::vector<double> times;
  Curve dem_total, dem_mode;
  int m = cp.mode > 0 ? cp.mode : dem_analysis.dominant_mode;
  if (m <= 0) m = dem_analysis.final_largest_mode;
  if (m <= 0) m = 1;
  m = std::min(m, dem_analysis.modes);
  // The DEM's dominant mode may be the last one analysed because the instability selects a
  // shorter wavelength than the analysis resolves; the model then runs, and c is fitted, at the
  // wrong k (the 8-seed Fig. 1a sweep: seed 4's m = 32 = analysis.modes gave c = 1.74 ± 0.88, the
  // others 0.12–1.33). Flagged, not refused: the user may have chosen the modes on purpose.
  const bool mode_at_cap = cp.mode <= 0 && m == dem_analysis.modes;
  std::vector<MeasuredInterface> interfaces;
  for (std::size_t f = first; f < frames.size() && frames[f].time <= t1 + 1e-12; ++f) {
    MeasuredInterface mi = interface_of(frames[f], aparams);
    double lo = INFINITY, hi = -INFINITY;
    for (double h : mi.h)
      if (std::isfinite(h)) {
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
    times.push_back(frames[f].time);
    dem_total.t.push_back(frames[f].time);
    dem_total.a.push_back(hi >= lo ? 0.5 * (hi - lo) : 0.0);
    dem_mode.t.push_back(frames[f].time);
    dem_mode.a.push_back(dem_analysis.amplitudes[f][static_cast<std::size_t>(m - 1)]);
    interfaces.push_back(std::move(mi));
  }
  if (times.size() < 3)
    throw schema::InputError(spec.file + ": compare.window holds fewer than 3 DEM frames");

  // The model starts from the measured interface of the first frame, Y relative to its mean, in
  // a periodic box of the tray's length; k is set to the compared mode, k = 2 pi m / Lx, since the
  // chain is periodic over Lx.
  const MeasuredInterface& mi0 = interfaces.front();
  double mean_h = 0;
  std::size_t nh = 0;
  for (double h : mi0.h)
    if (std::isfinite(h)) {
      mean_h += h;
      ++nh;
    }
  mean_h = nh ? mean_h / static_cast<double>(nh) : 0.0;
  InterfaceCurve initial;
  initial.L = frames.front().Lx;
  initial.time = times.front();
  for (std::size_t i = 0; i < mi0.x.size(); ++i)
    if (std::isfinite(mi0.h[i])) {
      initial.X.push_back(mi0.x[i]);
      initial.Y.push_back(mi0.h[i] - mean_h);
    }
  ModelParams mp = base_model;
  mp.L = initial.L;
  mp.k = 2 * M_PI * m / initial.L;
  mp.init = "file";
  mp.markers = static_cast<int>(initial.X.size());
  // A comparison needs the interface while it is still a wavy line: once the model folds it
  // (strong oscillating shear, or a fit's trial c far too large) remeshing multiplies the markers
  // and one run can take many minutes. 50× the measured markers stops such a run early; the
  // curves keep what was reached, and a fit treats the trial as failed and steps back.
  mp.max_markers = std::min(mp.max_markers, std::max(20000, 50 * mp.markers));
  // The DEM box is much longer than the model scene's own: its h_max/h_min would be far too fine
  // here, so the comparison uses the default mesh for L = Lx and the measured markers.
  mp.h_max = mp.h_min = 0;

  // The DEM's parameters: this case's, or those of the stored run (its resolved case.toml).
  const DemParams dp = spec.dem ? *spec.dem
                                : *load_case((fs::path(cp.dem_run) / "case.toml").string(), {}, true).dem;
  ShearProtocol prescribed = (spec.model && !base_model.shear_from_dem && !base_model.shear.empty())
                                 ? base_model.shear
                                 : prescribed_shear(dp);
  ShearProtocol measured = ShearProtocol::from_csv(dem.dir + "/series.csv", "delta_v");

  module_folder(report.folder, "compare");
  json out;
  out["mode"] = m;
  out["mode_at_cap"] = mode_at_cap;
  if (mode_at_cap)
    out["note"] =
        "the compared mode m = " + std::to_string(m) +
        " is the DEM's dominant one and the last analysed (analysis.modes = " +
        std::to_string(dem_analysis.modes) +
        "): the selected wavelength may be shorter than analysed; raise analysis.modes or set compare.mode";
  out["k"] = mp.k;
  out["window"] = {times.front(), times.back()};
  const Curve dem_total_n = normalise(dem_total, times.front(), times.back());
  const Curve dem_mode_n = normalise(dem_mode, times.front(), times.back());

  struct Variant {
    std::string name;
    ShearProtocol shear;
    ModelCurves curves;
  };
  std::vector<Variant> variants;
  if (cp.shear != "prescribed") variants.push_back({"measured", measured, {}});
  if (cp.shear != "measured") variants.push_back({"prescribed", prescribed, {}});

  // Fit c (and delta) to the DEM's early growth of the total amplitude, in cm.
  const double fit_end = cp.fit_t1 > 0 ? cp.fit_t1 : times.front() + (times.back() - times.front()) / 3.0;
  std::vector<double> fit_times;
  std::vector<double> fit_data;
  for (std::size_t i = 0; i < times.size(); ++i)
    if (times[i] <= fit_end + 1e-12) {
      fit_times.push_back(times[i]);
      fit_data.push_back(dem_total.a[i]);
    }
  json fit_json;
  if ((cp.fit_c || cp.fit_delta || cp.fit_k) && fit_times.size() >= 3) {
    ModelParams fp = mp;
    fp.shear = variants.front().shear;
    // A fit needs tens of model runs; 1e-4 relative is far below the DEM's amplitude noise (a few
    // % of the amplitude) and, with a measured Δv(t) that kinks every series sample, ~10× cheaper
    // than 1e-6 (full Fig. 1a: 3 min instead of over 20).
    fp.rtol = std::max(fp.rtol, 1e-4);
    fp.atol = std::max(fp.atol, 1e-6);
    ParameterFit fit;
    if (cp.fit_k) {
      // k = 2 pi m' / Lx over the modes m - 3 ... m + 3 around the DEM's compared mode m.
      const ModeScan scan = scan_model_mode(fp, initial, fit_times, fit_data, cp.fit_c, cp.fit_delta, m - 3, m + 3,
                                            aparams);
      std::ostringstream ks;
      ks << "mode,k,rms_cm\n";
      json kj = json::array();
      for (std::size_t q = 0; q < scan.modes.size(); ++q) {
        const double kq = 2 * M_PI * scan.modes[q] / initial.L;
        ks << scan.modes[q] << "," << kq << "," << (std::isfinite(scan.rms[q]) ? std::to_string(scan.rms[q]) : "") << "\n";
        kj.push_back({{"mode", scan.modes[q]}, {"k", kq}, {"rms_cm", finite_or_null(scan.rms[q])}});
      }
      write_file_atomic(report.path("compare/k_scan.csv"), ks.str());
      fit_json["k_scan"] = kj;
      fit = scan.best;
      if (scan.best_mode > 0) {
        mp.k = 2 * M_PI * scan.best_mode / initial.L;
        fit_json["k"] = mp.k;
        fit_json["k_mode"] = scan.best_mode;
        // One mode step either side is the resolution of a k fitted in a periodic box.
        fit_json["k_err"] = 2 * M_PI / initial.L;
      } else {
        fit.ok = false;
        fit.message = "no mode m - 3 ... m + 3 could be fitted";
      }
    } else {
      fit = fit_model(fp, initial, fit_times, fit_data, cp.fit_c, cp.fit_delta, m, aparams);
    }
    fit_json["ok"] = fit.ok;
    fit_json["shear"] = variants.front().name;
    fit_json["window"] = {fit_times.front(), fit_times.back()};
    if (!fit.message.empty()) fit_json["message"] = fit.message;
    std::ostringstream csv;
    csv << "parameter,value,error\n";
    std::size_t i = 0;
    if (fit.ok) {
      if (cp.fit_c) {
        fit_json["c"] = fit.values[i];
        fit_json["c_err"] = fit.errors[i];
        csv << "c," << fit.values[i] << "," << fit.errors[i] << "\n";
        mp.c = fit.values[i++];
      }
      if (cp.fit_delta) {
        fit_json["delta"] = fit.values[i];
        fit_json["delta_err"] = fit.errors[i];
        csv << "delta," << fit.values[i] << "," << fit.errors[i] << "\n";
        mp.delta = fit.values[i++];
      }
      fit_json["rms_cm"] = fit.rms;
      if (cp.fit_k) csv << "k," << mp.k << "," << 2 * M_PI / initial.L << "\n";
    }
    write_file_atomic(report.path("compare/fit.csv"), csv.str());
  } else {
    fit_json["ok"] = false;
    fit_json["message"] = "no fit asked, or fewer than 3 frames in the fit window";
  }
  out["fit"] = fit_json;

  // The comparison runs with the fitted parameters.
  for (auto& v : variants) {
    ModelParams q = mp;
    q.shear = v.shear;
    v.curves = model_curves(q, initial, times, m, aparams);
    json& j = out[v.name];
    if (!v.curves.ok) {
      j["ok"] = false;
      j["message"] = v.curves.stop_reason.empty() ? "model run failed" : v.curves.stop_reason;
      continue;
    }
    j["ok"] = true;
    if (!v.curves.stop_reason.empty()) j["stop_reason"] = v.curves.stop_reason;
    j["rms_total"] = finite_or_null(rms_difference(dem_total_n, normalise(v.curves.total, times.front(), times.back()),
                                                   times.front(), times.back()));
    j["rms_mode"] = finite_or_null(rms_difference(dem_mode_n, normalise(v.curves.mode, times.front(), times.back()),
                                                  times.front(), times.back()));
  }

  // CSV: every curve at the DEM frame times, raw (cm) and normalised.
  std::ostringstream csv;
  csv.precision(10);
  csv << "t,dem_amplitude,dem_mode_amplitude,dem_amplitude_norm,dem_mode_norm";
  for (const auto& v : variants)
    csv << ",model_" << v.name << "_amplitude,model_" << v.name << "_mode_amplitude,model_" << v.name
        << "_amplitude_norm,model_" << v.name << "_mode_norm";
  csv << "\n";
  auto cell = [](double x) { return std::isfinite(x) ? std::to_string(x) : std::string(); };
  for (std::size_t i = 0; i < times.size(); ++i) {
    csv << times[i] << "," << cell(dem_total.a[i]) << "," << cell(dem_mode.a[i]) << "," << cell(dem_total_n.a[i]) << ","
        << cell(dem_mode_n.a[i]);
    for (const auto& v : variants) {
      if (!v.curves.ok) {
        csv << ",,,,";
        continue;
      }
      const Curve tn = normalise(v.curves.total, times.front(), times.back());
      const Curve mn = normalise(v.curves.mode, times.front(), times.back());
      csv << "," << cell(interpolate(v.curves.total, times[i])) << "," << cell(interpolate(v.curves.mode, times[i])) << ","
          << cell(interpolate(tn, times[i])) << "," << cell(interpolate(mn, times[i]));
    }
    csv << "\n";
  }
  write_file_atomic(report.path("compare/amplitudes.csv"), csv.str());

  PlotSpec plot;
  plot.title = "interface growth: DEM and model (each normalised to 1 in the window)";
  plot.xlabel = "t (s)";
  plot.ylabel = "normalised amplitude";
  plot.series.push_back(Series{"DEM total", dem_total_n.t, dem_total_n.a, Series::LinePoints, 0});
  plot.series.push_back(Series{"DEM mode m = " + std::to_string(m), dem_mode_n.t, dem_mode_n.a, Series::LinePoints, 1});
  int color = 2;
  for (const auto& v : variants) {
    if (!v.curves.ok) continue;
    const Curve tn = normalise(v.curves.total, times.front(), times.back());
    const Curve mn = normalise(v.curves.mode, times.front(), times.back());
    Series a{"model (" + v.name + " shear) total", tn.t, tn.a, Series::Line, color};
    Series b{"model (" + v.name + " shear) mode", mn.t, mn.a, Series::Line, color++};
    b.dashed = true;
    plot.series.push_back(a);
    plot.series.push_back(b);
  }
  write_line_plot(plot, report.path("compare/amplitudes.png"));
  report.add("compare/amplitudes.png", "Growth of the interface modulation: DEM against the model (normalised)");

  // The last DEM frame with the model interface (first variant) drawn over it.
  for (const auto& v : variants) {
    if (!v.curves.ok || v.curves.snapshots.empty()) continue;
    const InterfaceCurve& c = v.curves.snapshots.back();
    std::vector<double> cy(c.Y);
    for (auto& y : cy) y += mean_h;
    std::size_t f = first;
    for (std::size_t i = first; i < frames.size(); ++i)
      if (std::fabs(frames[i].time - c.time) < std::fabs(frames[f].time - c.time)) f = i;
    SnapshotStyle style;
    style.heavy_species = aparams.heavy_species;
    style.strips = frames[f].Lx > 100 ? 4 : (frames[f].Lx > 40 ? 2 : 1);
    style.title = "DEM at t = " + time_label(frames[f].time) + " s with the model interface (" + v.name + " shear)";
    write_configuration_with_curve_png(frames[f], c.X, cy, style, report.path("compare/overlay.png"));
    report.add("compare/overlay.png", "DEM snapshot with the model interface (black) at the same time");
    break;
  }
  return out;
}

void work_precision_plot(const std::vector<WorkPrecisionRow>& rows, Report& report) {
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
    for (const auto& r : rows)
      if (r.method == m && r.interface_wall_s > 0) {
        if (r.interface_error > 0) s.x.push_back(r.interface_wall_s), s.y.push_back(r.interface_error);
        if (r.mode_error > 0) d.x.push_back(r.interface_wall_s), d.y.push_back(r.mode_error);
      }
    plot.series.push_back(s);
    plot.series.push_back(d);
  }
  write_line_plot(plot, report.path("model/work_precision.png"));
  report.add("model/work_precision.png", "Work-precision of the model: error of the remeshed interface against a run at rtol 1e-12 (one point per rtol; the ODE-only error is in work_precision.csv)");
}

}  // namespace

int run_case(const CaseSpec& spec, const RunOptions& opt) {
  // Everything that can be refused is refused before the report folder is touched.
  if (!opt.shard.empty()) parse_shard(opt.shard);
  if (spec.sweep && !opt.sweep_point) validate_sweep_points(spec, opt.overrides);
  FolderOptions fo;
  fo.out_dir = opt.out_dir;
  fo.resume = opt.resume;
  fo.force = opt.force;
  const ReportFolder folder = prepare_report_folder(spec.name, fo, spec.resolved_text, spec.hash);
  const auto start = std::chrono::steady_clock::now();
  json summary;
  summary["case"] = spec.name;
  summary["case_file"] = spec.file;
  summary["granmix_version"] = version_string();
  summary["git_commit"] = git_commit();
  summary["seed"] = spec.seed;
  summary["parameters"] = toml_to_json(spec.doc);
  json modules = json::array(), wall = json::object(), results = json::object();
  Report report{folder.path, {}};

  if (spec.sweep && !opt.sweep_point) {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_sweep(spec, opt, folder.path);
    wall["sweep"] = seconds_since(t0);
    modules.push_back("sweep");
    if (rc != 0) return rc;  // no summary.json: the sweep is not finished
    if (fs::exists(report.path("phase_diagram.png")))
      report.add("phase_diagram.png", "Late-stage states in the (phi_b, phi_s) plane, drawn like the paper's Fig. 3a");
    if (fs::exists(report.path("lambda.png")))
      report.add("lambda.png", "Stripe wavelength at late times against the swept parameter (Fig. 3b, c)");
    results["sweep"]["points"] = sweep_points(*spec.sweep).size();
    const json spread = sweep_headline_spread(folder.path);  // e.g. over seeds: realisations
    if (!spread.empty()) results["sweep"]["spread"] = spread;
  } else {
    if (spec.dem) install_stop_handlers();  // only the DEM checkpoints on a signal
    // The run's threads, resolved as the DEM resolves them (--threads, [dem] threads, OpenMP).
    const int threads = resolved_threads(opt.threads > 0 ? opt.threads : spec.dem ? spec.dem->threads : 0);
    // With two threads or more the model runs on its own thread: during the DEM when it does not
    // read the DEM's Δv (Fig. 1a: its 15–18 s of model cost the DEM ≈ 5–6 s on one thread instead
    // of two), else beside the comparison (which starts models from the DEM's interface).
    // (Not beside a DEM work-precision ladder, whose runs after the DEM take every thread.)
    const bool model_during_dem =
        spec.model && spec.dem && !spec.model->shear_from_dem && threads >= 2 && !spec.dem_work_precision;
    const bool beside = spec.model && threads >= 2 && (model_during_dem || spec.compare);
    // GSL's handler is one global: with it off before the threads start, the modules' local
    // off/restore pairs cannot restore GSL's aborting default while the other thread needs it off.
    if (beside) gsl_set_error_handler_off();
    ModelParams mparams;
    std::string model_dir;
    ModelRunOptions mo;
    std::unique_ptr<Progress> model_progress;
    ModelBeside model_state;
    // The result and its wall seconds. Declared after what the model's thread reads, so that
    // leaving by an exception waits for that thread (the future's destructor) before those go.
    std::future<std::pair<ModelResult, double>> model_run;
    // Leaving early (an exception from any module, a [compare] without frames, an interrupted
    // DEM's return) stops a model running beside, so that the future's destructor does not wait
    // for a whole model run; a finished run has collected the model already. Declared after the
    // future: it acts first.
    struct StopModel {
      ModelBeside& state;
      ~StopModel() { state.stop = true; }
    } stop_model{model_state};
    const auto start_model = [&] {
      model_dir = module_folder(folder.path, "model");
      mo.out_dir = model_dir;
      model_progress = std::make_unique<Progress>("model " + spec.name, opt.quiet);
      mo.on_progress = [p = model_progress.get(), st = &model_state](double t, double t_end) {
        st->percent = t_end > 0 ? static_cast<int>(100 * std::min(1.0, t / t_end)) : 100;
        // During the DEM its progress line shows the model's (two lines in place would fight).
        if (!st->dem_running) p->update(t, t_end, 0.0, "");
      };
      mo.should_stop = [st = &model_state] { return st->stop.load(); };
      model_state.running = beside;
      const auto body = [&mparams, &mo, &model_state, own_thread = beside] {
        const ModelEnded ended{model_state};
        if (own_thread) leave_first_place();  // (deferred, it runs on the main thread)
        const auto t0 = std::chrono::steady_clock::now();
        ModelResult r = run_model(mparams, mo);
        return std::make_pair(std::move(r), seconds_since(t0));
      };
      model_run = std::async(beside ? std::launch::async : std::launch::deferred, body);
    };
    if (model_during_dem) {
      mparams = *spec.model;
      model_state.dem_running = true;
      start_model();
    }
    DemOutcome dem;
    if (spec.dem) {
      modules.push_back("dem");
      dem = run_dem_module(spec, opt, folder.resuming, report, results, wall,
                           model_during_dem ? &model_state : nullptr);
      model_state.dem_running = false;
      if (dem.interrupted) {
        std::cerr << "granmix: interrupted; checkpoint written. Continue with: granmix run " << spec.file
                  << " -o " << folder.path << " --resume\n";
        return 1;
      }
    } else {
      std::string stored = spec.analysis_dem_run;
      if (stored.empty() && spec.compare) stored = spec.compare->dem_run;
      if (!stored.empty()) {
        dem.dir = (fs::path(stored) / "dem").string();
        dem.frames = read_xyz_frames(dem.dir + "/frames.xyz");
      }
    }

    AnalysisParams aparams = spec.analysis ? *spec.analysis : AnalysisParams{};
    if (spec.dem_work_precision) {
      modules.push_back("dem_work_precision");
      const auto t0 = std::chrono::steady_clock::now();
      if (!opt.quiet) std::cerr << "dem work-precision: " << spec.dem_work_precision->dts.size() + 1 << " runs\n";
      const auto rows = dem_work_precision(*spec.dem, *spec.dem_work_precision, aparams);
      const std::string dir = module_folder(folder.path, "dem");
      write_file_atomic(dir + "/work_precision.csv", dem_work_precision_csv(rows, *spec.dem));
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
        wp.push_back({{"dt", r.label}, {"dt_s", r.dt}, {"wall_s", r.wall_s}, {"max_error", finite_or_null(r.max_error)}});
      }
      plot.series = {maxe, rest, ke, dva, ifa};
      write_line_plot(plot, report.path("dem/work_precision.png"));
      report.add("dem/work_precision.png", "DEM work-precision: relative error of each observable against wall time, one point per dt");
      summary["dem_work_precision"] = wp;
      results["dem_work_precision"]["rungs"] = rows.size() - 1;
      wall["dem_work_precision"] = seconds_since(t0);
    }
    AnalysisResult dem_analysis;
    bool have_dem_analysis = false;
    if ((spec.analysis || spec.compare) && !dem.frames.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::string dir = spec.analysis ? module_folder(folder.path, "analysis") : std::string();
      dem_analysis = analyze_frames(dem.frames, aparams, dir);
      have_dem_analysis = true;
      if (spec.analysis) {
        modules.push_back("analysis");
        wall["analysis"] = seconds_since(t0);
        results["analysis"] = analysis_summary(dem_analysis);
        analysis_plots(dem_analysis, report, "DEM");
      }
    }

    // The model module and the comparison are independent (the comparison starts the model from
    // the DEM's interface). Each writes its own files; the figures are listed in the same order
    // whether the model ran beside the DEM, beside the comparison, or after.
    if (spec.compare && (!have_dem_analysis || dem.frames.size() < 3))  // before the model starts
      throw schema::InputError(spec.file +
                               ": [compare] needs a DEM run with at least 3 frames (set dem.dump_every)");
    if (spec.model) {
      modules.push_back("model");
      if (!model_during_dem) {
        mparams = *spec.model;
        if (mparams.shear_from_dem) {
          if (dem.dir.empty())
            throw schema::InputError(
                spec.file + ": model.shear.protocol = \"dem\" needs a [dem] section (or compare.dem_run)");
          mparams.shear = ShearProtocol::from_csv(dem.dir + "/series.csv", mparams.shear_column);
        }
        start_model();
      }
    }
    const auto finish_model = [&] {
      auto [r, seconds] = model_run.get();  // runs it here when not beside; rethrows its error
      model_progress->done();
      wall["model"] = seconds;
      results["model"] = model_summary(r);
      model_pictures(mparams, r, report, "model", "model");
      if (!r.completed) std::cerr << "granmix: model stopped early: " << r.stop_reason << "\n";
      if (!mparams.wp_methods.empty()) {
        const auto tw = std::chrono::steady_clock::now();
        const auto rows = work_precision(mparams, mparams.wp_methods, mparams.wp_rtols);
        write_work_precision_csv(rows, model_dir + "/work_precision.csv");
        work_precision_plot(rows, report);
        wall["model_work_precision"] = seconds_since(tw);
        json wp = json::array();
        for (const auto& row : rows)
          wp.push_back({{"method", row.method}, {"rtol", row.rtol}, {"steps", row.steps}, {"rhs_evals", row.rhs_evals},
                        {"wall_s", row.wall_s}, {"error", row.error >= 0 ? json(row.error) : json()},
                        {"error_kind", row.error_kind},
                        {"interface_error", row.interface_error >= 0 ? json(row.interface_error) : json()},
                        {"mode_error", row.mode_error >= 0 ? json(row.mode_error) : json()}});
        results["model_work_precision"]["runs"] = rows.size();
        summary["work_precision"] = wp;
      }
    };
    if (spec.model && !(beside && spec.compare)) finish_model();

    if (spec.compare) {
      modules.push_back("compare");
      const auto t0 = std::chrono::steady_clock::now();
      Report compare_report{report.folder, {}};
      results["compare"] = run_compare(spec, dem, dem_analysis, aparams, mparams, compare_report);
      if (results["compare"].value("mode_at_cap", false))
        std::cerr << "granmix: compare: " << results["compare"]["note"].get<std::string>() << "\n";
      wall["compare"] = seconds_since(t0);
      if (beside) finish_model();  // its figures first, as in a run one after the other
      const auto& more = compare_report.figures;
      report.figures.insert(report.figures.end(), more.begin(), more.end());
    }
  }

  wall["total"] = seconds_since(start);
  summary["modules"] = modules;
  summary["wall_s"] = wall;
  summary["results"] = results;
  write_report_md(folder.path, "granmix report: " + spec.name, summary, report.figures);
  write_summary(folder.path, summary);  // last: its presence means the run finished
  std::cout << "report: " << folder.path << "/report.md\n";
  return 0;
}

int gather_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir, bool quiet) {
  const int n = summarise_sweep(dirs, out_dir);
  if (!quiet) std::cerr << "gathered " << n << " finished points into " << out_dir << "\n";
  std::cout << "sweep summary: " << out_dir << "/sweep.csv\n";
  return 0;
}

}  // namespace granmix
