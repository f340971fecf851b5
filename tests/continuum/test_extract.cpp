// Interface extraction from a segregated configuration with a known sinusoidal boundary, from
// either side, and the mixing-zone width where columns cross 1/2 several times.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "continuum/coarse_grain.hpp"
#include "continuum/extract.hpp"

using namespace granmix;
namespace {
constexpr double kPi = 3.14159265358979323846;

// Jittered square packing of unit grains filling the tray; species 0 where heavy(x, y).
template <class F>
Configuration packing(double Lx, double Ly, F heavy) {
  Configuration c;
  c.Lx = Lx;
  c.Ly = Ly;
  c.species_names = {"b", "s"};
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> j(-0.1, 0.1);
  for (int i = 0; i < static_cast<int>(Lx); ++i)
    for (int k = 0; k < static_cast<int>(Ly); ++k) {
      const double x = i + 0.5 + j(rng), y = k + 0.5 + j(rng);
      c.x.push_back(x);
      c.y.push_back(y);
      c.radius.push_back(0.5);
      c.species.push_back(heavy(x, y) ? 0 : 1);
    }
  c.vx.assign(c.size(), 0.0);
  c.vy.assign(c.size(), 0.0);
  c.mass.assign(c.size(), 1.0);
  return c;
}
}  // namespace

TEST_CASE("extract_interface recovers a sinusoidal boundary within a grain", "[extract]") {
  const double Lx = 64.0, Ly = 16.0;
  auto h0 = [&](double x) { return 8.0 + 2.5 * std::sin(2 * kPi * 2 * x / Lx); };
  for (bool below : {true, false}) {
    auto c = packing(Lx, Ly, [&](double x, double y) { return below ? y < h0(x) : y > h0(x); });
    c.time = 3.0;
    const auto f = coarse_grain(c, 0, 1.0, 0.5);
    const auto m = extract_interface(f, below);
    REQUIRE(m.h.size() == static_cast<std::size_t>(f.nx));
    CHECK(m.L == Lx);
    CHECK(m.time == 3.0);
    double worst = 0.0;
    for (std::size_t i = 0; i < m.h.size(); ++i) {
      worst = std::max(worst, std::abs(m.h[i] - h0(m.x[i])));
      CHECK(m.crossings[i] == 1);
      CHECK(m.mixing_width[i] == 0.0);
    }
    CHECK(worst < 1.0);  // within one grain diameter, as the issue asks
  }
}

TEST_CASE("several crossings give the mixing-zone width, no crossing goes to a wall", "[extract]") {
  const double Lx = 32.0, Ly = 16.0;
  // Heavy below y = 5, a light band 5..8, a heavy band 8..11, light above.
  auto c = packing(Lx, Ly, [](double, double y) { return y < 5 || (y > 8 && y < 11); });
  const auto m = extract_interface(coarse_grain(c, 0, 0.7, 0.5), true);
  for (std::size_t i = 0; i < m.h.size(); ++i) {
    CHECK(m.crossings[i] == 3);
    CHECK(m.h[i] == Approx(5.0).margin(1.0));
    CHECK(m.mixing_width[i] == Approx(6.0).margin(1.0));
  }
  auto all_heavy = packing(Lx, Ly, [](double, double) { return true; });
  const auto mh = extract_interface(coarse_grain(all_heavy, 0, 1.0, 0.5), true);
  CHECK(mh.h[0] == Ly);
  CHECK(mh.crossings[0] == 0);
  const auto ml = extract_interface(coarse_grain(all_heavy, 1, 1.0, 0.5), true);
  CHECK(ml.h[0] == 0.0);
}
