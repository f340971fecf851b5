// Late-window stripe spectrum less its shuffled-label floor, and its sub-grid peak (see
// stripe_wavelength.hpp). Cost: (1 + shuffles) stripe profiles per late frame, O(N) each.
#include "analysis/stripe_wavelength.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "analysis/random_mixture.hpp"
#include "analysis/spectrum.hpp"
#include "continuum/coarse_grain.hpp"

namespace granmix {
namespace {
constexpr double kPi = 3.14159265358979323846;

std::vector<double> spectrum_of(const Configuration& c, const WavelengthParams& p, int nx) {
  return stripe_spectrum(stripe_profile(c, p.heavy_species, p.kernel_width, nx).c, c.Lx).S;
}

// Offset of the peak from the grid mode i in (-1/2, 1/2): a parabola through log(signal) at
// i - 1, i, i + 1 when all three are positive, else the centroid of the positive ones.
double peak_offset(const std::vector<double>& sig, std::size_t i) {
  if (i == 0 || i + 1 >= sig.size()) return 0.0;  // m = 1 has no m = 0 neighbour to fit
  const double a = sig[i - 1], b = sig[i], c = sig[i + 1];
  if (a > 0.0 && c > 0.0) {
    const double la = std::log(a), lb = std::log(b), lc = std::log(c);
    const double curvature = la - 2.0 * lb + lc;
    if (curvature < 0.0) return std::clamp(0.5 * (la - lc) / curvature, -0.5, 0.5);
    return 0.0;
  }
  const double wa = std::max(0.0, a), wc = std::max(0.0, c);
  return (wc - wa) / (wa + b + wc);
}
}  // namespace

StripeWavelength wavelength_from_spectra(const std::vector<double>& S, const std::vector<double>& S_floor,
                                         double L, int grid_points, int frames, const WavelengthParams& p) {
  StripeWavelength w;
  const std::size_t n = std::min(S.size(), S_floor.size());
  w.S.assign(S.begin(), S.begin() + static_cast<std::ptrdiff_t>(n));
  w.S_floor.assign(S_floor.begin(), S_floor.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<double> sig(n);
  // On an even grid the last mode (m = nx/2, a wavelength of two grid cells) is the Nyquist
  // mode, whose real amplitude has a heavier tail than the others: it is left out of the search.
  const bool nyquist_last = grid_points % 2 == 0 && n == static_cast<std::size_t>(grid_points / 2);
  const std::size_t searched = nyquist_last && n > 1 ? n - 1 : n;
  std::size_t best = 0;
  double sum = 0.0, sum_k = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    w.k.push_back(2.0 * kPi * static_cast<double>(i + 1) / L);
    sig[i] = S[i] - S_floor[i];
    if (i >= searched) continue;
    if (sig[i] > sig[best]) best = i;
    if (sig[i] > 0.0) {
      sum += sig[i];
      sum_k += w.k[i] * sig[i];
    }
  }
  if (n == 0 || frames < 1 || !(sig[best] > 0.0) || !(S_floor[best] > 0.0)) return w;
  w.peak_signal_to_noise = sig[best] / S_floor[best];
  const double labellings = static_cast<double>(std::max(1, p.shuffles)) * frames;
  w.detection_threshold =
      labellings * std::expm1(std::log(static_cast<double>(searched) / p.false_alarm) / labellings) - 1.0;
  if (w.peak_signal_to_noise < w.detection_threshold) return w;
  w.ok = true;
  w.peak_mode = static_cast<double>(best + 1) + peak_offset(sig, best);
  w.lambda = L / w.peak_mode;
  w.lambda_moment = 2.0 * kPi / (sum_k / sum);
  return w;
}

StripeWavelength stripe_wavelength(const std::vector<Configuration>& frames, const WavelengthParams& p) {
  if (frames.empty()) return {};
  const double t0 = frames.front().time, t1 = frames.back().time;
  const double t_begin = t1 - p.window * (t1 - t0);
  const double L = frames.back().Lx;
  const int nx = std::max(4, static_cast<int>(std::lround(L / p.cell)));
  std::vector<std::vector<double>> S_frames, floor_frames;
  double first_time = t1;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Configuration& c = frames[f];
    if (c.time < t_begin && f + 1 < frames.size()) continue;
    first_time = std::min(first_time, c.time);
    S_frames.push_back(spectrum_of(c, p, nx));
    std::vector<double> floor(S_frames.back().size(), 0.0);
    Configuration shuffled = c;
    for (int s = 0; s < p.shuffles; ++s) {
      shuffle_grains(shuffled, 0x9e3779b97f4a7c15ULL * (f + 1) + static_cast<std::uint64_t>(s));
      const auto S0 = spectrum_of(shuffled, p, nx);
      for (std::size_t i = 0; i < floor.size(); ++i) floor[i] += S0[i] / p.shuffles;
    }
    floor_frames.push_back(std::move(floor));
  }
  const std::size_t nf = S_frames.size(), nk = S_frames.front().size();
  auto mean_without = [&](const std::vector<std::vector<double>>& v, std::size_t skip) {
    std::vector<double> m(nk, 0.0);
    const double count = static_cast<double>(skip < nf ? nf - 1 : nf);
    for (std::size_t f = 0; f < nf; ++f)
      if (f != skip)
        for (std::size_t i = 0; i < nk; ++i) m[i] += v[f][i] / count;
    return m;
  };
  const int n = static_cast<int>(nf);
  StripeWavelength w =
      wavelength_from_spectra(mean_without(S_frames, nf), mean_without(floor_frames, nf), L, nx, n, p);
  w.frames = n;
  w.t_begin = first_time;
  w.t_end = t1;
  if (w.ok && nf >= 3) {
    // Delete-one jackknife: the spread of lambda over the frames of this run only. A frame
    // without which no peak is detected leaves it unmeasured: dropping that replicate would
    // shrink the error exactly where the peak is marginal.
    std::vector<double> lam;
    for (std::size_t skip = 0; skip < nf; ++skip) {
      const auto j = wavelength_from_spectra(mean_without(S_frames, skip), mean_without(floor_frames, skip),
                                             L, nx, n - 1, p);
      if (j.ok) lam.push_back(j.lambda);
    }
    if (lam.size() == nf) {
      double mean = 0.0, var = 0.0;
      for (double l : lam) mean += l / lam.size();
      for (double l : lam) var += (l - mean) * (l - mean);
      const double n = static_cast<double>(lam.size());
      w.lambda_frames_err = std::sqrt((n - 1.0) / n * var);
    }
  }
  return w;
}

}  // namespace granmix
