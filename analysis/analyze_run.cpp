// Driver of the run analysis (see analyze_run.hpp): one pass over the frames with a single reused
// FFTW plan for h(x), then the per-mode fits, the phase classification and the CSV files.
#include "analysis/analyze_run.hpp"

#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/join.hpp"
#include "continuum/coarse_grain.hpp"
#include "continuum/extract.hpp"

namespace granmix {
namespace {
constexpr double kPi = 3.14159265358979323846;

// A CSV field: the number, or empty when it is not finite (results never contain NaN or Inf).
std::string num(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s << std::setprecision(12) << v;
  return s.str();
}

std::string join(const std::string& dir, const std::string& name) {
  if (dir.empty() || dir.back() == '/') return dir + name;
  return dir + "/" + name;
}

void write_modes(const AnalysisResult& r, const std::string& path) {
  AtomicFile f(path);
  f << "t";
  for (int m = 1; m <= r.modes; ++m) f << ",m" << m;
  f << "\n";
  for (std::size_t i = 0; i < r.times.size(); ++i) {
    f << num(r.times[i]);
    for (double a : r.amplitudes[i]) f << "," << num(a);
    f << "\n";
  }
  f.commit();
}

void write_growth(const AnalysisResult& r, const std::string& path) {
  AtomicFile f(path);
  f << "mode,k,sigma,sigma_err,r2,t_begin,t_end,points,ok\n";
  for (const auto& g : r.fits) {
    f << g.mode << "," << num(g.k) << ",";
    if (g.ok)
      f << num(g.sigma) << "," << num(g.sigma_err) << "," << num(g.r2) << "," << num(g.t_begin) << ","
        << num(g.t_end) << "," << g.points << ",1\n";
    else
      f << ",,,,,0,0\n";
  }
  f.commit();
}

void fit_growth_models(AnalysisResult& r) {
  for (int m = 1; m <= r.modes; ++m) {
    std::vector<double> A(r.times.size());
    for (std::size_t i = 0; i < r.times.size(); ++i) A[i] = r.amplitudes[i][m - 1];
    r.logistic.push_back(fit_logistic(r.times, A));
    r.linear.push_back(fit_linear_growth(r.times, A));
  }
}

void write_growth_models(const AnalysisResult& r, const std::string& path) {
  AtomicFile f(path);
  f << "mode,logistic_ok,K,K_err,A0,A0_err,sigma,sigma_err,rms_log,linear_ok,a,a_err,b,b_err,r2\n";
  for (int m = 1; m <= r.modes; ++m) {
    const LogisticFit& l = r.logistic[m - 1];
    const LinearGrowthFit& g = r.linear[m - 1];
    f << m << "," << (l.ok ? 1 : 0) << ",";
    if (l.ok)
      f << num(l.K) << "," << num(l.K_err) << "," << num(l.A0) << "," << num(l.A0_err) << "," << num(l.sigma)
        << "," << num(l.sigma_err) << "," << num(l.rms_log);
    else
      f << ",,,,,,";
    f << "," << (g.ok ? 1 : 0) << ",";
    if (g.ok)
      f << num(g.a) << "," << num(g.a_err) << "," << num(g.b) << "," << num(g.b_err) << "," << num(g.r2);
    else
      f << ",,,,";
    f << "\n";
  }
  f.commit();
}

void set_dominant(AnalysisResult& r) {
  r.dominant_mode = dominant_mode(r.fits);
  r.final_largest_mode = dominant_mode_final(r.amplitudes);
  if (r.dominant_mode > 0) {
    const GrowthFit& g = r.fits[r.dominant_mode - 1];
    r.dominant_ok = true;
    r.dominant_k = g.k;
    r.dominant_wavelength = r.L / r.dominant_mode;
    r.dominant_sigma = g.sigma;
    r.dominant_sigma_err = g.sigma_err;
  }
}

}  // namespace

std::vector<GrowthFit> fit_modes(const std::vector<double>& t,
                                 const std::vector<std::vector<double>>& amplitudes, double L,
                                 const AnalysisParams& p, double noise_floor) {
  std::vector<GrowthFit> fits;
  const std::size_t M = amplitudes.empty() ? 0 : amplitudes.front().size();
  WindowCriteria crit;
  crit.tolerance = p.fit_tolerance;
  crit.min_points = p.fit_min_points;
  crit.min_rise = p.fit_min_rise;
  for (std::size_t m = 1; m <= M; ++m) {
    std::vector<double> A(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) A[i] = amplitudes[i][m - 1];
    GrowthFit g;
    if (noise_floor > 0)
      g = fit_exponential_above_floor(t, A, noise_floor, p.window == "given" ? p.t0 : 0.0,
                                      p.window == "given" ? p.t1 : 0.0, crit);
    else
      g = p.window == "given" ? fit_exponential(t, A, p.t0, p.t1) : fit_exponential_auto(t, A, crit);
    g.mode = static_cast<int>(m);
    g.k = 2.0 * kPi * static_cast<double>(m) / L;
    fits.push_back(g);
  }
  return fits;
}

AnalysisResult analyze_frames(const std::vector<Configuration>& frames, const AnalysisParams& p,
                              const std::string& out_dir) {
  if (frames.empty()) throw std::invalid_argument("analyze_frames: no frames");
  AnalysisResult r;
  r.modes = p.modes;
  r.L = frames.front().Lx;
  std::unique_ptr<RealFft> fft;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Configuration& c = frames[f];
    if (c.Lx != r.L) throw std::invalid_argument("analyze_frames: the tray length changes between frames");
    if (f > 0 && c.time < frames[f - 1].time)
      throw std::invalid_argument("analyze_frames: frames are not in time order");
    if (!p.species_names.empty() && c.species_names != p.species_names)
      throw std::invalid_argument("analyze_frames: the frame at t = " + std::to_string(c.time) +
                                  " s numbers its species as (" + join(c.species_names) +
                                  "), the analysis as (" + join(p.species_names) +
                                  "); read the frames in the case's species order");
    const ConcentrationField field = coarse_grain(c, p.heavy_species, p.kernel_width, p.cell);
    const MeasuredInterface mi = extract_interface(field, p.heavy_below);
    if (f == 0) r.noise_floor = shuffled_mode_floor(mi.h);
    if (!fft) {
      if (p.modes > field.nx / 2)
        throw std::invalid_argument("analysis: modes = " + std::to_string(p.modes) +
                                    " exceeds half the number of columns (" + std::to_string(field.nx / 2) +
                                    "); use a smaller cell");
      fft = std::make_unique<RealFft>(field.nx);
    }
    r.times.push_back(c.time);
    r.amplitudes.push_back(mode_amplitudes(*fft, mi.h, p.modes));
    const std::vector<double> prof = stripe_profile(field);
    const StripeSpectrum spec = stripe_spectrum(prof, field.Lx);
    StripeRow row;
    row.t = c.time;
    row.ok = spec.ok;
    row.lambda_peak = spec.lambda_peak;
    row.lambda_mean = spec.lambda_mean;
    if (f + 1 == frames.size()) {
      r.spectrum_k = spec.k;
      r.spectrum_S = spec.S;
      r.final_x = mi.x;
      r.final_h = mi.h;
      r.final_mixing_width = mi.mixing_width;
      r.final_crossings = mi.crossings;
    }
    r.stripes.push_back(row);
  }
  r.fits = fit_modes(r.times, r.amplitudes, r.L, p, r.noise_floor);
  set_dominant(r);
  fit_growth_models(r);

