// The compared mode's growth over a seed ensemble: means, seed band and the model's RMS
// difference on curves with a known answer.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "app/sweep/sweep_growth_band.hpp"

using namespace granmix;
namespace fs = std::filesystem;

namespace {
// DEM |h_m| = c t + noise per seed (c drawn per seed), the model exactly c_model t.
SeedAmplitudes seed_curve(std::mt19937& rng, double c_seed, double c_model, int frames) {
  std::normal_distribution<double> noise(0.0, 0.02);
  SeedAmplitudes s;
  for (int i = 0; i < frames; ++i) {
    const double t = 0.5 * i;
    s.t.push_back(t);
    s.dem.push_back(c_seed * t + noise(rng));
    s.model.push_back(c_model * t);
  }
  return s;
}
}  // namespace

TEST_CASE("growth band: the mean, seed sd and sem of the DEM and the model's RMS difference", "[sweep]") {
  std::mt19937 rng(4);
  std::normal_distribution<double> spread(0.12, 0.03);
  std::vector<SeedAmplitudes> seeds;
  for (int k = 0; k < 400; ++k) seeds.push_back(seed_curve(rng, spread(rng), 0.15, 21));
  const GrowthBand b = growth_band(seeds);
  REQUIRE(b.rows.size() == 21);
  CHECK(b.seeds == 400);
  CHECK(b.skipped == 0);
  const GrowthBandRow& last = b.rows.back();  // t = 10 s
  // mean 1.2 cm, sd sqrt((10 * 0.03)^2 + 0.02^2) = 0.3007 cm; 400 seeds: sem 0.015 cm, and the
  // sd known to ±3.5 %.
  CHECK(last.dem_mean == Approx(1.2).margin(0.05));
  CHECK(last.dem_std == Approx(0.3007).epsilon(0.1));
  CHECK(last.dem_sem == Approx(last.dem_std / 20).epsilon(1e-9));
  CHECK(last.model_mean == Approx(1.5).epsilon(1e-12));
  CHECK(last.n_model == 400);
  // The model overshoots by 0.03 t: over t = 0.5 i, i = 0 … 20, mean t² = 0.25 × 143.5 = 35.875
  // s², so the RMS is 0.03 × 5.99 = 0.180 cm (the seeds' mean c is known to ±0.0015, 5 %),
  // relative to the mean amplitude 0.12 × 5 = 0.6 cm: 0.30.
  REQUIRE(b.compared);
  CHECK(b.rms_cm == Approx(0.03 * std::sqrt(35.875)).epsilon(0.1));
  CHECK(b.rms_rel == Approx(b.rms_cm / 0.6).epsilon(0.1));
  // 0.03 t exceeds 2 sem = 2 sqrt((0.03 t)² + 0.02²)/20 from t = 0.5 s on; at t = 0 both are 0 ± noise.
  CHECK(b.within_2sem < 0.1);
}

TEST_CASE("growth band: curves on other frame times are skipped, and without a model nothing is compared", "[sweep]") {
  std::mt19937 rng(5);
  std::vector<SeedAmplitudes> seeds = {seed_curve(rng, 0.1, 0.1, 11), seed_curve(rng, 0.1, 0.1, 11),
                                       seed_curve(rng, 0.1, 0.1, 9)};
  for (auto& s : seeds) std::fill(s.model.begin(), s.model.end(), NAN);
  const GrowthBand b = growth_band(seeds);
  CHECK(b.seeds == 2);
  CHECK(b.skipped == 1);
  CHECK_FALSE(b.compared);
  CHECK(b.rows.front().n_model == 0);
  const std::string csv = growth_band_csv(b);
  CHECK(csv.find("nan") == std::string::npos);  // never NaN as a result: empty cells
}

TEST_CASE("growth band: compare/amplitudes.csv is read by column name", "[sweep]") {
  const fs::path dir = fs::temp_directory_path() / ("granmix_band_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path f = dir / "amplitudes.csv";
  {
    std::ofstream o(f);
    o << "t,dem_amplitude,dem_mode_amplitude,model_predicted_amplitude,model_predicted_mode_amplitude\n"
         "0,0.2,0.01,0.2,0.01\n0.5,0.3,0.05,0.25,\n";
  }
  const SeedAmplitudes s = read_compare_amplitudes(f.string());
  REQUIRE(s.t.size() == 2);
  CHECK(s.dem[1] == Approx(0.05));
  CHECK(s.model[0] == Approx(0.01));
  CHECK(std::isnan(s.model[1]));
  {
    std::ofstream o(f);
    o << "t,dem_amplitude\n0,0.2\n";
  }
  CHECK_THROWS_WITH(read_compare_amplitudes(f.string()), Catch::Contains("dem_mode_amplitude"));
  fs::remove_all(dir);
}

TEST_CASE("growth band: the model is compared with the DEM over the seeds it predicted", "[sweep]") {
  // Seeds A and B grow at 0.1 cm/s, seed C at 0.3; the model predicts each exactly, but C's
  // prediction failed. Against the DEM's mean over all three seeds (0.167 t) the mean prediction
  // (0.1 t) would be off by 0.067 t; over the seeds it predicted it is exact.
  std::mt19937 rng(6);
  std::vector<SeedAmplitudes> seeds = {seed_curve(rng, 0.1, 0.1, 11), seed_curve(rng, 0.1, 0.1, 11),
                                       seed_curve(rng, 0.3, 0.3, 11)};
  for (auto& s : seeds)
    for (std::size_t i = 0; i < s.t.size(); ++i) s.dem[i] = s.model[i];  // no noise
  std::fill(seeds[2].model.begin(), seeds[2].model.end(), NAN);
  const GrowthBand b = growth_band(seeds);
  REQUIRE(b.compared);
  CHECK(b.rows.back().n == 3);  // the CSV's DEM mean is still over every seed
  CHECK(b.rows.back().dem_mean == Approx((0.1 + 0.1 + 0.3) * 5 / 3));
  CHECK(b.rms_cm == Approx(0.0).margin(1e-12));
  CHECK(b.rows.back().dem_mean_predicted == Approx(0.1 * 5));  // the pair the model is scored on
  // One predicted seed only: no standard error anywhere, so no share within 2 of them (not 0).
  std::fill(seeds[1].model.begin(), seeds[1].model.end(), NAN);
  const GrowthBand one = growth_band(seeds);
  REQUIRE(one.compared);
  CHECK(std::isnan(one.within_2sem));
  // … and the CSV's model spread over one seed is empty, not 0.
  const std::string csv = growth_band_csv(one);
  CHECK(csv.find(",1,0.5,,0.5\n") != std::string::npos);  // t = 5 s: n_model 1, mean 0.5 cm, no sd; DEM over it 0.5
}
