// The late-window stripe wavelength on synthetic striped packings with a known, non-integer
// number of periods over the tray (a defect at the seam), with and without label noise, and on
// random mixtures (no wavelength).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "analysis/spectrum.hpp"
#include "analysis/stripe_wavelength.hpp"
#include "analysis/synthetic_configs.hpp"

using namespace granmix;

namespace {
// Frames 1 s apart of fresh random packings, heavy where x mod lambda < lambda / 2, each label
// flipped with probability `flip`.
std::vector<Configuration> striped_frames(double Lx, double lambda, double flip, int n, unsigned seed) {
  std::vector<Configuration> frames;
  for (int f = 0; f < n; ++f) {
    std::mt19937 rng(seed + f);
    std::bernoulli_distribution flipped(flip);
    frames.push_back(testing::make_config(
        testing::rsa_gas(Lx, 16.0, 1.0, 0.45, seed + 100 + f), Lx, 16.0, 1.0,
        [&](double x, double) { return (std::fmod(x, lambda) < 0.5 * lambda) != flipped(rng); }, 1.0 * f));
  }
  return frames;
}
}  // namespace

TEST_CASE("lambda of stripes with a non-integer number of periods comes back within 3 %", "[wavelength]") {
  const double Lx = 320.0;
  WavelengthParams p;
  p.window = 1.0;  // every frame
  for (double periods : {8.4, 5.7, 11.25}) {
    const double lambda = Lx / periods;
    for (double flip : {0.0, 0.2}) {
      const auto w = stripe_wavelength(striped_frames(Lx, lambda, flip, 6, 17), p);
      INFO("periods " << periods << ", flip " << flip << ": lambda " << w.lambda << " cm");
      REQUIRE(w.ok);
      CHECK(w.frames == 6);
      // 3 %: the requirement; the grid alone (Lx / round(periods)) misses by up to 6 %.
      CHECK(std::abs(w.lambda - lambda) < 0.03 * lambda);
      CHECK(w.lambda_frames_err < 0.03 * lambda);
      CHECK(w.peak_signal_to_noise > w.detection_threshold);
    }
  }
}

TEST_CASE("the sub-grid peak beats the grid: 8.5 periods are not reported as 8 or 9", "[wavelength]") {
  const double Lx = 320.0, lambda = Lx / 8.5;
  WavelengthParams p;
  p.window = 1.0;
  const auto w = stripe_wavelength(striped_frames(Lx, lambda, 0.1, 4, 3), p);
  REQUIRE(w.ok);
  // Symmetric leakage into m = 8 and 9 puts the parabola's top half-way.
  CHECK(w.peak_mode == Approx(8.5).margin(0.15));
}

TEST_CASE("random mixtures report no wavelength", "[wavelength]") {
  // With false_alarm = 0.01 about 1 run in 100 shows a peak; 20 packings of 10 frames each may
  // show at most 2 (the chance of 3 or more is 1e-3).
  WavelengthParams p;
  p.window = 1.0;
  int detected = 0;
  for (unsigned run = 0; run < 20; ++run) {
    std::vector<Configuration> frames;
    for (int f = 0; f < 10; ++f) {
      std::mt19937 rng(1000 * run + f);
      std::bernoulli_distribution coin(0.5);
      frames.push_back(testing::make_config(
          testing::rsa_gas(160.0, 16.0, 1.0, 0.4, 50 * run + f), 160.0, 16.0, 1.0,
          [&](double, double) { return coin(rng); }, f));
    }
    if (stripe_wavelength(frames, p).ok) ++detected;
  }
  CHECK(detected <= 2);
}

