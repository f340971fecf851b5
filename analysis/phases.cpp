// Segregation order parameters, stationarity and the phase label of a run (see phases.hpp).
// Cost per frame: one cell-list pass at the contact cutoff and one 1D kernel sum; g(r) and psi6
// only over the final frames.
#include "analysis/phases.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "analysis/neighbours.hpp"
#include "analysis/serial_correlation.hpp"
#include "continuum/coarse_grain.hpp"

namespace granmix {

namespace {
// A profile's mean, the mean of its values' noise variances, and its variance about its own mean
// divided by n − ddof: what C and B are made of.
struct ProfileMoments {
  double mean = 0.0, noise = 0.0, var = 0.0;
};
ProfileMoments profile_moments(const std::vector<double>& value, const std::vector<double>& noise_var, int ddof) {
  ProfileMoments m;
  const std::size_t n = value.size();
  for (std::size_t j = 0; j < n; ++j) {
    m.mean += value[j];
    m.noise += noise_var[j];
  }
  m.mean /= n;
  m.noise /= n;
  for (std::size_t j = 0; j < n; ++j) m.var += (value[j] - m.mean) * (value[j] - m.mean);
  m.var /= static_cast<double>(n) - ddof;
  return m;
}

// B of the module comment: round(Ly / band_cell) equal layers between the walls; each layer's
// noise is the variance of an area-weighted share of independently labelled grains,
// q Σa² / (Σa)², as the stripe profile's. Layers with no grain are left out.
double band_contrast(const Configuration& c, int heavy_species, double band_cell) {
  if (!(c.Ly > 0)) return 0.0;
  const int ny = std::max(2, static_cast<int>(std::lround(c.Ly / band_cell)));
  std::vector<double> area(ny, 0.0), heavy(ny, 0.0), area2(ny, 0.0);
  double total = 0.0, total_heavy = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double a = M_PI * c.radius[i] * c.radius[i];
    const int j = std::clamp(static_cast<int>(std::floor(c.y[i] / c.Ly * ny)), 0, ny - 1);
    area[j] += a;
    area2[j] += a * a;
    total += a;
    if (c.species[i] == heavy_species) {
      heavy[j] += a;
      total_heavy += a;
    }
  }
  const double cbar = total > 0 ? total_heavy / total : 0.0, q = cbar * (1.0 - cbar);
  if (q < 1e-12) return 0.0;
  std::vector<double> share, noise;
  for (int j = 0; j < ny; ++j) {
    if (!(area[j] > 0)) continue;
    share.push_back(heavy[j] / area[j]);
    noise.push_back(q * area2[j] / (area[j] * area[j]));
  }
  if (share.size() < 2) return 0.0;
  // About the layers' own mean the variance falls short by (n − 1)/n (8 layers: 12.5 %), which
  // would make the noise subtraction erase weak bands: the unbiased form (ddof 1).
  const ProfileMoments m = profile_moments(share, noise, 1);
  return std::sqrt(std::max(0.0, m.var - m.noise) / q);
}
}  // namespace

SegregationMeasure segregation(const Configuration& c, const PhaseParams& p) {
  SegregationMeasure s;
  const std::size_t n = c.size();
  if (n < 2) return s;
  double r_max = 0.0;
  int n_species = 0;
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, c.radius[i]);
    n_species = std::max(n_species, c.species[i] + 1);
  }
  std::vector<double> count(static_cast<std::size_t>(n_species), 0.0);
  for (std::size_t i = 0; i < n; ++i) count[c.species[i]] += 1.0;
  const double dn = static_cast<double>(n);
  for (double ns : count) s.random_like_fraction += ns * (ns - 1.0) / (dn * (dn - 1.0));

  long long like = 0, pairs = 0;
  const auto all = grains_of(c, -1);
  for_each_pair(c, all, p.neighbour_factor * 2.0 * r_max, [&](int i, int j, double, double, double r) {
    if (r >= p.neighbour_factor * (c.radius[i] + c.radius[j])) return;
    ++pairs;
    if (c.species[i] == c.species[j]) ++like;
  });
  s.pairs = static_cast<int>(pairs);
  if (pairs > 0) {
    s.like_fraction = static_cast<double>(like) / pairs;
    if (s.random_like_fraction < 1.0)
      s.order = (s.like_fraction - s.random_like_fraction) / (1.0 - s.random_like_fraction);
  }

  const int nx = std::max(2, static_cast<int>(std::lround(c.Lx / p.cell)));
  const StripeProfile prof = stripe_profile(c, p.heavy_species, p.kernel_width, nx);
  // ≈ 640 columns on the full tray: the (n − 1)/n of the plain variance is negligible here.
  const ProfileMoments m = profile_moments(prof.c, prof.noise_var, 0);
  const double q = m.mean * (1.0 - m.mean);
  if (q > 1e-12) {
    s.contrast_raw = std::sqrt(m.var / q);
    s.contrast = std::sqrt(std::max(0.0, m.var - m.noise) / q);
  }
  s.band_contrast = band_contrast(c, p.heavy_species, p.band_cell);
  const StripeSpectrum spec = stripe_spectrum(prof.c, c.Lx);
  s.lambda_ok = spec.ok;
  s.lambda_peak = spec.lambda_peak;
  s.lambda_mean = spec.lambda_mean;
  return s;
}

