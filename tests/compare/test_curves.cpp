// The comparison metric and the parameter fit, on synthetic curves with known answers.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "compare/curves.hpp"

using namespace granmix;

TEST_CASE("normalised curves of the same shape have zero RMS difference") {
  Curve a, b;
  for (int i = 0; i <= 100; ++i) {
    const double t = 0.1 * i;
    a.t.push_back(t);
    a.a.push_back(0.3 * std::sinh(0.4 * t));
  }
  for (int i = 0; i <= 67; ++i) {  // other sampling (0.15 s), same peak time 9 s in the window
    const double t = 0.15 * i;
    b.t.push_back(t);
    b.a.push_back(7.0 * std::sinh(0.4 * t));
  }
  const double rms = rms_difference(normalise(a, 0, 9), normalise(b, 0, 9), 0, 9);
  // Linear interpolation on a 0.15 s grid: error <= h²/8 · max|f''| / max f = 0.15²/8 · 0.16 ≈ 4.5e-4.
  CHECK(rms < 5e-4);
}

TEST_CASE("RMS difference of a known offset is the offset") {
  Curve a{{0, 1, 2, 3}, {1, 2, 3, 4}}, b{{0, 1, 2, 3}, {1.5, 2.5, 3.5, 4.5}};
  CHECK(rms_difference(a, b, 0, 3) == Approx(0.5).epsilon(1e-12));
  CHECK(std::isnan(rms_difference(a, b, 10, 20)));  // no overlap: the caller must say so
}

TEST_CASE("the fit recovers c from linearised hyperbolic growth a = a0 sinh(sigma t), sigma = sqrt(dv c k / delta)") {
  const double dv = 2.0, k = 5.0, delta = 1.0, c_true = 0.137, a0 = 0.01;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 1e-4);
  std::vector<double> t, data;
  for (int i = 1; i <= 60; ++i) {
    t.push_back(0.05 * i);
    data.push_back(a0 * std::sinh(std::sqrt(dv * c_true * k / delta) * t.back()) + noise(rng));
  }
  auto residuals = [&](const std::vector<double>& p, std::vector<double>& r) {
    const double sigma = std::sqrt(dv * p[0] * k / delta);
    for (std::size_t i = 0; i < t.size(); ++i) r[i] = a0 * std::sinh(sigma * t[i]) - data[i];
    return true;
  };
  const ParameterFit fit = fit_positive_parameters(residuals, {0.05}, t.size());
  REQUIRE(fit.ok);
  // Noise 1e-4 on signals up to ~0.05: c is determined to a few 1e-4 relative; 1 % is generous.
  CHECK(fit.values[0] == Approx(c_true).epsilon(0.01));
  CHECK(fit.errors[0] > 0);
  CHECK(std::fabs(fit.values[0] - c_true) < 5 * fit.errors[0]);  // the error bar covers the truth
}

// Residuals that do not depend on the parameter: no error bar exists, so no "ok" fit either.
TEST_CASE("the fit reports an unconstrained parameter instead of a zero error") {
  auto flat = [](const std::vector<double>&, std::vector<double>& r) {
    for (std::size_t j = 0; j < r.size(); ++j) r[j] = 0.1 * static_cast<double>(j % 3);
    return true;
  };
  const ParameterFit fit = fit_positive_parameters(flat, {0.1}, 10);
  CHECK_FALSE(fit.ok);
  INFO(fit.message);
  CHECK(fit.message.find("not constrained") != std::string::npos);
}

TEST_CASE("the fit reports failure instead of returning NaN") {
  auto never = [](const std::vector<double>&, std::vector<double>&) { return false; };
  const ParameterFit fit = fit_positive_parameters(never, {0.1}, 10);
  CHECK_FALSE(fit.ok);
  CHECK(fit.message.find("could not be evaluated") != std::string::npos);
}