// A blocked (glassy) state: one random mixture, the same in every frame. Averaging its frames
// removes none of its noise, so the threshold of n independent frames (≈ 1.3 here for 10 frames)
// is crossed in most runs: the largest of M = 80 exponentials is ≈ ln M. The one-frame threshold
// with the floor's own noise (K = 4 labellings a frame; one frame alone is the hardest case) keeps
// the false alarms at false_alarm: with 0.05, 100 runs expect at most 5; 12 or more has a chance
// below 0.5 %.
TEST_CASE("a frozen random mixture reports no wavelength", "[wavelength]") {
  WavelengthParams p;
  p.window = 1.0;
  p.false_alarm = 0.05;
  for (int frames_per_run : {1, 10}) {
    int detected = 0;
    for (unsigned run = 0; run < 100; ++run) {
      std::mt19937 rng(7000 + run);
      std::bernoulli_distribution coin(0.5);
      const Configuration one = testing::make_config(
          testing::rsa_gas(80.0, 16.0, 1.0, 0.4, 900 + run), 80.0, 16.0, 1.0,
          [&](double, double) { return coin(rng); }, 0.0);
      std::vector<Configuration> frames(frames_per_run, one);
      for (int f = 0; f < frames_per_run; ++f) frames[f].time = f;
      if (stripe_wavelength(frames, p).ok) ++detected;
    }
    INFO(frames_per_run << " frame(s) a run");
    CHECK(detected < 12);
  }
}

TEST_CASE("the late window takes the last quarter of the run", "[wavelength]") {
  // 40 frames: stripes of 40 cm for the first 30 s, 20 cm after; the window [30, 39] sees only 20.
  std::vector<Configuration> frames;
  const auto early = striped_frames(160.0, 40.0, 0.1, 30, 5), late = striped_frames(160.0, 20.0, 0.1, 10, 7);
  for (const auto& c : early) frames.push_back(c);
  for (auto c : late) {
    c.time += 30.0;
    frames.push_back(c);
  }
  const auto w = stripe_wavelength(frames, WavelengthParams{});
  REQUIRE(w.ok);
  CHECK(w.frames == 10);  // t >= 39 - 0.25 * 39 = 29.25
  CHECK(w.t_begin == Approx(30.0));
  CHECK(w.lambda == Approx(20.0).epsilon(0.03));
}

TEST_CASE("wavelength_from_spectra: the floor is taken off before the peak is found", "[wavelength]") {
  // A floor rising towards small m would put the raw peak at m = 1; less the floor it is at m = 6
  // (there the signal is ≈ 100× the floor, above the one-frame threshold ln(40 / 0.01) − 1 ≈ 7.3).
  std::vector<double> S(40), floor(40);
  for (int m = 1; m <= 40; ++m) {
    floor[m - 1] = 1.0 / (m * m * m);
    S[m - 1] = floor[m - 1] + 0.5 * std::exp(-0.5 * (m - 6.3) * (m - 6.3));
  }
  const auto w = wavelength_from_spectra(S, floor, 100.0, 80, 1000, WavelengthParams{});
  REQUIRE(w.ok);
  // The threshold: (1 + t/K)^-K = false_alarm / M with K = 4 labellings × 1000 frames, M = 39
  // modes searched (the 40th, the Nyquist mode of an 80-point grid, is not); for one frame, K = 4.
  const auto t_of = [](double K) { return K * (std::pow(39 / 0.01, 1 / K) - 1) - 1; };
  CHECK(w.detection_threshold == Approx(t_of(4000)).epsilon(1e-9));
  CHECK(wavelength_from_spectra(S, floor, 100.0, 80, 1, WavelengthParams{}).detection_threshold ==
        Approx(t_of(4)).epsilon(1e-9));
  // A Gaussian in m is a parabola in log: the top is found exactly.
  CHECK(w.peak_mode == Approx(6.3).epsilon(1e-9));
  CHECK(w.lambda == Approx(100.0 / 6.3).epsilon(1e-9));
}

TEST_CASE("wavelength_from_spectra: only an even grid's last mode is the Nyquist mode", "[wavelength]") {
  // A flat floor and a peak at the last mode m = 20: on a grid of 40 points that is the Nyquist
  // mode and is not searched (19 modes, no wavelength); on 41 points it is an ordinary mode
  // (20 modes searched), found at m = 20 (no m = 21 to fit a parabola through).
  std::vector<double> S(20, 1.0), floor(20, 1.0);
  S[19] = 100.0;
  const auto even = wavelength_from_spectra(S, floor, 100.0, 40, 4, WavelengthParams{});
  CHECK_FALSE(even.ok);
  const auto odd = wavelength_from_spectra(S, floor, 100.0, 41, 4, WavelengthParams{});
  REQUIRE(odd.ok);
  CHECK(odd.peak_mode == 20.0);
  CHECK(odd.lambda == Approx(5.0).epsilon(1e-12));
  const auto t_of = [](double M, double K) { return K * (std::pow(M / 0.01, 1 / K) - 1) - 1; };
  CHECK(odd.detection_threshold == Approx(t_of(20, 16)).epsilon(1e-9));
}

