// The grains' kinematics around the interface (see interface_kinematics.hpp).
#include "analysis/interface_kinematics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace granmix {

namespace {

struct Bin {
  double z = 0, v = 0, err = 0;
};

// Mean ζ and v of each bin with >= 3 grains, and the standard error of the mean v.
std::vector<Bin> bin_profile(const std::vector<double>& zeta, const std::vector<double>& v, double half_range,
                             double bin) {
  const int nb = std::max(1, static_cast<int>(std::ceil(2 * half_range / bin)));
  std::vector<double> n(nb, 0), sz(nb, 0), sv(nb, 0), svv(nb, 0);
  for (std::size_t i = 0; i < zeta.size(); ++i) {
    if (!(std::fabs(zeta[i]) <= half_range) || !std::isfinite(v[i])) continue;
    const int b = std::min(nb - 1, static_cast<int>((zeta[i] + half_range) / bin));
    n[b] += 1;
    sz[b] += zeta[i];
    sv[b] += v[i];
    svv[b] += v[i] * v[i];
  }
  std::vector<Bin> out;
  for (int b = 0; b < nb; ++b) {
    if (n[b] < 3) continue;
    const double mean = sv[b] / n[b];
    const double var = std::max(0.0, (svv[b] - n[b] * mean * mean) / (n[b] - 1));
    // A bin of identical velocities would get infinite weight: 1e-9 cm/s is far below any DEM noise.
    out.push_back({sz[b] / n[b], mean, std::max(std::sqrt(var / n[b]), 1e-9)});
  }
  return out;
}

// Model and Jacobian at parameters p = (v̄, U, ζ0, log δ).
double profile(const Eigen::Vector4d& p, double z, Eigen::Vector4d* grad) {
  const double d = std::exp(p[3]);
  const double u = (z - p[2]) / d;
  const double th = std::tanh(u);
  if (grad) {
    const double sech2 = 1 - th * th;
    *grad << 1.0, th, -p[1] * sech2 / d, -p[1] * sech2 * u;
  }
  return p[0] + p[1] * th;
}

}  // namespace

TanhProfileFit fit_tanh_profile(const std::vector<double>& zeta, const std::vector<double>& v,
                                double half_range, double bin) {
  TanhProfileFit out;
  const std::vector<Bin> bins = bin_profile(zeta, v, half_range, bin);
  out.bins = static_cast<int>(bins.size());
  if (bins.size() < 6) {
    out.message = "fewer than 6 bins of the velocity profile hold 3 grains or more";
    return out;
  }
  // Start: v̄ the mean, U half the difference of the outer thirds, ζ0 = 0, δ a quarter of the range.
  double lo = 0, hi = 0, all = 0;
  int nlo = 0, nhi = 0;
  for (const Bin& b : bins) {
    all += b.v;
    if (b.z < -half_range / 3) lo += b.v, ++nlo;
    if (b.z > half_range / 3) hi += b.v, ++nhi;
  }
  Eigen::Vector4d p;
  p << all / static_cast<double>(bins.size()), (nlo && nhi) ? 0.5 * (hi / nhi - lo / nlo) : 0.0, 0.0,
      std::log(half_range / 4);
  auto chi2_at = [&](const Eigen::Vector4d& q) {
    double s = 0;
    for (const Bin& b : bins) s += std::pow((profile(q, b.z, nullptr) - b.v) / b.err, 2);
    return s;
  };
  double chi2 = chi2_at(p), lambda = 1e-3;
  Eigen::Matrix4d JtWJ;
  for (int it = 0; it < 200; ++it) {
    JtWJ.setZero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    for (const Bin& b : bins) {
      Eigen::Vector4d grad;
      const double r = profile(p, b.z, &grad) - b.v;
      const double w = 1 / (b.err * b.err);
      JtWJ += w * grad * grad.transpose();
      g += w * r * grad;
    }
    Eigen::Matrix4d A = JtWJ;
    A.diagonal() *= 1 + lambda;
    A.diagonal().array() += 1e-12;
    const Eigen::Vector4d step = A.ldlt().solve(-g);
    Eigen::Vector4d trial = p + step;
    // δ between a hundredth of a bin and the whole range: outside, the layer is not resolved.
    trial[3] = std::clamp(trial[3], std::log(bin / 100), std::log(2 * half_range));
    const double c2 = chi2_at(trial);
    if (std::isfinite(c2) && c2 <= chi2) {
      const bool converged = chi2 - c2 < 1e-10 * (1 + chi2) && step.norm() < 1e-8 * (1 + p.norm());
      p = trial;
      chi2 = c2;
      lambda = std::max(lambda / 10, 1e-12);
      if (converged) break;
    } else {
      lambda *= 10;
      if (lambda > 1e12) break;
    }
  }
  // Covariance at the optimum.
  JtWJ.setZero();
  for (const Bin& b : bins) {
    Eigen::Vector4d grad;
    profile(p, b.z, &grad);
    JtWJ += grad * grad.transpose() / (b.err * b.err);
  }
  const int dof = static_cast<int>(bins.size()) - 4;
  out.chi2_dof = chi2 / dof;
  Eigen::FullPivLU<Eigen::Matrix4d> lu(JtWJ);
  if (!lu.isInvertible()) {
    out.message = "the profile does not determine the layer (singular covariance: no jump?)";
    return out;
  }
  const Eigen::Matrix4d cov = lu.inverse() * std::max(1.0, out.chi2_dof);
  out.mean = p[0];
  out.U = p[1];
  out.zeta0 = p[2];
  out.delta = std::exp(p[3]);
  out.mean_err = std::sqrt(std::max(0.0, cov(0, 0)));
  out.U_err = std::sqrt(std::max(0.0, cov(1, 1)));
  out.zeta0_err = std::sqrt(std::max(0.0, cov(2, 2)));
  out.delta_err = out.delta * std::sqrt(std::max(0.0, cov(3, 3)));
  out.ok = std::isfinite(out.delta_err) && std::isfinite(out.U_err);
  if (!out.ok) out.message = "the fit's errors are not finite";
  return out;
}

VelocityMode velocity_mode(const std::vector<double>& x, const std::vector<double>& v, double L, int m) {
  VelocityMode out;
  const std::size_t n = std::min(x.size(), v.size());
  out.grains = static_cast<int>(n);
  if (n == 0) return out;
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) mean += v[i];
  mean /= static_cast<double>(n);
  const double k = 2 * M_PI * m / L;
  std::complex<double> s = 0;
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = v[i] - mean;
    s += d * std::exp(std::complex<double>(0, -k * x[i]));
    ss += d * d;
  }
  const double N = static_cast<double>(n);
  out.V = 2.0 / N * s;
  // Re V = (2/N) Σ d_i cos(k x_i): variance (4/N²) Σ d_i² ⟨cos²⟩ = 2 Σ d²/N², the same for Im V.
  out.floor = 2.0 * std::sqrt(ss) / N;
  out.component_err = out.floor / std::sqrt(2.0);
  out.amplitude = std::sqrt(std::max(0.0, std::norm(out.V) - out.floor * out.floor));
  return out;
}

double in_phase_rate(std::complex<double> V, std::complex<double> H) {
  const double a = std::abs(H);
  return a > 0 ? (V * std::conj(H)).real() / a : 0.0;
}

}  // namespace granmix
