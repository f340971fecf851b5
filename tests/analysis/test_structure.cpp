// g(r), its peaks, psi6 and the fluid / crystal criterion on a triangular lattice, a dilute
// random gas, and an ideal gas (which tests the wall correction).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "analysis/structure.hpp"
#include "analysis/synthetic_configs.hpp"

using namespace granmix;

namespace {
// The local g(r) of an ideal gas filling stripes of width W: over the stripe, the mean fraction of
// the circle of radius r inside it over the mean fraction of the disc of radius R inside it.
double stripe_edge_bias(double r, double R, double W) {
  const double pi = 3.14159265358979323846;
  auto circle = [&](double d) { return d < r ? 1.0 - std::acos(d / r) / pi : 1.0; };
  auto disc = [&](double d) {
    return d < R ? 1.0 - (R * R * std::acos(d / R) - d * std::sqrt(R * R - d * d)) / (pi * R * R) : 1.0;
  };
  double num = 0.0, den = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) / n * W;
    num += circle(x) + circle(W - x) - 1.0;
    den += disc(x) + disc(W - x) - 1.0;
  }
  return num / den;
}
}  // namespace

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

TEST_CASE("g(r) normalised by the local density is 1 for an ideal gas, in the bulk and in stripes",
          "[structure]") {
  // Uniform points, 30 frames of 1500: ~1e4-1e5 pairs per bin, Poisson error below 1 %.
  const double Lx = 200.0, Ly = 8.0, R = 3.0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0, Lx), uy(0, Ly), u01(0, 1);
  RdfAccumulator bulk(0, 5.0, 0.5, R), striped_local(0, 5.0, 0.5, R), striped_global(0, 5.0, 0.5);
  for (int frame = 0; frame < 30; ++frame) {
    std::vector<testing::Point> pts(1500), stripe_pts;
    for (auto& p : pts) p = {ux(rng), uy(rng)};
    bulk.add(testing::make_config(pts, Lx, Ly, 0.1, [](double, double) { return true; }));
    // The same density inside stripes 25 cm wide every 50 cm: the species covers half the tray.
    for (int i = 0; i < 1500; ++i) {
      const double x = 50.0 * std::floor(u01(rng) * 4.0) + 25.0 * u01(rng);
      stripe_pts.push_back({x, uy(rng)});
    }
    const auto c = testing::make_config(stripe_pts, Lx, Ly, 0.1, [](double, double) { return true; });
    striped_local.add(c);
    striped_global.add(c);
  }
  const auto gb = bulk.result(), gl = striped_local.result(), gg = striped_global.result();
  for (std::size_t b = 1; b < gb.g.size(); ++b)  // walls and local discs both corrected exactly
    CHECK(std::abs(gb.g[b] - 1.0) < 5 * gb.g_err[b] + 0.01);
  for (std::size_t b = 1; b < 4; ++b) {  // r = 0.75 .. 1.75 cm, the D and sqrt(3) D shells
    // The tray-wide density is half the stripes' own: g ~ 2 (less the annulus beyond the edges:
    // 2 r / (pi * 25) of it for r << 25, below 5 %).
    CHECK(gg.g[b] == Approx(2.0).epsilon(0.08));
    // Locally normalised: a grain within R of an edge has its R-disc cut more than its r-circle,
    // so g > 1 near the edges by the ratio of the stripe-averaged fractions (2-3 % here, computed
    // by quadrature); 2 % bounds the Poisson error and the bin's spread in r.
    CHECK(gl.g[b] == Approx(stripe_edge_bias(gl.r[b], R, 25.0)).epsilon(0.02));
    CHECK(std::abs(gl.g[b] - 1.0) < 0.06);  // bias (<= 3.4 % at R = 3) plus the 2 % above
  }
}