TEST_CASE("the floor of a two-size random mixture is its own spectrum's level", "[wavelength]") {
  // Fig. 3b's mixture: heavy D = 1 cm at phi_b = 0.30, light D = 0.7 cm at phi_s = 0.28, so 34 %
  // of the grains but 52 % of the area are heavy, species drawn at random on random places: a
  // random mixture, whose S and shuffled floor S0 have the same mean. Shuffling the labels
  // without the radii gives the heavy grains the light ones' sizes too, a heavy area fraction
  // near 34 %, and a floor 11 % low (the mean below came out 1.12 that way).
  // 60 frames, 4 labellings each: per mode S / S0 scatters by ≈ 15 %, its mean over the 100
  // longest modes (the kernel leaves little above) by ≈ 1.5 %: 5 % is > 3 of them.
  const double Lx = 320.0, Ly = 16.0, heavy_number_fraction = (0.30 / 1.0) / (0.30 / 1.0 + 0.28 / 0.49);
  std::vector<Configuration> frames;
  for (int f = 0; f < 60; ++f) {
    std::mt19937 rng(500 + f);
    std::bernoulli_distribution heavy(heavy_number_fraction);
    Configuration c = testing::make_config(testing::rsa_gas(Lx, Ly, 1.0, 0.45, 900 + f), Lx, Ly, 1.0,
                                           [&](double, double) { return heavy(rng); }, 1.0 * f);
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c.species[i] == 1) c.radius[i] = 0.35;
    frames.push_back(std::move(c));
  }
  WavelengthParams p;
  p.window = 1.0;
  const auto w = stripe_wavelength(frames, p);
  REQUIRE(w.S.size() == 320);
  double mean_ratio = 0.0;
  for (std::size_t i = 0; i < 100; ++i) mean_ratio += w.S[i] / w.S_floor[i] / 100.0;
  CHECK(mean_ratio == Approx(1.0).margin(0.05));
  CHECK_FALSE(w.ok);
}

TEST_CASE("lambda's error over frames is not measured where one frame carries the peak", "[wavelength]") {
  // Three frames, one striped and two random: the window's mean shows the stripes, but without
  // the striped frame no peak is detected, so the jackknife cannot be formed from the replicates
  // that remain (they would all agree and report a spread near 0). Two frames: too few.
  const double Lx = 320.0, lambda = 40.0;
  auto frames = striped_frames(Lx, lambda, 0.0, 1, 5);
  for (int f = 1; f < 3; ++f) {
    std::mt19937 rng(70 + f);
    std::bernoulli_distribution coin(0.5);
    frames.push_back(testing::make_config(testing::rsa_gas(Lx, 16.0, 1.0, 0.45, 80 + f), Lx, 16.0, 1.0,
                                          [&](double, double) { return coin(rng); }, 1.0 * f));
  }
  WavelengthParams p;
  p.window = 1.0;
  const auto w = stripe_wavelength(frames, p);
  REQUIRE(w.ok);
  CHECK(w.lambda == Approx(lambda).epsilon(0.03));
  CHECK(std::isnan(w.lambda_frames_err));
  // Every frame striped: each replicate detects the peak, and the error is measured.
  const auto all = stripe_wavelength(striped_frames(Lx, lambda, 0.1, 3, 5), p);
  REQUIRE(all.ok);
  CHECK(std::isfinite(all.lambda_frames_err));
  const auto two = stripe_wavelength(striped_frames(Lx, lambda, 0.1, 2, 5), p);
  REQUIRE(two.ok);
  CHECK(std::isnan(two.lambda_frames_err));
}