StationarityResult stationarity(const std::vector<double>& t, const std::vector<double>& v,
                                const PhaseParams& p) {
  if (t.size() != v.size()) throw std::invalid_argument("stationarity: t and value lengths differ");
  StationarityResult r;
  if (t.size() < 2) return r;
  const double t_start = t.back() - p.drift_window * (t.back() - t.front());
  std::vector<double> tw, vw;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_start) {
      tw.push_back(t[i]);
      vw.push_back(v[i]);
    }
  if (static_cast<int>(tw.size()) < std::max(3, p.drift_min_frames)) return r;
  double a, b, c00, c01, c11, sumsq;
  if (gsl_fit_linear(tw.data(), 1, vw.data(), 1, tw.size(), &a, &b, &c00, &c01, &c11, &sumsq) != 0) return r;
  r.tested = true;
  r.t_begin = tw.front();
  r.t_end = tw.back();
  r.slope = b;
  // Successive frames share their grains, so Φ's scatter about the line is serially correlated;
  // the slope's error is widened for it (AR(1), as the growth fits' are).
  std::vector<double> res(tw.size());
  for (std::size_t i = 0; i < tw.size(); ++i) res[i] = vw[i] - a - b * tw[i];
  r.slope_err = std::sqrt(std::max(0.0, c11)) * serial_correction_line(tw, res, {}).factor[1];
  r.drift = std::abs(b) * (r.t_end - r.t_begin);
  r.noise = std::sqrt(sumsq / static_cast<double>(tw.size() - 2));
  const bool significant = std::abs(b) > p.drift_sigmas * r.slope_err;
  const bool larger_than_noise = r.drift > p.drift_noise_factor * r.noise;
  r.stationary = !(significant && larger_than_noise);
  return r;
}

