// The shear-layer fit and the interfacial normal-velocity mode on synthetic grains with known
// answers and noise.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "analysis/interface_kinematics.hpp"

using namespace granmix;

TEST_CASE("a tanh velocity profile with noise gives back delta, the jump and the centre",
          "[analysis][kinematics]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uz(-6.0, 6.0);
  std::normal_distribution<double> noise(0.0, 8.0);  // cm/s, thermal noise >> the jump's curvature
  const double vbar = 3.0, U = 20.0, z0 = 0.4, delta = 1.3;
  int covered = 0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> z(20000), v(20000);
    for (std::size_t i = 0; i < z.size(); ++i) {
      z[i] = uz(rng);
      v[i] = vbar + U * std::tanh((z[i] - z0) / delta) + noise(rng);
    }
    const TanhProfileFit f = fit_tanh_profile(z, v, 6.0, 0.25);
    REQUIRE(f.ok);
    // 20000 grains at 8 cm/s noise: δ to ~2 %, U to < 1 %; 5 % and 3 % are ≥ 2.5 standard errors.
    CHECK(f.delta == Approx(delta).epsilon(0.05));
    CHECK(f.U == Approx(U).epsilon(0.03));
    CHECK(f.zeta0 == Approx(z0).margin(0.1));
    CHECK(f.mean == Approx(vbar).margin(0.5));
    CHECK(f.chi2_dof == Approx(1.0).margin(0.6));  // binned errors match the scatter
    if (std::fabs(f.delta - delta) < 2 * f.delta_err) ++covered;
  }
  // The quoted error is honest: the 2σ interval covers the truth in ~95 % of trials; ≥ 85 %
  // allows binomial scatter over 40 trials.
  CHECK(covered >= 34);
}

TEST_CASE("a negative jump and a flat profile", "[analysis][kinematics]") {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uz(-5.0, 5.0);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::vector<double> z(5000), v(5000), flat(5000);
  for (std::size_t i = 0; i < z.size(); ++i) {
    z[i] = uz(rng);
    v[i] = -10.0 * std::tanh(z[i] / 0.8) + noise(rng);
    flat[i] = noise(rng);
  }
  const TanhProfileFit f = fit_tanh_profile(z, v, 5.0, 0.25);
  REQUIRE(f.ok);
  CHECK(f.U == Approx(-10.0).epsilon(0.03));
  CHECK(f.delta == Approx(0.8).epsilon(0.08));
  const TanhProfileFit g = fit_tanh_profile(z, flat, 5.0, 0.25);
  // No jump: U compatible with 0 (within 3σ), whatever δ the noise picks.
  if (g.ok) CHECK(std::fabs(g.U) < 3 * g.U_err + 1e-9);
  const TanhProfileFit few = fit_tanh_profile({0.1, 0.2}, {1.0, 2.0}, 5.0, 0.25);
  CHECK_FALSE(few.ok);
  CHECK_FALSE(few.message.empty());
}

TEST_CASE("the normal-velocity mode recovers c and sits at its floor without signal",
          "[analysis][kinematics]") {
  const double L = 80.0, c = 0.6, theta = 0.7;
  const int m = 5, n = 20000;
  const double k = 2 * M_PI * m / L;
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> ux(0.0, L);
  std::normal_distribution<double> noise(0.0, 5.0);
  std::vector<double> x(n), v(n), pure(n);
  double err_sum = 0, dev2 = 0, floor_ratio = 0;
  const int trials = 30;
  for (int t = 0; t < trials; ++t) {
    for (int i = 0; i < n; ++i) {
      x[i] = ux(rng);
      pure[i] = noise(rng);
      v[i] = c * std::cos(k * x[i] + theta) + pure[i];
    }
    const VelocityMode vm = velocity_mode(x, v, L, m);
    // The in-phase rate with an interface mode of the same phase is the amplitude c.
    const double rate = in_phase_rate(vm.V, std::polar(1.0, theta));
    dev2 += std::pow(rate - c, 2);
    err_sum += vm.component_err;
    const VelocityMode nm = velocity_mode(x, pure, L, m);
    floor_ratio += std::norm(nm.V) / (nm.floor * nm.floor);
    CHECK(std::arg(vm.V) == Approx(theta).margin(0.4));  // |V| ≈ 0.6 against noise 0.035
  }
  // Floor 2·5/√20000 = 0.071 cm/s: the in-phase rate scatters by component_err = 0.05.
  const double rms_dev = std::sqrt(dev2 / trials), mean_err = err_sum / trials;
  CHECK(rms_dev == Approx(mean_err).epsilon(0.35));  // 30 trials: the rms itself is ±13 %
  // Pure noise: E|V|² equals floor² (mean of 30 exponential variables: ±18 %, 3σ ≈ 0.55).
  CHECK(floor_ratio / trials == Approx(1.0).margin(0.55));
  CHECK(in_phase_rate({1.0, 0.0}, 0.0) == 0.0);  // no interface mode: no rate
}
