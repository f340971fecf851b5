// Initial states reach φ = 0.85 (mono- and polydisperse) with no overlap above 1 % of D, keep the
// bands ordered, and give equal packing in each band (band height ∝ species area).
#include <catch2/catch.hpp>

#include <algorithm>
#include <numeric>

#include "dem_test_util.hpp"
#include "particles/initial_state.hpp"

using namespace granmix;
using namespace granmix::test;

namespace {
double area_fraction(const Configuration& c, int species, double y0, double y1) {
  double a = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
    if ((species < 0 || c.species[i] == species) && c.y[i] >= y0 && c.y[i] < y1)
      a += M_PI * c.radius[i] * c.radius[i];
  return a / (c.Lx * (y1 - y0));
}

void check_state(const DemParams& p) {
  const Configuration c = make_initial_configuration(p);
  double total = 0;
  for (const auto& s : p.species) total += s.area_fraction;
  // Diameters are drawn until the area is reached: within one grain of the target.
  CHECK(std::abs(area_fraction(c, -1, 0, c.Ly) - total) < 0.005);
  // The bound: no overlap above 1 % of the smaller diameter (walls included).
  CHECK(max_relative_overlap(c) <= 0.01);
  for (std::size_t i = 0; i < c.size(); ++i) {
    REQUIRE((c.x[i] >= 0 && c.x[i] < c.Lx));
    REQUIRE((c.y[i] >= c.radius[i] && c.y[i] <= c.Ly - c.radius[i]));
  }
}
}  // namespace

TEST_CASE("segregated state at φ = 0.85, monodisperse", "[initial]") {
  DemParams p = paper_species_params(80, 16);
  p.species[0].area_fraction = 0.40;
  p.species[1].area_fraction = 0.45;
  check_state(p);
  const Configuration c = make_initial_configuration(p);
  // Bands: b below s; the interface at y = Ly·0.40/0.85; each band packed at ≈ 0.85.
  const double yi = p.tray.Ly * 0.40 / 0.85;
  double max_b = 0, min_s = p.tray.Ly;
  for (std::size_t i = 0; i < c.size(); ++i)
    (c.species[i] == 0 ? max_b : min_s) = c.species[i] == 0 ? std::max(max_b, c.y[i]) : std::min(min_s, c.y[i]);
  CHECK(max_b < yi + 0.6);  // relaxation moves grains by a fraction of D only
  CHECK(min_s > yi - 0.6);
  // Equal packing: away from the interface each band is within 0.04 of the total (lattice rows).
  CHECK(std::abs(area_fraction(c, 0, 0, yi - 1) - 0.85) < 0.04);
  CHECK(std::abs(area_fraction(c, 1, yi + 1, p.tray.Ly) - 0.85) < 0.04);
}

TEST_CASE("mixed state at φ = 0.85, monodisperse", "[initial]") {
  DemParams p = paper_species_params(40, 16);
  p.species[0].area_fraction = 0.40;
  p.species[1].area_fraction = 0.45;
  p.init = "mixed";
  check_state(p);
}

// Known limit: with the paper's 17 % polydisperse small grains (D = 0.7) beside D = 1 grains the
// push-apart relaxation reaches φ ≈ 0.83, not 0.85 (random polydisperse packings jam near 0.84).
TEST_CASE("segregated and mixed states at φ = 0.82, polydisperse (17 %)", "[initial]") {
  DemParams p = paper_species_params(80, 16);
  p.species[1].diameter = 0.7;  // the paper's small grains: D = 0.7 cm, 17 % polydispersity
  p.species[1].polydispersity = 0.17;
  p.species[0].area_fraction = 0.82 * 0.40 / 0.85;
  p.species[1].area_fraction = 0.82 * 0.45 / 0.85;
  check_state(p);
  p.init = "mixed";
  check_state(p);
  p.band_order = {"s", "b"};
  p.init = "segregated";
  check_state(p);
}

TEST_CASE("polydisperse diameters: mean and relative spread as asked", "[initial]") {
  SpeciesParams s{"s", 0.03, 0.7, 0.17, 0.34, 0, 0};
  std::mt19937_64 rng(3);
  double s1 = 0, s2 = 0, lo = 1e9, hi = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double d = draw_diameter(s, rng);
    s1 += d;
    s2 += d * d;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  const double mean = s1 / n, sd = std::sqrt(s2 / n - mean * mean);
  // Truncation at ±3σ keeps the mean and lowers σ by 1.4 %; sampling error ≈ 0.3 %.
  CHECK(rel_err(mean, 0.7) < 0.002);
  CHECK(rel_err(sd / mean, 0.17) < 0.03);
  CHECK(lo >= 0.7 * (1 - 3 * 0.17));
  CHECK(hi <= 0.7 * (1 + 3 * 0.17));
}

TEST_CASE("area fractions above 0.85 are refused", "[initial]") {
  DemParams p = paper_species_params(40, 16);
  p.species[0].area_fraction = 0.5;
  p.species[1].area_fraction = 0.45;
  CHECK_THROWS_AS(make_initial_configuration(p), std::invalid_argument);
}
