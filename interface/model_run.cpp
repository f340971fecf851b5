// The model run: advect the marker chain with v_X = Δv(t) tanh(Y/δ), v_Y = c sin(kX) (paper
// Eq. 1), remesh when segments leave [h_min, h_max] (then re-initialise the integrator), record
// amplitude rows and snapshots; a step failure or the marker cap stops the run, keeping the output.
#include "interface/model_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "interface/cvode_advector.hpp"
#include "interface/remesh.hpp"

namespace granmix {

namespace {
constexpr double two_pi = 6.283185307179586476925286766559;

std::vector<double> to_state(const InterfaceCurve& c) {
  std::vector<double> y(2 * c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    y[2 * i] = c.X[i];
    y[2 * i + 1] = c.Y[i];
  }
  return y;
}

void from_state(const std::vector<double>& y, double t, InterfaceCurve* c) {
  const std::size_t n = y.size() / 2;
  c->X.resize(n);
  c->Y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    c->X[i] = y[2 * i];
    c->Y[i] = y[2 * i + 1];
  }
  c->time = t;
}

bool finite_row(const AmplitudeRow& r) {
  return std::isfinite(r.t) && std::isfinite(r.amplitude) && std::isfinite(r.mode_amplitude) &&
         std::isfinite(r.length);
}
}  // namespace

double ModelParams::box_length() const { return L > 0 ? L : two_pi * periods / k; }
double ModelParams::resolved_h_max() const { return h_max > 0 ? h_max : 2.0 * box_length() / markers; }
double ModelParams::resolved_h_min() const { return h_min > 0 ? h_min : resolved_h_max() / 8.0; }

InterfaceCurve initial_curve(const ModelParams& p) {
  const double L = p.box_length();
  if (p.init == "flat") return InterfaceCurve::flat(L, p.markers);
  if (p.init == "sine")
    return InterfaceCurve::sine(L, p.markers, p.init_amplitude,
                                p.init_wavenumber > 0 ? p.init_wavenumber : p.k);
  if (p.init == "file") return InterfaceCurve::from_file(p.init_file, L);
  throw std::invalid_argument("model: unknown init '" + p.init + "' (flat, sine or file)");
}

std::string snapshot_file_name(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", t);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return "interface_t" + s + ".csv";
}

void write_curve_csv(const InterfaceCurve& c, const std::string& path) {
  AtomicFile f(path);
  f << "X,Y\n";
  for (std::size_t i = 0; i < c.size(); ++i) f << c.X[i] << ',' << c.Y[i] << '\n';
  f.commit();
}

void write_amplitude_csv(const std::vector<AmplitudeRow>& rows, const std::string& path) {
  AtomicFile f(path);
  f << "t,amplitude,mode_amplitude,length,markers,steps,rhs_evals,psi_error,remesh_error\n";
  for (const AmplitudeRow& r : rows)
    f << r.t << ',' << r.amplitude << ',' << r.mode_amplitude << ',' << r.length << ',' << r.markers << ','
      << r.steps << ',' << r.rhs_evals << ',' << r.psi_error << ',' << r.remesh_error << '\n';
  f.commit();
}

namespace {
ModelResult run_labelled(const ModelParams& params, InterfaceCurve curve, const MaterialLine& line,
                         const ModelRunOptions& options);
}  // namespace

ModelResult run_model(const ModelParams& params, const ModelRunOptions& options) {
  if (params.init == "file") return run_model_from_curve(params, initial_curve(params), options);
  InterfaceCurve c = initial_curve(params);
  const bool sine = params.init == "sine";
  const MaterialLine line =
      MaterialLine::sine(c.L, sine ? params.init_amplitude : 0.0,
                         sine ? (params.init_wavenumber > 0 ? params.init_wavenumber : params.k) : 0.0);
  c.label = c.X;
  c.label_span = c.L;
  return run_labelled(params, std::move(c), line, options);
}

ModelResult run_model_from_curve(const ModelParams& params, InterfaceCurve curve,
                                 const ModelRunOptions& options) {
  if (!(params.t_end > 0) || !(params.output_every > 0))
    throw std::invalid_argument("model: t_end and output_every must be > 0");
  if (!(curve.L > 0)) curve.L = params.box_length();
  validate(curve);
  // Repeated points (a measured interface may have them) give the spline no parameter step.
  InterfaceCurve c;
  c.L = curve.L;
  c.time = curve.time;
  for (std::size_t i = 0; i < curve.size(); ++i)
    if (i == 0 || curve.X[i] != c.X.back() || curve.Y[i] != c.Y.back()) {
      c.X.push_back(curve.X[i]);
      c.Y.push_back(curve.Y[i]);
    }
  while (c.size() > 3 && c.X.back() == c.X[0] + c.L && c.Y.back() == c.Y[0]) {
    c.X.pop_back();
    c.Y.pop_back();
  }
  validate(c);
  const MaterialLine line = MaterialLine::through(c, &c.label);
  c.label_span = line.span();
  return run_labelled(params, std::move(c), line, options);
}

