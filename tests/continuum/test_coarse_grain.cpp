// Coarse-grained fields: area conservation with mirrored walls and periodic x, heavy fraction in
// segregated and empty regions, and the two stripe profiles.
#include <catch2/catch.hpp>
#include <cmath>

#include "continuum/coarse_grain.hpp"

using namespace granmix;
namespace {
constexpr double kPi = 3.14159265358979323846;

Configuration grains(const std::vector<double>& x, const std::vector<double>& y, const std::vector<int>& s,
                     double Lx, double Ly, double R = 0.5) {
  Configuration c;
  c.Lx = Lx;
  c.Ly = Ly;
  c.time = 1.25;
  c.species_names = {"b", "s"};
  c.x = x;
  c.y = y;
  c.species = s;
  c.radius.assign(x.size(), R);
  c.mass.assign(x.size(), 1.0);
  c.vx.assign(x.size(), 0.0);
  c.vy.assign(x.size(), 0.0);
  return c;
}
}  // namespace

TEST_CASE("coarse-grained area is conserved at walls and across the period", "[coarse_grain]") {
  // Grains at a wall, in a corner across the periodic seam, and in the bulk.
  auto c = grains({0.1, 19.9, 10.0, 5.0}, {0.2, 7.9, 4.0, 0.0}, {0, 1, 0, 1}, 20.0, 8.0);
  const auto f = coarse_grain(c, 0, 1.0, 0.25);
  CHECK(f.nx == 80);
  CHECK(f.ny == 32);
  CHECK(f.time == 1.25);
  double total = 0.0;
  for (double d : f.density) total += d * f.dx() * f.dy();
  // Midpoint sums of a Gaussian of width 4 cells are exact to ~1e-10; the 4 w cut-off loses 3e-4.
  CHECK(total == Approx(4 * kPi * 0.25).epsilon(1e-3));
}

TEST_CASE("heavy fraction: 1 and 0 inside segregated layers, 0.5 where empty", "[coarse_grain]") {
  std::vector<double> x, y;
  std::vector<int> s;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 8; ++j) {  // rows y = 0.5 .. 7.5 over a 16 cm tray: top half empty
      x.push_back(i + 0.5);
      y.push_back(j + 0.5);
      s.push_back(j < 4 ? 0 : 1);
    }
  const auto f = coarse_grain(grains(x, y, s, 40.0, 16.0), 0, 1.0, 0.5);
  // y = 1.25: the nearest light row (y = 4.5) is 3.25 w away, weight e^{-5.3} ~ 0.5 % of a heavy one.
  CHECK(f.c(10, 2) > 0.99);
  CHECK(f.c(10, 13) < 0.01);  // y = 6.75, the mirror case
  CHECK(f.c(10, 30) == 0.5);  // y = 15.25: empty
  // Either side of the contact line y = 4 the fractions are mirror images up to the far wall.
  CHECK(f.c(10, 7) > 0.5);
  CHECK(f.c(10, 8) < 0.5);
  CHECK(f.c(10, 7) + f.c(10, 8) == Approx(1.0).margin(0.02));
  const auto prof = stripe_profile(f);
  for (double v : prof) CHECK(v == Approx(0.5).margin(1e-9));  // equal heavy and light area
}

TEST_CASE("stripe profile follows stripes in x, both from the field and from the grains", "[coarse_grain]") {
  std::vector<double> x, y;
  std::vector<int> s;
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 16; ++j) {
      x.push_back(i + 0.5);
      y.push_back(j + 0.5);
      s.push_back((i / 8) % 2 == 0 ? 0 : 1);  // stripes 8 cm wide
    }
  const auto c = grains(x, y, s, 64.0, 16.0);
  const auto f = coarse_grain(c, 0, 1.0, 0.5);
  const auto prof = stripe_profile(f);
  const auto direct = stripe_profile(c, 0, 1.0, f.nx);
  CHECK(prof[8] == Approx(1.0).margin(1e-3));   // x = 4.25, centre of a heavy stripe
  CHECK(prof[24] == Approx(0.0).margin(1e-3));  // x = 12.25, centre of a light stripe
  CHECK(direct.mean_fraction == Approx(0.5));
  for (int j = 0; j < f.nx; ++j) CHECK(direct.c[j] == Approx(prof[j]).margin(1e-6));
  // Binomial noise of a random mixture: ~ 1/4 / n_eff with n_eff ~ 16 rows * 3.5 columns.
  CHECK(direct.noise_var[0] > 0.001);
  CHECK(direct.noise_var[0] < 0.01);
}

TEST_CASE("coarse_grain rejects bad arguments", "[coarse_grain]") {
  auto c = grains({1.0}, {1.0}, {0}, 10.0, 10.0);
  CHECK_THROWS_AS(coarse_grain(c, 0, 0.0, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(coarse_grain(c, 0, 1.0, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(coarse_grain(c, 5, 1.0, 0.5), std::invalid_argument);
}
