// Phase classification on synthetic runs: a dilute random mixture (mixed-fluid), a dense random
// packing in stripes (stripes-fluid), crystalline stripes (stripes-crystal), a dense packing that
// only rattles (glassy), a shaken dilute gas (fluid) and stripes that still coarsen (stripes).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <random>

#include "analysis/phases.hpp"
#include "analysis/synthetic_configs.hpp"
#include "continuum/coarse_grain.hpp"

using namespace granmix;

namespace {
PhaseParams params() {
  PhaseParams p;
  p.heavy_species = 0;
  p.crystal_species = 0;
  return p;
}
bool in_stripe(double x, double lambda) { return std::fmod(x, lambda) < 0.5 * lambda; }
}  // namespace

TEST_CASE("a random dilute gas is fluid and mixed", "[phases]") {
  const double Lx = 320.0, Ly = 16.0, D = 1.0;
  std::mt19937 rng(21);
  std::bernoulli_distribution coin(0.5);
  auto c = testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.15, 3), Lx, Ly, D,
                                [&](double, double) { return coin(rng); });
  const auto r = classify_run({c}, params());
  CHECK(r.label == "mixed-fluid");
  CHECK_FALSE(r.stripes);
  CHECK_FALSE(r.crystal);
  CHECK(std::abs(r.final_state.order) < 0.15);  // ~700 touching pairs: sd of Phi ~ 0.04
  CHECK(r.final_state.contrast < 0.3);
  CHECK_FALSE(r.drift.tested);  // one frame: stationarity cannot be judged
  const auto nums = phase_numbers(r);
  REQUIRE(!nums.empty());
  CHECK(nums.front().first == "segregation_order");
  for (const auto& kv : nums) CHECK(std::isfinite(kv.second));
}

TEST_CASE("a dense random packing in stripes is stripes-fluid", "[phases]") {
  const double Lx = 128.0, Ly = 16.0, D = 1.0, lambda = 16.0;
  auto c = testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.45, 4), Lx, Ly, D,
                                [&](double x, double) { return in_stripe(x, lambda); });
  const auto r = classify_run({c}, params());
  CHECK(r.label == "stripes-fluid");
  CHECK(r.final_state.order > 0.6);     // like pairs only fail across the 16 boundaries
  CHECK(r.final_state.contrast > 0.7);  // sharp stripes smoothed by a 1-grain kernel
  REQUIRE(r.final_state.lambda_ok);
  CHECK(std::abs(r.final_state.lambda_peak - lambda) <= 0.5);
  CHECK_FALSE(r.structure.peak_at_sqrt3D);
}

TEST_CASE("crystalline stripes are stripes-crystal", "[phases]") {
  const double Lx = 96.0, Ly = 16.0, D = 1.0, lambda = 24.0;
  auto c = testing::make_config(testing::hex_lattice(Lx, Ly, D, 0.05, 5), Lx, Ly, D,
                                [&](double x, double) { return in_stripe(x, lambda); });
  const auto r = classify_run({c}, params());
  CHECK(r.label == "stripes-crystal");
  CHECK(r.crystal);
  CHECK(r.psi6.local > 0.7);
}

TEST_CASE("bands parallel to the drive are segregated but not stripes", "[phases]") {
  const double Lx = 128.0, Ly = 16.0, D = 1.0;
  auto c = testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.45, 9), Lx, Ly, D,
                                [](double, double y) { return y < 8.0; });
  const auto r = classify_run({c}, params());
  CHECK(r.label == "bands-fluid");
  CHECK(r.final_state.order > 0.6);     // only the pairs across y = 8 are unlike
  CHECK(r.final_state.contrast < 0.1);  // c(x) = 1/2 in every column
  // Four 2 cm layers all heavy, four all light: B = 1 less the counting noise (≈ 200 grains a layer).
  CHECK(r.final_state.band_contrast > 0.9);
}

TEST_CASE("like grains in patches, mixed at the tray's scale, are clusters, not bands", "[phases]") {
  // A checkerboard of 4 cm patches: most touching pairs are like (Φ high), but every column
  // across y and every layer across x holds both species equally (C ≈ 0, B ≈ 0).
  const double Lx = 128.0, Ly = 16.0, D = 1.0;
  auto c = testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.45, 9), Lx, Ly, D, [](double x, double y) {
    return (static_cast<int>(std::floor(x / 4.0)) + static_cast<int>(std::floor(y / 4.0))) % 2 == 0;
  });
  const auto r = classify_run({c}, params());
  CHECK(r.label == "clusters-fluid");
  CHECK(r.final_state.order > 0.3);
  CHECK(r.final_state.contrast < 0.2);
  CHECK(r.final_state.band_contrast < 0.2);
}

