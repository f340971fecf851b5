// The model from a measured interface and its fits (see model_fit.hpp).
#include "compare/model_fit.hpp"

#include <algorithm>
#include <cmath>

#include "compare/alignment.hpp"
#include "interface/model_run.hpp"

namespace granmix {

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
                       const std::vector<double>& amplitude, bool fit_c, bool fit_delta, int m,
                       const AnalysisParams& aparams, bool on_mode) {
  std::vector<double> initial_p;
  if (fit_c) initial_p.push_back(mp.c);
  if (fit_delta) initial_p.push_back(mp.delta);
  auto residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    ModelParams q = mp;
    std::size_t i = 0;
    if (fit_c) q.c = p[i++];
    if (fit_delta) q.delta = p[i++];
    const ModelCurves mc = model_curves(q, initial, times, m, aparams);
    const Curve& model = on_mode ? mc.mode : mc.total;
    if (model.a.size() != times.size()) return false;
    for (std::size_t j = 0; j < times.size(); ++j) r[j] = model.a[j] - amplitude[j];
    return true;
  };
  return fit_positive_parameters(residuals, initial_p, times.size(), 40);
}

ModeScan scan_model_mode(const ModelParams& mp, const InterfaceCurve& initial,
                         const std::vector<double>& times, const std::vector<double>& total_amplitude,
                         bool fit_c, bool fit_delta, int m_lo, int m_hi, const AnalysisParams& aparams) {
  ModeScan out;
  double best_rms = INFINITY;
  for (int m = std::max(1, m_lo); m <= m_hi; ++m) {
    ModelParams q = mp;
    q.k = 2 * M_PI * m / initial.L;
    const InterfaceCurve start = aligned_initial(initial, m);  // each mode from its own phase
    ParameterFit f;
    if (fit_c || fit_delta) {
      f = fit_model(q, start, times, total_amplitude, fit_c, fit_delta, m, aparams);
    } else {  // k alone: the residual of the model as given
      const ModelCurves mc = model_curves(q, start, times, m, aparams);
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

}  // namespace granmix
