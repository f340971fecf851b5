// Growth fits on synthetic amplitudes with known rates: exponential growth to a plateau from
// interfaces h = a e^{sigma t} sin(2 pi m x / L) + noise, logistic and linear growth.
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <random>

#include "analysis/growth_fit.hpp"
#include "analysis/spectrum.hpp"

using namespace granmix;
namespace {
constexpr double kPi = 3.14159265358979323846;

// Mode amplitudes of h(x, t) = a(t) sin(2 pi m x / L) + N(0, noise), a(t) = a0 e^{sigma t} up to
// t_sat, constant after (hard saturation).
std::vector<std::vector<double>> synthetic_modes(const std::vector<double>& t, int m, double a0, double sigma,
                                                 double t_sat, double noise, int M) {
  const int n = 128;
  const double L = 64.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0.0, noise);
  RealFft fft(n);
  std::vector<std::vector<double>> A;
  for (double ti : t) {
    const double a = a0 * std::exp(sigma * std::min(ti, t_sat));
    std::vector<double> h(n);
    for (int j = 0; j < n; ++j) h[j] = 8.0 + a * std::sin(2 * kPi * m * (j * L / n) / L) + nd(rng);
    A.push_back(mode_amplitudes(fft, h, M));
  }
  return A;
}
}  // namespace

TEST_CASE("exponential growth then saturation: sigma, window and mode recovered", "[growth]") {
  std::vector<double> t;
  for (int i = 0; i <= 100; ++i) t.push_back(0.05 * i);  // 0 .. 5 s
  const double sigma = 2.0, t_sat = 3.5;
  const int M = 6, m = 3;
  const auto A = synthetic_modes(t, m, 0.01, sigma, t_sat, 1e-3, M);
  std::vector<GrowthFit> fits;
  WindowCriteria crit;
  crit.tolerance = 0.05;  // the noise (1e-3 per point, 1.2e-4 per mode) is < 1.3 % of a0
  for (int k = 1; k <= M; ++k) {
    std::vector<double> Ak;
    for (const auto& row : A) Ak.push_back(row[k - 1]);
    GrowthFit g = fit_exponential_auto(t, Ak, crit);
    g.mode = k;
    fits.push_back(g);
  }
  const GrowthFit& g = fits[m - 1];
  REQUIRE(g.ok);
  CHECK(g.sigma == Approx(sigma).epsilon(0.01));  // the 1 % requirement
  CHECK(g.sigma_err < 0.01 * sigma);
  CHECK(g.r2 > 0.999);
  CHECK(g.t_end <= t_sat + 0.05 + 1e-9);  // the plateau is excluded (at most the kink sample)
  CHECK(g.t_begin < 0.5);                 // and the whole clean exponential stretch is used
  CHECK(dominant_mode(fits) == m);        // noise modes do not grow by e within the tolerance
  CHECK(dominant_mode_final(A) == m);
}

TEST_CASE("given window fit and failure reporting", "[growth]") {
  std::vector<double> t, A;
  for (int i = 0; i < 30; ++i) {
    t.push_back(0.1 * i);
    A.push_back(0.5 * std::exp(1.5 * t.back()));
  }
  const auto g = fit_exponential(t, A, 0.5, 2.0);
  REQUIRE(g.ok);
  CHECK(g.sigma == Approx(1.5).epsilon(1e-10));  // exact data: only rounding error
  CHECK(std::exp(g.intercept) == Approx(0.5).epsilon(1e-9));
  CHECK(g.t_begin == Approx(0.5));
  CHECK(g.t_end == Approx(2.0));
  CHECK(g.points == 16);
  // A flat series has no growing stretch: the fit says so rather than returning a number.
  const auto flat = fit_exponential_auto(t, std::vector<double>(t.size(), 1.0));
  CHECK_FALSE(flat.ok);
  CHECK_FALSE(flat.message.empty());
  const auto few = fit_exponential(t, A, 0.0, 0.15);
  CHECK_FALSE(few.ok);
}

TEST_CASE("logistic fit recovers plateau, initial amplitude and rate", "[growth][nlinear]") {
  const double K = 3.0, A0 = 0.02, sigma = 1.7;
  std::vector<double> t, A;
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 0.01);  // 1 % multiplicative noise
  for (int i = 0; i <= 80; ++i) {
    t.push_back(0.1 * i);
    const double v = K / (1.0 + (K - A0) / A0 * std::exp(-sigma * t.back()));
    A.push_back(v * std::exp(nd(rng)));
  }
  const auto f = fit_logistic(t, A);
  REQUIRE(f.ok);
  // 1 % noise on 81 points: parameter errors are ~0.3 %; 2 % bounds are ~6 standard errors.
  CHECK(f.K == Approx(K).epsilon(0.02));
  CHECK(f.A0 == Approx(A0).epsilon(0.02));
  CHECK(f.sigma == Approx(sigma).epsilon(0.02));
  CHECK(f.sigma_err > 0.0);
  CHECK(f.sigma_err < 0.02 * sigma);
  CHECK(std::abs(f.K - K) < 5 * f.K_err + 1e-12);  // the stated error is consistent
  CHECK(f(4.0) == Approx(K / (1.0 + (K - A0) / A0 * std::exp(-sigma * 4.0))).epsilon(0.03));
}

