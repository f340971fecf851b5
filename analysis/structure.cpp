// g(r), peaks, psi6 and the fluid/crystal criterion (see structure.hpp). Each ordered pair (i, j)
// adds 1 / f(r_ij, y_i) to its bin, so pairs near a wall count for the part of the annulus the
// wall hides; the bins are normalised by sum over frames of N (N - 1) / A times the annulus area.
#include "analysis/structure.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

#include "analysis/neighbours.hpp"

namespace granmix {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Fraction of the circle of radius r about height y that lies inside 0 <= y' <= Ly.
double inside_fraction(double r, double y, double Ly) {
  const double a = std::clamp(y / r, -1.0, 1.0), b = std::clamp((Ly - y) / r, -1.0, 1.0);
  return std::max(1e-3, 1.0 - (std::acos(std::max(0.0, a)) + std::acos(std::max(0.0, b))) / kPi);
}

// Area of the disc of radius R about height y that lies inside 0 <= y' <= Ly: the disc less the
// circular segment beyond each wall it crosses (the two segments lie on opposite sides of the
// centre, so they never overlap).
double disc_area_inside(double R, double y, double Ly) {
  auto segment = [R](double d) {  // the part of the disc beyond a line at distance d from its centre
    if (d >= R) return 0.0;
    d = std::max(d, -R);
    return R * R * std::acos(d / R) - d * std::sqrt(R * R - d * d);
  };
  return std::max(1e-12, kPi * R * R - segment(y) - segment(Ly - y));
}
}  // namespace

RdfAccumulator::RdfAccumulator(int species, double r_max, double bin, double local_radius)
    : species_(species), r_max_(r_max), bin_(bin), local_radius_(local_radius) {
  if (!(bin > 0.0) || !(r_max > bin)) throw std::invalid_argument("RdfAccumulator: need 0 < bin < r_max");
  if (!(local_radius >= 0.0)) throw std::invalid_argument("RdfAccumulator: the local radius must be >= 0");
  const std::size_t nb = static_cast<std::size_t>(std::ceil(r_max / bin));
  weighted_.assign(nb, 0.0);
  counts_.assign(nb, 0.0);
}

void RdfAccumulator::add(const Configuration& c) {
  if (r_max_ > 0.5 * c.Lx) throw std::invalid_argument("g(r): r_max must not exceed half the tray length");
  const auto ids = grains_of(c, species_);
  const double n = static_cast<double>(ids.size());
  ++frames_;
  if (ids.size() < 2) return;
  for (int i : ids) diameter_sum_ += 2.0 * c.radius[i];
  grains_ += static_cast<long long>(ids.size());
  const bool local = local_radius_ > 0.0;
  if (!local) norm_ += n * (n - 1.0) / (c.Lx * c.Ly);
  std::vector<double> neighbours(local ? c.size() : 0, 0.0);  // per grain, within local_radius_
  const std::size_t nb = weighted_.size();
  for_each_pair(c, ids, std::max(r_max_, local_radius_), [&](int i, int j, double, double, double r) {
    if (local && r < local_radius_) {
      neighbours[i] += 1.0;
      neighbours[j] += 1.0;
    }
    if (r >= r_max_) return;
    const std::size_t b = static_cast<std::size_t>(r / bin_);
    if (b >= nb) return;
    weighted_[b] += 1.0 / inside_fraction(r, c.y[i], c.Ly) + 1.0 / inside_fraction(r, c.y[j], c.Ly);
    counts_[b] += 1.0;  // unordered pairs: the independent events
  });
  if (local)
    for (int i : ids) norm_ += neighbours[i] / disc_area_inside(local_radius_, c.y[i], c.Ly);
}

RadialDistribution RdfAccumulator::result() const {
  RadialDistribution out;
  out.bin = bin_;
  out.frames = frames_;
  out.diameter = grains_ > 0 ? diameter_sum_ / grains_ : 0.0;
  const std::size_t nb = weighted_.size();
  out.r.resize(nb);
  out.g.assign(nb, 0.0);
  out.g_err.assign(nb, 0.0);
  for (std::size_t b = 0; b < nb; ++b) {
    const double r0 = b * bin_, r1 = r0 + bin_;
    out.r[b] = r0 + 0.5 * bin_;
    const double annulus = kPi * (r1 * r1 - r0 * r0);
    if (norm_ > 0.0) {
      out.g[b] = weighted_[b] / (norm_ * annulus);
      // An empty bin: the error of a count whose expectation would give g = 1.
      out.g_err[b] = counts_[b] > 0.0 ? out.g[b] / std::sqrt(counts_[b]) : std::sqrt(2.0 / (norm_ * annulus));
    }
  }
  return out;
}

