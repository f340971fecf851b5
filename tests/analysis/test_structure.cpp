// g(r), its peaks, psi6 and the fluid / crystal criterion on a triangular lattice, a dilute
// random gas, and an ideal gas (which tests the wall correction).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "analysis/structure.hpp"
#include "analysis/synthetic_configs.hpp"

using namespace granmix;

TEST_CASE("a hexagonal packing shows the sqrt(3) D peak and is a crystal", "[structure]") {
  const double Lx = 60.0, Ly = 16.0, D = 1.0;
  auto c = testing::make_config(testing::hex_lattice(Lx, Ly, D, 0.04, 1), Lx, Ly, D,
                                [](double, double) { return true; });
  const auto rdf = radial_distribution(c, 0, 5.0, 0.05);
  const auto s = classify_structure(rdf);
  CHECK(s.diameter == Approx(1.0));
  CHECK(s.peak_at_D);
  CHECK(s.peak_at_sqrt3D);
  CHECK(s.peak_at_2D);
  CHECK(s.crystal);
  const auto psi = hexatic_order(c, 0);
  // Jitter 0.04 D rotates bonds by ~0.06 rad, so |psi6| ~ cos(6 * 0.06) ~ 0.93 in the bulk;
  // the two wall rows have 4 neighbours but stay ordered.
  CHECK(psi.local > 0.8);
  CHECK(psi.global > 0.8);
  CHECK(psi.ordered_fraction > 0.9);
}

TEST_CASE("a dilute random gas is fluid", "[structure]") {
  const double Lx = 320.0, Ly = 16.0, D = 1.0;
  auto c = testing::make_config(testing::rsa_gas(Lx, Ly, D, 0.12, 2), Lx, Ly, D,
                                [](double, double) { return true; });
  const auto rdf = radial_distribution(c, 0, 5.0, 0.05);
  const auto s = classify_structure(rdf);
  CHECK_FALSE(s.crystal);
  CHECK_FALSE(s.peak_at_sqrt3D);
  const auto psi = hexatic_order(c, 0);
  CHECK(psi.local < 0.2);  // almost no grain has 4 neighbours at 12 % coverage
}

TEST_CASE("g(r) of an ideal gas is 1 up to the walls (wall correction)", "[structure]") {
  // Uniform points in a narrow tray: without the correction g(4) would be ~25 % low.
  const double Lx = 200.0, Ly = 8.0;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ux(0, Lx), uy(0, Ly);
  RdfAccumulator acc(0, 5.0, 0.5);
  for (int frame = 0; frame < 10; ++frame) {
    std::vector<testing::Point> pts(1500);
    for (auto& p : pts) p = {ux(rng), uy(rng)};
    acc.add(testing::make_config(pts, Lx, Ly, 0.1, [](double, double) { return true; }));
  }
  const auto rdf = acc.result();
  for (std::size_t b = 1; b < rdf.g.size(); ++b) {
    // 15000 grains, ~1e4-1e5 pairs per bin: Poisson error below 1 %; 5 g_err + 1 % bounds it.
    CHECK(std::abs(rdf.g[b] - 1.0) < 5 * rdf.g_err[b] + 0.01);
  }
  CHECK(rdf.frames == 10);
}

TEST_CASE("r_max beyond half the tray is rejected", "[structure]") {
  Configuration c;
  c.Lx = 8.0;
  c.Ly = 8.0;
  RdfAccumulator acc(0, 5.0, 0.1);
  CHECK_THROWS_AS(acc.add(c), std::invalid_argument);
}