TEST_CASE("linear growth fit with parameter errors", "[growth][nlinear]") {
  std::vector<double> t, A;
  std::mt19937 rng(9);
  std::normal_distribution<double> nd(0.0, 0.01);
  for (int i = 0; i < 50; ++i) {
    t.push_back(0.2 * i);
    A.push_back(0.3 + 0.25 * t.back() + nd(rng));
  }
  const auto f = fit_linear_growth(t, A);
  REQUIRE(f.ok);
  // Noise 0.01 over a 10 s span: se(b) ~ 5e-4, se(a) ~ 3e-3; bounds are ~6 standard errors.
  CHECK(f.b == Approx(0.25).margin(3e-3));
  CHECK(f.a == Approx(0.3).margin(0.02));
  CHECK(f.b_err > 0.0);
  CHECK(f.b_err < 2e-3);
  CHECK(f.r2 > 0.999);
}

TEST_CASE("logistic saturation: the automatic window stops before the plateau", "[growth]") {
  const double K = 2.0, A0 = 1e-3, sigma = 3.0;
  std::vector<double> t, A;
  for (int i = 0; i <= 200; ++i) {
    t.push_back(0.02 * i);  // 0 .. 4 s; A reaches K/2 at t = ln(K/A0)/sigma = 2.53 s
    A.push_back(K / (1.0 + (K - A0) / A0 * std::exp(-sigma * t.back())));
  }
  WindowCriteria crit;
  crit.tolerance = 0.05;
  const auto g = fit_exponential_auto(t, A, crit);
  REQUIRE(g.ok);
  // log A departs from the exponential by -log(1 + A/K), so a 0.05 tolerance lets the window run
  // to A ~ 0.15 K (t ~ 1.9 s); the fitted rate is biased low by a few percent, 5 % bounds it.
  CHECK(g.t_end < 2.53);
  CHECK(g.sigma == Approx(sigma).epsilon(0.05));
}

TEST_CASE("long series are searched decimated and fitted in full", "[growth]") {
  std::vector<double> t, A;
  for (int i = 0; i <= 2000; ++i) {
    t.push_back(0.005 * i);  // 0 .. 10 s, growth until 6 s then flat
    A.push_back(0.01 * std::exp(0.9 * std::min(t.back(), 6.0)));
  }
  WindowCriteria crit;
  crit.tolerance = 0.02;
  const auto g = fit_exponential_auto(t, A, crit);
  REQUIRE(g.ok);
  CHECK(g.sigma == Approx(0.9).epsilon(1e-3));  // exact exponential up to the kink
  CHECK(g.t_end <= 6.0 + 0.035);                // one decimated step (7 samples) past the kink
  CHECK(g.points > 1000);                       // the final fit uses every sample
}

TEST_CASE("growth above the noise floor: sigma within 2 %, a mode at the floor reports no rate",
          "[analysis][growth][floor]") {
  // |h_m| of a growing mode plus complex Gaussian noise of rms `floor` (the amplitude of noise
  // heights on 640 columns), sampled every 0.5 s for 10 s.
  std::mt19937 rng(21);
  const double sigma = 0.35, A0 = 0.01;  // 1/s, cm
  std::vector<double> h0(640);
  std::normal_distribution<double> hn(0.0, 0.1);  // cm, the first frame's roughness
  for (double& h : h0) h = hn(rng);
  const double floor = shuffled_mode_floor(h0);
  CHECK(floor == Approx(2 * 0.1 / std::sqrt(640.0)).epsilon(0.1));  // 2 sqrt(var/N); var to ±6 %
  std::normal_distribution<double> comp(0.0, floor / std::sqrt(2.0));
  std::vector<double> t, grow, flat;
  for (int i = 0; i <= 20; ++i) {
    t.push_back(0.5 * i);
    grow.push_back(std::abs(std::complex<double>(A0 * std::exp(sigma * t.back()) + comp(rng), comp(rng))));
    flat.push_back(std::abs(std::complex<double>(comp(rng), comp(rng))));
  }
  const GrowthFit g = fit_exponential_above_floor(t, grow, floor, 0.0, 10.0);
  REQUIRE(g.ok);
  CHECK(g.t_begin > 0.0);  // the first samples sit at the floor (A0 = 1.3 floors)
  CHECK(g.sigma == Approx(sigma).epsilon(0.02));
  const GrowthFit n = fit_exponential_above_floor(t, flat, floor, 0.0, 10.0);
  CHECK_FALSE(n.ok);
  CHECK(n.message.find("no growth measured") != std::string::npos);
  // Without the floor the flat mode gets a "rate" from noise: what the floor prevents.
  CHECK(fit_exponential(t, flat, 0.0, 10.0).ok);
}