namespace {
// Remesh checks often enough that a segment stretches by at most ~e^0.5 in between: the largest
// velocity gradient is |Δv|/δ (shear) or c k (transverse).
double remesh_check_interval(const ModelParams& params, const KinematicField& field) {
  if (params.remesh_every > 0) return params.remesh_every;
  const double rate = field.shear.bound() / field.delta + field.c * field.k;
  return std::min(params.output_every, rate > 0 ? 0.5 / rate : 1e300);
}

// The run loop makes one cheap pass per check interval: a shear so strong (Δv0 = 1e150) that
// t_end holds more than 1e8 of them would run for ever, and no step limit would stop it.
void check_remesh_budget(const ModelParams& params, double check_dt) {
  constexpr double kMaxChecks = 1e8;
  if (!(params.t_end > kMaxChecks * check_dt)) return;
  std::ostringstream what;
  what << "t_end = " << params.t_end << " s needs " << params.t_end / check_dt << " remesh checks of " << check_dt
       << " s, more than " << kMaxChecks << ": "
       << (params.remesh_every > 0           ? "remesh_every is too small for this t_end"
           : check_dt >= params.output_every ? "output_every is too small for this t_end"
                                             : "the shear (0.5 / (|dv|max / delta + c k)) is too strong for "
                                               "this t_end (or set remesh_every)");
  throw IntegrationError(what.str());
}

// The amplitude rows' times after t0: every output_every, and t0 + t_end.
std::vector<double> output_times(const ModelParams& params, double t0) {
  const double t1 = t0 + params.t_end;
  std::vector<double> outputs;
  for (long j = 1;; ++j) {
    const double t = t0 + j * params.output_every;
    if (t >= t1 * (1 - 1e-12) || j > 100000000) break;
    outputs.push_back(t);
  }
  outputs.push_back(t1);
  return outputs;
}

// The snapshots' times (sorted, distinct): the requested ones within the run, or five evenly.
std::vector<double> snapshot_times(const ModelParams& params, double t0) {
  std::vector<double> snaps;
  if (params.snapshots.empty())
    for (int q = 0; q <= 4; ++q) snaps.push_back(t0 + params.t_end * q / 4.0);
  else
    for (double s : params.snapshots)
      if (s >= 0 && s <= params.t_end) snaps.push_back(t0 + s);
  std::sort(snaps.begin(), snaps.end());
  snaps.erase(std::unique(snaps.begin(), snaps.end()), snaps.end());
  return snaps;
}

// The largest change of ψ of a marker's material point since the initial curve (from its label),
// in units of c/k; −1 where it is not defined (time-dependent shear, markers without labels).
struct PsiCheck {
  const KinematicField& field;
  const MaterialLine& line;
  bool constant;
  double dv, scale;
  PsiCheck(const KinematicField& f, const MaterialLine& l, double t0)
      : field(f),
        line(l),
        constant(f.shear.is_constant()),
        dv(constant ? f.shear(t0) : 0.0),
        scale(f.c > 0 ? f.c / f.k : 1.0) {}
  double operator()(const InterfaceCurve& c) const {
    if (!constant || c.label.size() != c.size()) return -1.0;
    double e = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      double x0, y0;
      line.at(c.label[i], &x0, &y0);
      e = std::max(e, std::fabs(field.psi(c.X[i], c.Y[i], dv) - field.psi(x0, y0, dv)));
    }
    return std::isfinite(e) ? e / scale : -1.0;
  }
};

bool all_finite(const std::vector<double>& y) {
  bool finite = true;
  for (double v : y) finite = finite && std::isfinite(v);
  return finite;
}

