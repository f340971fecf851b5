// Tray physics against analytic results: a grain in the oscillating tray follows
// v(t) = U[sin ωt − ωτ cos ωt]/(1 + ω²τ²); on the inclined tray it reaches g τ sinθ; under noise a
// dilute gas has ⟨v_x²⟩ = Γ/(μ m) per species with a Gaussian velocity distribution.
#include <catch2/catch.hpp>
#include <cmath>

#include "dem_test_util.hpp"
#include "particles/initial_state.hpp"
#include "particles/simulation.hpp"

using namespace granmix;
using namespace granmix::test;

// Both readings of the paper's drive: ν = 12 Hz (ω = 2πν, ωτ ≈ 269 and 6.6) and the printed
// sin(νt) with ν = 12 rad/s (ωτ ≈ 43 and 1.06, where the light grains nearly follow the tray).
TEST_CASE("single grains in the oscillating tray reach the analytic steady state", "[tray]") {
  DemParams p = paper_species_params(20, 4);
  p.tray.A = 1.2;
  p.tray.nu = 12;
  p.tray.angular_nu = GENERATE(false, true);
  p.dt = 5e-5;  // the OU step is exact for any dt; the drive at mid-step errs by (ω dt)² ≈ 1e-5
  const double U = 2 * M_PI * p.tray.A * p.tray.nu;
  const double w = p.tray.angular_nu ? p.tray.nu : 2 * M_PI * p.tray.nu;
  INFO("sine argument " << (p.tray.angular_nu ? "nu t" : "2 pi nu t"));
  // b at y = 1 and s at y = 3 never touch.
  Simulation sim(p, make_config(p, {{0, 5, 1, 0, 0, 0.5}, {1, 15, 3, 0, 0, 0.5}}));
  const double tau_b = 1.0 / 0.28;
  // 7 τ_b: the transient e^{−t/τ} has decayed to 1e-3 of the amplitude.
  const std::int64_t settle = static_cast<std::int64_t>(std::ceil(7 * tau_b / sim.dt()));
  sim.advance(settle);
  // Least-squares fit of a sin ωt + b cos ωt over two periods, sampled every step.
  const std::int64_t per = static_cast<std::int64_t>(std::llround(2.0 * (2 * M_PI / w) / sim.dt()));
  double ss[2] = {0, 0}, sc[2] = {0, 0}, n = 0;
  for (std::int64_t k = 0; k < per; ++k) {
    sim.advance(1);
    const Configuration c = sim.configuration();
    for (int g = 0; g < 2; ++g) {
      ss[g] += c.vx[g] * std::sin(w * c.time);
      sc[g] += c.vx[g] * std::cos(w * c.time);
    }
    n += 1;
  }
  for (int g = 0; g < 2; ++g) {
    const double tau = p.species[g].mass / p.species[g].mu;
    const double a = 2 * ss[g] / n, b = 2 * sc[g] / n;
    const double want_a = U / (1 + w * w * tau * tau), want_b = -U * w * tau / (1 + w * w * tau * tau);
    INFO("species " << g << " ωτ = " << w * tau);
    // Amplitude and phase within 1 % (the OU step is exact; 1667 samples per period over whole
    // periods make the projection exact to 1e-6).
    CHECK(rel_err(std::hypot(a, b), std::hypot(want_a, want_b)) < 0.01);
    CHECK(rel_err(std::atan2(b, a), std::atan2(want_b, want_a)) < 0.01);
  }
}

TEST_CASE("inclined tray: terminal velocity g τ sin θ", "[tray]") {
  DemParams p = paper_species_params(20, 4);
  p.tray.theta_deg = 12;
  p.dt = 5e-5;  // constant force: the OU step is exact for any dt
  Simulation sim(p, make_config(p, {{0, 5, 1, 0, 0, 0.5}, {1, 15, 3, 0, 0, 0.5}}));
  sim.advance(static_cast<std::int64_t>(8 * (1.0 / 0.28) / sim.dt()));  // 8 τ_b: e^{−8} = 3e-4
  const Configuration c = sim.configuration();
  for (int g = 0; g < 2; ++g) {
    const double tau = p.species[g].mass / p.species[g].mu;
    const double want = p.tray.g * tau * std::sin(12 * M_PI / 180);
    // Exact OU sub-step: only the e^{−8} transient remains.
    CHECK(rel_err(c.vx[g], want) < 0.01);
    CHECK(std::abs(c.vy[g]) < 1e-9);
    CHECK((c.x[g] >= 0 && c.x[g] < p.tray.Lx));
  }
}