  PhaseParams pp = p.phase;
  pp.heavy_species = p.heavy_species;
  pp.crystal_species = p.gr_species;
  pp.kernel_width = p.kernel_width;
  pp.cell = p.cell;
  pp.gr_r_max = p.gr_r_max;
  pp.gr_bin = p.gr_bin;
  r.phase = classify_run(frames, pp);
  r.has_phase = true;
  // A wavelength is reported only where c(x) varies by more than counting noise (C > 0).
  for (std::size_t f = 0; f < frames.size(); ++f) {
    r.stripes[f].contrast = r.phase.contrast[f];
    if (!(r.stripes[f].contrast > 0.0)) r.stripes[f].ok = false;
  }
  r.gr_r = r.phase.gr.r;
  r.gr_g = r.phase.gr.g;

  if (out_dir.empty()) return r;
  const std::string modes = join(out_dir, "modes.csv"), growth = join(out_dir, "growth.csv"),
                    stripes = join(out_dir, "stripes.csv"), spectrum = join(out_dir, "spectrum_final.csv"),
                    gr = join(out_dir, "gr.csv"), iface = join(out_dir, "interface_final.csv"),
                    models = join(out_dir, "growth_models.csv"), late = join(out_dir, "wavelength.csv"),
                    mobility = join(out_dir, "mobility.csv");
  write_modes(r, modes);
  write_growth(r, growth);
  write_growth_models(r, models);
  {
    const StripeWavelength& w = r.phase.wavelength;
    AtomicFile f(late);
    f << "mode,k,S,S_floor\n";
    for (std::size_t i = 0; i < w.k.size(); ++i)
      f << i + 1 << "," << num(w.k[i]) << "," << num(w.S[i]) << "," << num(w.S_floor[i]) << "\n";
    f.commit();
  }
  {
    AtomicFile f(mobility);
    f << "t,displacement_rms\n";
    for (std::size_t i = 0; i < r.phase.mobility.times.size(); ++i)
      f << num(r.phase.mobility.times[i]) << "," << num(r.phase.mobility.rms[i]) << "\n";
    f.commit();
  }
  {
    AtomicFile f(stripes);
    f << "t,lambda_peak,lambda_mean,contrast\n";
    for (const auto& s : r.stripes)
      f << num(s.t) << "," << (s.ok ? num(s.lambda_peak) : "") << "," << (s.ok ? num(s.lambda_mean) : "")
        << "," << num(s.contrast) << "\n";
    f.commit();
  }
  {
    AtomicFile f(spectrum);
    f << "k,S\n";
    for (std::size_t i = 0; i < r.spectrum_k.size(); ++i)
      f << num(r.spectrum_k[i]) << "," << num(r.spectrum_S[i]) << "\n";
    f.commit();
  }
  {
    AtomicFile f(gr);
    f << "r,g,g_err\n";
    for (std::size_t i = 0; i < r.gr_r.size(); ++i)
      f << num(r.gr_r[i]) << "," << num(r.gr_g[i]) << "," << num(r.phase.gr.g_err[i]) << "\n";
    f.commit();
  }
  {
    AtomicFile f(iface);
    f << "x,h,mixing_width,crossings\n";
    for (std::size_t i = 0; i < r.final_x.size(); ++i)
      f << num(r.final_x[i]) << "," << num(r.final_h[i]) << "," << num(r.final_mixing_width[i]) << ","
        << r.final_crossings[i] << "\n";
    f.commit();
  }
  r.files = {modes, growth, models, stripes, spectrum, gr, iface, late, mobility};
  return r;
}

