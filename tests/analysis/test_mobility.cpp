// Non-affine displacement of a species: a rigid sway is no displacement, a diffusing gas spreads
// as sqrt(4 D t) across the periodic seam, and a grain's own step is seen whatever the sway.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "analysis/mobility.hpp"
#include "analysis/synthetic_configs.hpp"

using namespace granmix;

TEST_CASE("a rigid sway of the whole species is no displacement", "[mobility]") {
  const auto pts = testing::rsa_gas(64.0, 16.0, 1.0, 0.4, 1);
  std::vector<Configuration> frames;
  for (int f = 0; f < 20; ++f) {
    auto c = testing::make_config(
        pts, 64.0, 16.0, 1.0, [](double, double) { return true; }, 0.1 * f);
    for (auto& x : c.x) x = std::fmod(x + 7.5 * std::sin(1.3 * f) + 64.0, 64.0);  // the tray's 7.5 cm sway
    frames.push_back(c);
  }
  const auto m = species_mobility(frames, 0);
  REQUIRE(m.rms.size() == 20);
  CHECK(m.final_rms() < 1e-9);
  CHECK(m.diameter == Approx(1.0));
}

TEST_CASE("random walks across the seam spread as sqrt(4 D t)", "[mobility]") {
  // 4000 walkers, steps of sd 0.7 cm per axis per frame, 50 frames: rms = 0.7 sqrt(2 * 50) = 7 cm.
  // The walkers wrap around x many times; the sample rms has a relative error ~ 1/sqrt(2 * 4000).
  const double Lx = 20.0, Ly = 1e6;
  std::mt19937 rng(3);
  std::normal_distribution<double> step(0.0, 0.7);
  std::uniform_real_distribution<double> ux(0, Lx);
  Configuration c;
  c.Lx = Lx;
  c.Ly = Ly;
  c.species_names = {"b"};
  for (int i = 0; i < 4000; ++i) c.add_grain(0, ux(rng), 0.5 * Ly, 0.5, 1.0);
  std::vector<Configuration> frames{c};
  for (int f = 1; f <= 50; ++f) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      c.x[i] = std::fmod(c.x[i] + step(rng) + 10 * Lx, Lx);
      c.y[i] += step(rng);
    }
    c.time = f;
    frames.push_back(c);
  }
  const auto m = species_mobility(frames, -1);
  CHECK(m.final_rms() == Approx(7.0).epsilon(0.05));  // 5 %: over 4 standard errors
  CHECK(m.rms[25] == Approx(0.7 * std::sqrt(50.0)).epsilon(0.05));
}

TEST_CASE("frames with other grains are refused", "[mobility]") {
  const auto a = testing::make_config(testing::rsa_gas(32.0, 16.0, 1.0, 0.3, 1), 32.0, 16.0, 1.0,
                                      [](double, double) { return true; });
  auto b = a;
  b.add_grain(0, 1.0, 1.0, 0.5, 1.0);
  CHECK_THROWS_AS(species_mobility({a, b}, 0), std::invalid_argument);
}