// The model fails above p = 2 (as the kinematic model does when a large c folds the interface),
// and the first Gauss-Newton step from p = 0.5 lands at p ≈ 3.7 (r = (p − 1.5) w_j + noise_j,
// fitted in log p). The fit must shrink its step and still find the least-squares optimum,
// p* = 1.5 − Σ w_j n_j / Σ w_j² = 1.5 + 0.03/91 (w_j = 1 … 6, n_j = ±0.01 alternating).
TEST_CASE("a failed model run shrinks the fit's step instead of stalling it") {
  int failures = 0;
  auto model = [&](const std::vector<double>& p, std::vector<double>& r) {
    if (p[0] > 2) {
      ++failures;
      return false;
    }
    for (std::size_t j = 0; j < r.size(); ++j)
      r[j] = (p[0] - 1.5) * (1.0 + static_cast<double>(j)) + (j % 2 ? -0.01 : 0.01);
    return true;
  };
  const ParameterFit fit = fit_positive_parameters(model, {0.5}, 6, 40);
  INFO(fit.message);
  CHECK(failures >= 1);  // the overshoot really happened
  CHECK(fit.ok);
  REQUIRE(fit.values.size() == 1);
  CHECK(fit.values[0] == Approx(1.5 + 0.03 / 91).epsilon(1e-5));  // xtol 1e-5 in log p
  CHECK(fit.errors[0] > 0);
}

// The optimum p* = 20 lies 40× above the start (r_j = (p − 20) w_j + noise_j, fitted in log p:
// the first Gauss-Newton step would jump to p ≈ 0.5 e³⁹). The model must never be run more than
// 10× away from the best point evaluated before, and the fit must still reach p*, 10× per step at
// most (p* = 20 + 0.03/91 as above).
TEST_CASE("the fit's trial points stay within 10x of its best point and still reach a far optimum") {
  double best_p = 0, best_chisq = std::numeric_limits<double>::infinity(), worst_jump = 0;
  int runs = 0;
  auto model = [&](const std::vector<double>& p, std::vector<double>& r) {
    ++runs;
    if (best_p > 0) worst_jump = std::max(worst_jump, std::fabs(std::log(p[0] / best_p)));
    double chisq = 0;
    for (std::size_t j = 0; j < r.size(); ++j) {
      r[j] = (p[0] - 20.0) * (1.0 + static_cast<double>(j)) + (j % 2 ? -0.01 : 0.01);
      chisq += r[j] * r[j];
    }
    if (chisq < best_chisq) best_chisq = chisq, best_p = p[0];
    return true;
  };
  const ParameterFit fit = fit_positive_parameters(model, {0.5}, 6, 40);
  INFO(fit.message << ", " << runs << " model runs");
  // 1e-12: the bound is applied in log p, the check on exp'd values, one rounding apart.
  CHECK(worst_jump <= std::log(10.0) * (1 + 1e-12));
  CHECK(fit.ok);
  REQUIRE(fit.values.size() == 1);
  CHECK(fit.values[0] == Approx(20.0 + 0.03 / 91).epsilon(1e-5));
}

// "Never evaluable" is told from the record of evaluated points, not from the residual value
// used for failed runs (1e6): a model whose first residual is exactly 1e6 at every point is
// fitted normally (r_j = 1e6 δ_j0 + 1e6 (p − 1) j, optimum p = 1; the other residuals carry the
// same scale, so that GSL's relative tolerances do not stop the fit beside a huge constant).
TEST_CASE("a residual equal to the failed-run penalty is not taken for a failed fit") {
  auto model = [](const std::vector<double>& p, std::vector<double>& r) {
    for (std::size_t j = 0; j < r.size(); ++j) r[j] = j == 0 ? 1e6 : 1e6 * (p[0] - 1.0) * static_cast<double>(j);
    return true;
  };
  const ParameterFit fit = fit_positive_parameters(model, {0.5}, 6, 40);
  INFO(fit.message);
  CHECK(fit.message.find("could not be evaluated") == std::string::npos);
  REQUIRE(fit.values.size() == 1);
  CHECK(fit.values[0] == Approx(1.0).epsilon(1e-4));  // 10× the fit's xtol (1e-5 in log p)
}

TEST_CASE("a curve that ends early is not scored past its end") {
  // A model run stopped at t = 1 (marker cap): held at its last value it would add the
  // differences 0.5 and 1.5 at t = 2, 3 (RMS 0.87); it is scored over t = 0, 1 only (0.5 both).
  Curve dem{{0, 1, 2, 3}, {1, 2, 3, 4}}, model{{0, 1}, {1.5, 2.5}};
  CHECK(std::isnan(interpolate(model, 2.0)));
  CHECK(interpolate(model, 1.0 + 1e-12) == 2.5);  // round-off at the end still reads the end
  CHECK(rms_difference(dem, model, 0, 3) == Approx(0.5).epsilon(1e-12));
}