TEST_CASE("the band contrast of a random mixture and of stripes across x is near 0", "[phases]") {
  // 20 random labellings of a dilute gas (≈ 120 grains a 2 cm layer, share noise ≈ 0.045): after
  // the noise is taken off, B stays at the scatter of an 8-layer variance estimate, ≈ 0.06.
  const double Lx = 320.0, Ly = 16.0, D = 1.0;
  const auto gas = testing::rsa_gas(Lx, Ly, D, 0.15, 3);
  std::mt19937 rng(5);
  std::bernoulli_distribution coin(0.5);
  double sum = 0, worst = 0;
  for (int k = 0; k < 20; ++k) {
    const auto c = testing::make_config(gas, Lx, Ly, D, [&](double, double) { return coin(rng); });
    const double b = segregation(c, params()).band_contrast;
    sum += b / 20;
    worst = std::max(worst, b);
  }
  CHECK(sum < 0.1);
  CHECK(worst < 0.25);
  // Stripes across x: every layer holds the stripes' mixture.
  const auto striped = testing::make_config(gas, Lx, Ly, D, [](double x, double) { return in_stripe(x, 32.0); });
  const SegregationMeasure st = segregation(striped, params());
  CHECK(st.contrast > 0.8);
  CHECK(st.band_contrast < 0.15);
}

TEST_CASE("stationarity: a drifting order parameter is glassy, a noisy constant is not", "[phases]") {
  std::vector<double> t, drifting, steady;
  std::mt19937 rng(8);
  std::normal_distribution<double> nd(0.0, 0.01);
  for (int i = 0; i < 60; ++i) {
    t.push_back(i);
    drifting.push_back(0.2 + 0.004 * i + nd(rng));  // drift 0.08 over the last third vs noise 0.01
    steady.push_back(0.5 + nd(rng));
  }
  const auto d = stationarity(t, drifting, params());
  REQUIRE(d.tested);
  CHECK_FALSE(d.stationary);
  CHECK(d.slope == Approx(0.004).margin(0.0015));  // 20 points, noise 0.01: se ~ 3e-4
  const auto s = stationarity(t, steady, params());
  REQUIRE(s.tested);
  CHECK(s.stationary);
}

TEST_CASE("stationarity: correlated noise about a constant is rarely called a drift", "[phases]") {
  // Φ of successive frames shares their grains: AR(1) noise with ρ = 0.9 over the last third's 20
  // frames. Without the correction for serial correlation a 3σ slope that also exceeds the
  // scatter came out in 188 of these 400 series (47 %), with it in 53 (13 %: ρ estimated from 20
  // residuals is biased low, so the correction is partial). The bound, 80 (20 %), is 4
  // standard deviations of the binomial count above 53 and far below 188.
  std::mt19937 rng(31);
  std::normal_distribution<double> nd(0.0, 0.01);
  int drifting = 0;
  for (int k = 0; k < 400; ++k) {
    std::vector<double> t, v;
    double e = nd(rng) / std::sqrt(1 - 0.81);
    for (int i = 0; i < 60; ++i) {
      e = 0.9 * e + nd(rng);
      t.push_back(i);
      v.push_back(0.5 + e);
    }
    const auto r = stationarity(t, v, params());
    REQUIRE(r.tested);
    drifting += r.stationary ? 0 : 1;
  }
  CHECK(drifting < 80);
}

namespace {
// Grains of fixed species that move between frames: each frame moves every grain by `move`(f, i).
std::vector<Configuration> moving_frames(Configuration c, int n, double dt,
                                         const std::function<void(int, Configuration&)>& move) {
  std::vector<Configuration> frames{c};
  for (int f = 1; f < n; ++f) {
    move(f, c);
    c.time = f * dt;
    frames.push_back(c);
  }
  return frames;
}
}  // namespace

TEST_CASE("a dense mixed packing that only rattles is glassy", "[phases]") {
  // The densest corner barely shaken: every grain stays within 0.1 D of its start (and the whole
  // packing sways by 3 cm with the tray), so the rms displacement is ~0.1 D < 1 D.
  const double Lx = 128.0, Ly = 16.0, D = 1.0;
  std::mt19937 rng(2);
  std::bernoulli_distribution coin(0.5);
  const auto start = testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.5, 12), Lx, Ly, D,
                                          [&](double, double) { return coin(rng); });
  std::normal_distribution<double> rattle(0.0, 0.07);
  const auto frames = moving_frames(start, 20, 5.0, [&](int f, Configuration& c) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      c.x[i] = std::fmod(start.x[i] + 3.0 * std::sin(f) + rattle(rng) + Lx, Lx);
      c.y[i] = start.y[i] + rattle(rng);
    }
  });
  const auto r = classify_run(frames, params());
  CHECK(r.label == "glassy");
  CHECK(r.blocked);
  CHECK(r.mobility.final_in_diameters() == Approx(0.1).margin(0.03));  // sqrt(2) * 0.07
}