RadialDistribution radial_distribution(const Configuration& config, int species, double r_max, double bin,
                                       double local_radius) {
  RdfAccumulator acc(species, r_max, bin, local_radius);
  acc.add(config);
  return acc.result();
}

std::vector<Peak> find_peaks(const RadialDistribution& rdf, double min_prominence, double z) {
  const std::size_t n = rdf.g.size();
  std::vector<Peak> peaks;
  if (n < 3) return peaks;
  // Running mean over +-0.05 D (at least one bin each side): narrower than the gap of 0.27 D
  // between the sqrt(3) D and 2D shells, wide enough to damp single-bin counting noise.
  const std::size_t half =
      rdf.diameter > 0.0
          ? std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.05 * rdf.diameter / rdf.bin)))
          : 1;
  std::vector<double> s(n), e(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= half ? i - half : 0, b = std::min(n - 1, i + half);
    double sum = 0.0, var = 0.0;
    for (std::size_t k = a; k <= b; ++k) {
      sum += rdf.g[k];
      var += rdf.g_err[k] * rdf.g_err[k];
    }
    const double cnt = static_cast<double>(b - a + 1);
    s[i] = sum / cnt;
    e[i] = std::sqrt(var) / cnt;
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (!(s[i] > s[i - 1] && s[i] >= s[i + 1])) continue;
    // Local prominence: height above the higher of the two lowest points reached on either side
    // before a higher value or a distance of `reach` (0.3 D: the dips around the sqrt(3) D shell
    // of a triangular packing lie at 1.5 D and 1.87 D), so a spike on a high but flat
    // background does not borrow a far dip.
    const double reach = rdf.diameter > 0.0 ? 0.3 * rdf.diameter : 0.3;
    std::size_t left_min = i, right_min = i;
    for (std::size_t k = i; k-- > 0;) {
      if (s[k] > s[i] || rdf.r[i] - rdf.r[k] > reach) break;
      if (s[k] < s[left_min]) left_min = k;
    }
    for (std::size_t k = i + 1; k < n; ++k) {
      if (s[k] > s[i] || rdf.r[k] - rdf.r[i] > reach) break;
      if (s[k] < s[right_min]) right_min = k;
    }
    const std::size_t dip = s[left_min] > s[right_min] ? left_min : right_min;
    const double prom = s[i] - s[dip];
    // Significance: the peak and its dip are both noisy.
    const double err = std::sqrt(e[i] * e[i] + e[dip] * e[dip]);
    if (prom >= min_prominence && prom >= z * err) peaks.push_back({rdf.r[i], s[i], prom});
  }
  return peaks;
}

Psi6 hexatic_order(const Configuration& c, int species, double cutoff) {
  const auto ids = grains_of(c, species);
  Psi6 out;
  if (ids.empty()) return out;
  double diameter = 0.0;
  for (int i : ids) diameter += 2.0 * c.radius[i];
  diameter /= ids.size();
  std::vector<std::complex<double>> psi(c.size(), 0.0);
  std::vector<int> nn(c.size(), 0);
  for_each_pair(c, ids, cutoff * diameter, [&](int i, int j, double dx, double dy, double) {
    const double theta = std::atan2(dy, dx);
    const std::complex<double> e = std::polar(1.0, 6.0 * theta);
    psi[i] += e;
    psi[j] += e;  // the angle seen from j differs by pi, and 6 pi is a full turn
    ++nn[i];
    ++nn[j];
  });
  std::complex<double> sum = 0.0;
  int counted = 0, ordered = 0;
  double local = 0.0;
  for (int i : ids) {
    if (nn[i] < 4) continue;
    const std::complex<double> p = psi[i] / static_cast<double>(nn[i]);
    local += std::abs(p);
    sum += p;
    ++counted;
    if (std::abs(p) > 0.7) ++ordered;
  }
  out.local = local / ids.size();
  out.global = counted > 0 ? std::abs(sum) / counted : 0.0;
  out.ordered_fraction = static_cast<double>(ordered) / ids.size();
  return out;
}

StructureResult classify_structure(const RadialDistribution& rdf, double min_prominence, double window) {
  StructureResult out;
  out.diameter = rdf.diameter;
  out.peaks = find_peaks(rdf, min_prominence);
  if (!(out.diameter > 0.0)) return out;
  const double D = out.diameter;
  for (const auto& p : out.peaks) {
    if (std::abs(p.r - D) <= window * D) out.peak_at_D = true;
    if (std::abs(p.r - std::sqrt(3.0) * D) <= window * D) out.peak_at_sqrt3D = true;
    if (std::abs(p.r - 2.0 * D) <= window * D) out.peak_at_2D = true;
  }
  out.crystal = out.peak_at_sqrt3D;
  return out;
}

}  // namespace granmix