namespace {
void dilute_gas_check(NoiseDistribution noise) {
  // Dilute (φ = 0.01 per species) so collisions are rarer than 1/τ by ≫ 10; soft kn and dt = 1 ms
  // (the OU step is exact for any dt; contacts are resolved at t_c/dt ≈ 27).
  DemParams p = paper_species_params(2000, 16);
  p.contact.kn = 200;
  p.dt = 1e-3;
  p.noise_gamma = 0.2;
  p.noise = noise;
  p.species[0].area_fraction = 0.01;
  p.species[1].area_fraction = 0.01;
  p.init = InitialState::mixed;
  p.skin = 0.5;  // grains move 0.4 % of D per step here: a wide skin keeps rebuilds rare
  Simulation sim(p);
  const double tau_b = 1.0 / 0.28;
  sim.advance(static_cast<std::int64_t>(5 * tau_b / p.dt));  // burn-in 5 τ_b: e^{−10} of the variance
  const std::int64_t every = 100, samples = static_cast<std::int64_t>(45 * tau_b / p.dt) / every;
  double m2[2] = {0, 0}, m4[2] = {0, 0}, cnt[2] = {0, 0};
  for (std::int64_t k = 0; k < samples; ++k) {
    sim.advance(every);
    const Configuration c = sim.configuration();
    for (std::size_t i = 0; i < c.size(); ++i) {
      const int s = c.species[i];
      const double v2 = c.vx[i] * c.vx[i];
      m2[s] += v2;
      m4[s] += v2 * v2;
      cnt[s] += 1;
    }
  }
  for (int s = 0; s < 2; ++s) {
    const double want = p.noise_gamma / (p.species[s].mu * p.species[s].mass);  // 0.714, 19.6
    const double var = m2[s] / cnt[s];
    const double kurt = (m4[s] / cnt[s]) / (var * var);
    INFO(to_string(noise) << " species " << s << ": <vx²> = " << var << " want " << want << ", kurtosis "
                          << kurt);
    // ≈ 400 grains × 45 τ_b / (τ/2) ≥ 3.6e4 independent samples: σ_var ≈ 0.75 %, so 3 % is 4σ.
    CHECK(rel_err(var, want) < 0.03);
    // Kurtosis σ ≈ √(24/3.6e4) ≈ 0.03; the uniform kicks' own excess −1.2(1−c²)/(1+c²) is
    // −0.013 here (τ_s/dt = 88) and 1e-4 at the paper's dt. 0.15 ≈ 5σ.
    CHECK(std::abs(kurt - 3.0) < 0.15);
  }
}
}  // namespace

TEST_CASE("dilute gas under noise: equipartition Γ/(μm) and Gaussian velocities (uniform kicks)",
          "[tray][noise]") {
  dilute_gas_check(NoiseDistribution::uniform);
}

TEST_CASE("dilute gas under noise: equipartition with Gaussian kicks", "[tray][noise]") {
  dilute_gas_check(NoiseDistribution::gaussian);
}

TEST_CASE("leapfrog integrator option: same terminal velocity, stable for dt < 2τ", "[tray]") {
  DemParams p = paper_species_params(20, 4);
  p.integrator = Integrator::verlet;
  p.tray.theta_deg = 12;
  p.dt = 5e-5;
  Simulation sim(p, make_config(p, {{1, 15, 3, 0, 0, 0.5}}));
  sim.advance(static_cast<std::int64_t>(10 * (0.03 / 0.34) / p.dt));  // 10 τ_s
  const double want = p.tray.g * (0.03 / 0.34) * std::sin(12 * M_PI / 180);
  // Explicit drag has the same fixed point v = g τ sinθ; e^{−10} transient left.
  CHECK(rel_err(sim.configuration().vx[0], want) < 0.01);
}

TEST_CASE("mass_scales_with_area gives m ∝ D²", "[tray]") {
  DemParams p = paper_species_params(40, 16);
  with_paper_small_grains(p);
  p.species[1].area_fraction = 0.2;
  p.species[0].count = 5;
  p.mass_scales_with_area = true;
  p.init = InitialState::mixed;
  Simulation sim(p);
  const Configuration c = sim.configuration();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& s = p.species[c.species[i]];
    const double rel = 2 * c.radius[i] / s.diameter;
    CHECK(c.mass[i] == Approx(s.mass * rel * rel).epsilon(1e-12));  // rounding only
  }
  // dt = "auto" resolves to t_c,min/50 with the lightest (smallest) grains.
  p.dt_auto = true;
  CHECK(resolved_dt(p) == Approx(min_contact_time(p) / 50).epsilon(1e-12));
  CHECK(min_grain_mass(p, 1) == Approx(0.03 * 0.49 * 0.49).epsilon(1e-12));
}