TEST_CASE("a dilute shaken gas is fluid and mixed, not glassy", "[phases]") {
  // Random walks of 1.5 cm per axis per frame over 20 frames: rms ~ 9 cm from the start.
  const double Lx = 160.0, Ly = 16.0, D = 1.0;
  std::mt19937 rng(4);
  std::bernoulli_distribution coin(0.5);
  std::normal_distribution<double> step(0.0, 1.5);
  const auto frames = moving_frames(testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.15, 13), Lx, Ly, D,
                                                         [&](double, double) { return coin(rng); }),
                                    20, 0.5, [&](int, Configuration& c) {
                                      for (std::size_t i = 0; i < c.size(); ++i) {
                                        c.x[i] = std::fmod(c.x[i] + step(rng) + 10 * Lx, Lx);
                                        c.y[i] = std::clamp(c.y[i] + step(rng), 0.5 * D,
                                                            Ly - 0.5 * D);  // overlaps allowed: a gas
                                      }
                                    });
  const auto r = classify_run(frames, params());
  CHECK(r.label == "mixed-fluid");
  CHECK_FALSE(r.blocked);
  CHECK(r.mobility.final_in_diameters() > 5.0);
  CHECK_FALSE(r.wavelength.ok);  // no stripes: no wavelength
}

TEST_CASE("slowly coarsening stripes are stripes, not glassy, though their order still drifts", "[phases]") {
  // Frame f places the heavy grains in stripes of period 8 + 12 (f / 39)^3 cm and the light ones
  // between them: the pattern coarsens until the end, so Phi (about 1 - 1.8 cm / period) still
  // rises by ~0.06 over the last third, but the grains have moved: stripes, not glassy.
  const double Lx = 160.0, Ly = 16.0, D = 1.0;
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Configuration c = testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.4, 14), Lx, Ly, D,
                                         [&](double, double) { return u(rng) < 0.5; });
  auto place = [&](double lambda, Configuration& cfg) {  // x mod lambda < lambda / 2 is heavy
    for (std::size_t i = 0; i < cfg.size(); ++i) {
      do cfg.x[i] = Lx * u(rng);
      while ((std::fmod(cfg.x[i], lambda) < 0.5 * lambda) != (cfg.species[i] == 0));
      cfg.y[i] = 0.5 * D + (Ly - D) * u(rng);
    }
  };
  auto period = [](int f) { return 8.0 + 12.0 * std::pow(f / 39.0, 3); };
  place(period(0), c);
  const auto frames = moving_frames(c, 40, 2.5, [&](int f, Configuration& cfg) { place(period(f), cfg); });
  PhaseParams p = params();
  const auto r = classify_run(frames, p);
  CHECK(r.label == "stripes-fluid");
  CHECK_FALSE(r.blocked);
  REQUIRE(r.drift.tested);
  CHECK_FALSE(r.drift.stationary);  // Phi still rises over the last third
  REQUIRE(r.wavelength.ok);
  // The late window (t >= 73 s: frames 30-39) holds periods from 13.6 to 20 cm.
  CHECK(r.wavelength.lambda > 13.6);
  CHECK(r.wavelength.lambda < 20.0);
}

TEST_CASE("the counting-noise model of the stripe profile matches random mixtures", "[phases]") {
  // 20 random labellings (30 % heavy) of one packing: the column variance of c(x) should equal
  // the predicted binomial noise. 20 x ~90 independent columns give a 3.3 % standard error on
  // the variance; 10 % is 3 standard errors.
  for (double phi : {0.1, 0.45}) {
    const auto pts = testing::rsa_gas(320.0, 16.0, 1.0, phi, 5);
    double var_sum = 0.0, noise_sum = 0.0;
    for (unsigned seed = 1; seed <= 20; ++seed) {
      std::mt19937 rng(seed);
      std::bernoulli_distribution coin(0.3);
      const auto c = testing::make_config(pts, 320.0, 16.0, 1.0, [&](double, double) { return coin(rng); });
      const auto p = stripe_profile(c, 0, 1.0, 640);
      double mean = 0.0, noise = 0.0, var = 0.0;
      for (int j = 0; j < 640; ++j) {
        mean += p.c[j] / 640;
        noise += p.noise_var[j] / 640;
      }
      for (int j = 0; j < 640; ++j) var += (p.c[j] - mean) * (p.c[j] - mean) / 640;
      var_sum += var;
      noise_sum += noise;
    }
    CHECK(var_sum / noise_sum == Approx(1.0).epsilon(0.1));
  }
}