AnalysisResult analyze_curves(const std::vector<double>& t, const std::vector<std::vector<double>>& x,
                              const std::vector<std::vector<double>>& h, double L, const AnalysisParams& p,
                              const std::string& out_dir, const std::string& prefix) {
  if (t.size() != x.size() || t.size() != h.size() || t.empty())
    throw std::invalid_argument("analyze_curves: t, x and h must have the same, non-zero length");
  if (p.modes > p.curve_points / 2)
    throw std::invalid_argument("analyze_curves: modes exceeds curve_points / 2");
  AnalysisResult r;
  r.modes = p.modes;
  r.L = L;
  RealFft fft(p.curve_points);
  for (std::size_t s = 0; s < t.size(); ++s) {
    if (s > 0 && t[s] < t[s - 1]) throw std::invalid_argument("analyze_curves: times out of order");
    r.times.push_back(t[s]);
    r.amplitudes.push_back(mode_amplitudes(fft, resample_periodic(x[s], h[s], L, p.curve_points), p.modes));
  }
  r.final_x.resize(p.curve_points);
  for (int j = 0; j < p.curve_points; ++j) r.final_x[j] = j * L / p.curve_points;
  r.final_h = resample_periodic(x.back(), h.back(), L, p.curve_points);
  r.fits = fit_modes(r.times, r.amplitudes, L, p);
  set_dominant(r);
  fit_growth_models(r);
  if (out_dir.empty()) return r;
  const std::string modes = join(out_dir, prefix + "modes.csv"),
                    growth = join(out_dir, prefix + "growth.csv"),
                    models = join(out_dir, prefix + "growth_models.csv");
  write_modes(r, modes);
  write_growth(r, growth);
  write_growth_models(r, models);
  r.files = {modes, growth, models};
  return r;
}

}  // namespace granmix