PhaseResult classify_run(const std::vector<Configuration>& frames, const PhaseParams& p) {
  if (frames.empty()) throw std::invalid_argument("classify_run: no frames");
  for (std::size_t f = 1; f < frames.size(); ++f)
    if (frames[f].time < frames[f - 1].time)
      throw std::invalid_argument("classify_run: frames are not in time order");
  PhaseResult out;
  const std::size_t nf = frames.size();
  const std::size_t n_final = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::ceil(p.final_fraction * static_cast<double>(nf))));
  RdfAccumulator rdf(p.crystal_species, p.gr_r_max, p.gr_bin, p.gr_local_radius);
  SegregationMeasure sum;
  int lambda_frames = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const SegregationMeasure s = segregation(frames[f], p);
    out.times.push_back(frames[f].time);
    out.order.push_back(s.order);
    out.contrast.push_back(s.contrast);
    if (f + n_final < nf) continue;
    // Final state: averages over the last n_final frames.
    sum.like_fraction += s.like_fraction;
    sum.random_like_fraction += s.random_like_fraction;
    sum.order += s.order;
    sum.pairs += s.pairs;
    sum.contrast_raw += s.contrast_raw;
    sum.contrast += s.contrast;
    sum.band_contrast += s.band_contrast;
    if (s.lambda_ok) {
      sum.lambda_peak += s.lambda_peak;
      sum.lambda_mean += s.lambda_mean;
      ++lambda_frames;
    }
    rdf.add(frames[f]);
    const Psi6 psi = hexatic_order(frames[f], p.crystal_species, p.psi6_cutoff);
    out.psi6.local += psi.local / n_final;
    out.psi6.global += psi.global / n_final;
    out.psi6.ordered_fraction += psi.ordered_fraction / n_final;
  }
  const double k = static_cast<double>(n_final);
  out.final_state.like_fraction = sum.like_fraction / k;
  out.final_state.random_like_fraction = sum.random_like_fraction / k;
  out.final_state.order = sum.order / k;
  out.final_state.pairs = static_cast<int>(sum.pairs / k);
  out.final_state.contrast_raw = sum.contrast_raw / k;
  out.final_state.contrast = sum.contrast / k;
  out.final_state.band_contrast = sum.band_contrast / k;
  out.final_state.lambda_ok = lambda_frames > 0;
  if (lambda_frames > 0) {
    out.final_state.lambda_peak = sum.lambda_peak / lambda_frames;
    out.final_state.lambda_mean = sum.lambda_mean / lambda_frames;
  }
  out.gr = rdf.result();
  out.structure = classify_structure(out.gr, p.gr_min_prominence);
  out.crystal = out.structure.crystal;
  out.stripes = out.final_state.contrast >= p.contrast_min && out.final_state.order >= p.segregation_min;
  out.drift = stationarity(out.times, out.order, p);
  out.mobility = species_mobility(frames, p.crystal_species);
  out.mobility_tested = nf >= 2 && out.mobility.grains > 0;
  out.blocked = out.mobility_tested && out.mobility.final_in_diameters() < p.blocked_displacement;
  WavelengthParams wp;
  wp.heavy_species = p.heavy_species;
  wp.kernel_width = p.kernel_width;
  wp.cell = p.cell;
  wp.window = p.lambda_window;
  wp.shuffles = p.lambda_shuffles;
  wp.false_alarm = p.lambda_false_alarm;
  out.wavelength = stripe_wavelength(frames, wp);
  if (out.blocked)
    out.label = "glassy";
  else if (out.stripes)
    out.label = out.crystal ? "stripes-crystal" : "stripes-fluid";
  else if (out.final_state.order >= p.segregation_min && out.final_state.band_contrast >= p.contrast_min)
    out.label = out.crystal ? "bands-crystal" : "bands-fluid";
  else if (out.final_state.order >= p.segregation_min)
    out.label = out.crystal ? "clusters-crystal" : "clusters-fluid";
  else
    out.label = out.crystal ? "mixed-crystal" : "mixed-fluid";
  return out;
}

std::vector<std::pair<std::string, double>> phase_numbers(const PhaseResult& r) {
  const auto& f = r.final_state;
  const StripeWavelength& w = r.wavelength;
  std::vector<std::pair<std::string, double>> v = {
      {"segregation_order", f.order},     {"segregation_order_initial", r.order.front()},
      {"like_fraction", f.like_fraction}, {"random_like_fraction", f.random_like_fraction},
      {"contrast", f.contrast},           {"contrast_raw", f.contrast_raw},
      {"band_contrast", f.band_contrast}};
  if (w.ok) v.emplace_back("lambda_moment", w.lambda_moment);  // lambda itself is the summary's headline
  v.emplace_back("lambda_frames", w.frames);
  v.emplace_back("lambda_signal_to_noise", w.peak_signal_to_noise);
  v.emplace_back("lambda_threshold", w.detection_threshold);
  if (f.lambda_ok) {
    v.emplace_back("lambda_peak", f.lambda_peak);
    v.emplace_back("lambda_mean", f.lambda_mean);
  }
  v.emplace_back("stripes", r.stripes ? 1.0 : 0.0);
  v.emplace_back("crystal", r.crystal ? 1.0 : 0.0);
  v.emplace_back("blocked", r.blocked ? 1.0 : 0.0);
  v.emplace_back("mobility_tested", r.mobility_tested ? 1.0 : 0.0);
  v.emplace_back("displacement_rms", r.mobility.final_rms());
  v.emplace_back("displacement_in_diameters", r.mobility.final_in_diameters());
  v.emplace_back("peak_at_D", r.structure.peak_at_D ? 1.0 : 0.0);
  v.emplace_back("peak_at_sqrt3D", r.structure.peak_at_sqrt3D ? 1.0 : 0.0);
  v.emplace_back("peak_at_2D", r.structure.peak_at_2D ? 1.0 : 0.0);
  v.emplace_back("psi6_local", r.psi6.local);
  v.emplace_back("psi6_global", r.psi6.global);
  v.emplace_back("drift_tested", r.drift.tested ? 1.0 : 0.0);
  v.emplace_back("stationary", r.drift.stationary ? 1.0 : 0.0);
  if (r.drift.tested) {
    v.emplace_back("drift_slope", r.drift.slope);
    v.emplace_back("drift_slope_err", r.drift.slope_err);
    v.emplace_back("drift", r.drift.drift);
    v.emplace_back("drift_noise", r.drift.noise);
  }
  return v;
}

}  // namespace granmix
