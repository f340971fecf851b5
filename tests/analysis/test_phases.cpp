// Phase classification on synthetic runs: a dilute random mixture (mixed-fluid), a dense random
// packing in stripes (stripes-fluid), crystalline stripes (stripes-crystal) and an order parameter
// still drifting at the end of the run (glassy).
#include <catch2/catch.hpp>
#include <cmath>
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

TEST_CASE("classify_run labels a run whose segregation still grows as glassy", "[phases]") {
  // Frames in which a growing share of the grains sits in its stripe: Phi rises until the end.
  const double Lx = 64.0, Ly = 16.0, D = 1.0, lambda = 16.0;
  const auto pts = testing::rsa_gas(Lx, Ly, D, 0.4, 6);
  std::vector<Configuration> frames;
  for (int f = 0; f < 12; ++f) {
    std::mt19937 rng(100 + f);
    std::uniform_real_distribution<double> u(0, 1);
    const double order = 0.05 + 0.07 * f;  // probability to be placed by the stripe rule
    frames.push_back(testing::make_config(
        pts, Lx, Ly, D,
        [&](double x, double) { return u(rng) < order ? in_stripe(x, lambda) : u(rng) < 0.5; }, 1.0 * f));
  }
  PhaseParams p = params();
  p.drift_min_frames = 4;
  const auto r = classify_run(frames, p);
  CHECK(r.label == "glassy");
  CHECK(r.drift.tested);
  CHECK(r.order.size() == 12);
  CHECK(r.order.back() > r.order.front());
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