// Long on purpose: one event loop whose lambdas (remesh, row, snapshot) share the integrator, the
// curve and the result; the pieces that stand alone are the functions above.
ModelResult run_labelled(const ModelParams& params, InterfaceCurve curve, const MaterialLine& line,
                         const ModelRunOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (!(params.t_end > 0) || !(params.output_every > 0))
    throw std::invalid_argument("model: t_end and output_every must be > 0");
  if (params.insert != "label" && params.insert != "spline")
    throw std::invalid_argument("model: unknown insert '" + params.insert + "' (label or spline)");

  KinematicField field{params.shear, params.c, params.k, params.delta};
  RemeshOptions ro{params.resolved_h_max(), params.resolved_h_min(), params.max_markers};
  IntegratorOptions io{params.rtol, params.atol, params.max_steps, 0.0};
  auto integrator = make_integrator(params.method, field, io);

  const double t0 = curve.time;
  const double t1 = t0 + params.t_end;
  const double check_dt = remesh_check_interval(params, field);
  const std::vector<double> outputs = output_times(params, t0), snaps = snapshot_times(params, t0);

  std::unique_ptr<MarkerPlacer> placer;
  if (params.insert == "label")
    placer = std::make_unique<MarkerPlacer>(line, field, params.method, io, t0, check_dt);
  const PsiCheck psi_error{field, line, t0};
  double remesh_error = 0;
  auto do_remesh = [&](const InterfaceCurve& c) {
    RemeshStats st;
    InterfaceCurve r = remesh(c, ro, &st, placer.get());
    if (std::isfinite(st.max_estimate)) remesh_error = std::max(remesh_error, st.max_estimate);
    if (placer) placer->checkpoint(r);
    return r;
  };

  ModelResult res;
  if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir);
  // The mode at the forcing wavenumber k (n = kL/2π, = periods for the default box).
  const int mode = std::max(1, static_cast<int>(std::lround(params.k * curve.L / two_pi)));
  auto add_row = [&](const InterfaceCurve& c) {
    const IntegratorStats st = integrator->stats();
    AmplitudeRow r{c.time,
                   amplitude(c),
                   mode_amplitude(c, mode),
                   length(c),
                   static_cast<long>(c.size()),
                   st.steps,
                   st.rhs_evals,
                   psi_error(c),
                   remesh_error};
    if (finite_row(r)) {
      res.rows.push_back(r);
      res.max_psi_error = std::max(res.max_psi_error, r.psi_error);
    }
  };
  auto add_snapshot = [&](const InterfaceCurve& c, bool write = true) {
    res.snapshots.push_back(c);
    if (write && !options.out_dir.empty())
      write_curve_csv(c, options.out_dir + "/" + snapshot_file_name(c.time));
    if (options.on_snapshot) options.on_snapshot(c);
  };

  std::size_t next_out = 0, next_snap = 0;
  bool requested = false;  // should_stop said so
  std::vector<double> y;
  try {
    check_remesh_budget(params, check_dt);
    if (params.remesh && needs_remesh(curve, ro, placer.get())) curve = do_remesh(curve);
    y = to_state(curve);
    integrator->reset(t0, y);
    add_row(curve);
    while (next_snap < snaps.size() && snaps[next_snap] <= t0) add_snapshot(curve), ++next_snap;

    // Events closer than eps count as reached, so float round-off in the output and snapshot
    // grids never asks CVODE for a vanishing step (CV_TOO_CLOSE).
    const double eps = 1e-9 * std::max(params.t_end, std::fabs(t1));
    double t = t0;
    while (next_out < outputs.size()) {
      if (options.should_stop && options.should_stop()) {
        res.stop_reason = "stopped on request";
        requested = true;
        break;
      }
      double next_event = outputs[next_out];
      if (next_snap < snaps.size()) next_event = std::min(next_event, snaps[next_snap]);
      // Step by check_dt, but never leave a sliver of less than check_dt/4 before an event.
      const double target = t + check_dt >= next_event - 0.25 * check_dt ? next_event : t + check_dt;
      integrator->advance(target, y);
      t = target;
      from_state(y, t, &curve);
      if (params.remesh && needs_remesh(curve, ro, placer.get())) {
        curve = do_remesh(curve);
        y = to_state(curve);
        integrator->reset(t, y);  // new marker set: CVODE starts afresh (order 1, new history)
      }
      while (next_snap < snaps.size() && snaps[next_snap] <= t + eps) add_snapshot(curve), ++next_snap;
      if (t >= outputs[next_out] - eps) {
        add_row(curve);
        ++next_out;
        if (options.on_progress) options.on_progress(t - t0, params.t_end);
      }
    }
    res.completed = next_out == outputs.size();
  } catch (const IntegrationError& e) {
    res.stop_reason = e.what();
  } catch (const MarkerCapError& e) {
    res.stop_reason = e.what();
  }
  if (!res.completed) {
    // Keep what was computed: the last good state as a final row and snapshot.
    // A failed advance leaves y at the integrator's last good (finite) state.
    if (y.size() == 2 * curve.size() && integrator->time() > curve.time && all_finite(y))
      from_state(y, integrator->time(), &curve);
    res.stop_reason += " — stopped at t = " + std::to_string(curve.time) + " s of " + std::to_string(t1) +
                       " s; output up to there is kept";
    if (res.rows.empty() || res.rows.back().t < curve.time) add_row(curve);
    // A stop on request (the caller is ending) writes no extra snapshot file that a rerun into
    // the same folder would leave behind.
    add_snapshot(curve, !requested);
  }
  if (!options.out_dir.empty()) write_amplitude_csv(res.rows, options.out_dir + "/amplitude.csv");
  res.remesh_error = remesh_error;
  if (placer) res.placement = placer->stats();
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}
}  // namespace

}  // namespace granmix
