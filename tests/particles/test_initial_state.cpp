// Initial states reach φ = 0.85, monodisperse and with 17 % polydispersity, with no overlap above 1 % of D,
// keep the bands ordered, and give equal packing in each band (band height ∝ species area).
#include <algorithm>
#include <catch2/catch.hpp>
#include <numeric>

#include "dem_test_util.hpp"
#include "particles/initial_state.hpp"
#include "particles/simulation.hpp"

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

// The soft-disk energy the relaxation and the swaps minimise, by brute force over all pairs:
// U = ½ Σ_pairs δ² + ½·100 Σ_walls δ², x periodic (minimum image).
double overlap_energy(const Configuration& c) {
  double u = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double lo = std::max(0.0, c.radius[i] - c.y[i]), hi = std::max(0.0, c.y[i] + c.radius[i] - c.Ly);
    u += 50 * (lo * lo + hi * hi);
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      double dx = c.x[i] - c.x[j];
      dx -= c.Lx * std::round(dx / c.Lx);
      const double dy = c.y[i] - c.y[j];
      const double delta = c.radius[i] + c.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (delta > 0) u += 0.5 * delta * delta;
    }
  }
  return u;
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
    (c.species[i] == 0 ? max_b : min_s) =
        c.species[i] == 0 ? std::max(max_b, c.y[i]) : std::min(min_s, c.y[i]);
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
  p.init = InitialState::mixed;
  check_state(p);
}

// With the paper's 17 % polydisperse small grains (D = 0.7) beside D = 1 grains, random packings
// jam near φ ≈ 0.84 (push-apart plus FIRE alone leave 3.3–3.6 % at 0.85); swaps of sizes within
// the small species bring 0.85 within the bound, segregated (both band orders) and mixed.
TEST_CASE("segregated and mixed states at φ = 0.85, polydisperse (17 %)", "[initial]") {
  DemParams p = paper_species_params(40, 16);
  with_paper_small_grains(p);
  p.species[0].area_fraction = 0.40;
  p.species[1].area_fraction = 0.45;
  check_state(p);
  p.init = InitialState::mixed;
  check_state(p);
  p.band_order = {"s", "b"};
  p.init = InitialState::segregated;
  check_state(p);
}

// The swap moves keep each species' set of sizes: the diameter distribution asked for is the one
// simulated, and no grain changes species or position.
TEST_CASE("swaps keep positions, species and each species' sizes", "[initial]") {
  DemParams p = paper_species_params(40, 16);
  with_paper_small_grains(p);
  p.species[0].area_fraction = 0.38;
  p.species[1].area_fraction = 0.42;
  p.init = InitialState::mixed;
  // Any dense, overlapping configuration will do: a relaxed φ = 0.80 state (no swaps needed to
  // reach it) with all grains grown by 3 % (φ ≈ 0.85).
  Configuration c = make_initial_configuration(p);
  for (auto& r : c.radius) r *= 1.03;
  const Configuration before = c;
  const double u_before = overlap_energy(c);
  const int swaps = swap_diameters(c, 11, 64);
  CHECK(swaps > 0);
  REQUIRE(c.size() == before.size());
  for (int s = 0; s < 2; ++s) {
    std::vector<double> a, b;
    for (std::size_t i = 0; i < c.size(); ++i) {
      REQUIRE(c.species[i] == before.species[i]);
      REQUIRE(c.x[i] == before.x[i]);
      REQUIRE(c.y[i] == before.y[i]);
      if (c.species[i] == s) {
        a.push_back(c.radius[i]);
        b.push_back(before.radius[i]);
      }
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    CHECK(a == b);
  }
  // Each accepted swap lowers U (brute force here, independent of the swap code's neighbour list).
  CHECK(overlap_energy(c) < u_before);
}

// Analytic case: a grain too big for its spot (R = 0.6 against the wall at y = 0.5: overlap 0.1)
// and a grain of its species with room (R = 0.4, alone mid-tray) exchange sizes, masses with
// them; a grain of another species with room is never a partner. Afterwards nothing overlaps and
// a second pass finds nothing to swap.
TEST_CASE("a squeezed grain swaps its size with a same-species grain that has room", "[initial]") {
  Configuration c;
  c.Lx = 20;
  c.Ly = 4;
  c.species_names = {"b", "s"};
  c.add_grain(1, 2.0, 0.5, 0.6, 0.036);  // squeezed against the wall y = 0
  c.add_grain(1, 10.0, 2.0, 0.4, 0.016);
  c.add_grain(0, 15.0, 2.0, 0.3, 0.009);  // other species: would fit too, must stay as it is
  CHECK(max_relative_overlap(c) > 0.08);
  CHECK(swap_diameters(c, 1, 16) == 1);
  CHECK(c.radius[0] == 0.4);
  CHECK(c.mass[0] == 0.016);
  CHECK(c.radius[1] == 0.6);
  CHECK(c.mass[1] == 0.036);
  CHECK(c.radius[2] == 0.3);
  CHECK(max_relative_overlap(c) == 0.0);
  CHECK(swap_diameters(c, 2, 16) == 0);
}

// Analytic jammed state: N equal disks in one row of a periodic tray shorter than N·D, walls one
// diameter apart. Force balance needs all gaps equal: every overlap is δ = D − Lx/N, whatever the
// (jittered) start.
TEST_CASE("FIRE minimisation reaches the equal-overlap state of a compressed row", "[initial]") {
  const int N = 40;
  const double D = 1.0, Lx = 38.8;  // δ = 1 − 38.8/40 = 0.03 D
  Configuration c;
  c.Lx = Lx;
  c.Ly = D;
  c.species_names = {"b"};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jit(-0.2, 0.2);
  for (int k = 0; k < N; ++k) c.add_grain(0, (k + 0.5) * Lx / N + jit(rng), 0.5 * D, 0.5 * D, 1.0);
  const double reached = minimise_overlaps(c, 0.0);  // tol 0: run to force balance
  // Force balance to RMS 1e-11 per grain leaves the overlaps equal to ~1e-9 D.
  CHECK(std::abs(reached - (1 - Lx / N)) < 1e-6);
  std::vector<double> xs(c.x);
  std::sort(xs.begin(), xs.end());
  for (int k = 0; k < N; ++k) {
    const double gap = (k + 1 < N ? xs[k + 1] : xs[0] + Lx) - xs[k];
    CHECK(std::abs(gap - Lx / N) < 1e-6);
  }
}

// Above jamming: φ = 0.85 mixed with two monodisperse sizes (D = 1 and 0.7, no polydispersity, so
// no swap can help: measured 3.3 % at 320 × 16). The default bound refuses it with a message
// naming the key; with init_max_overlap = 0.05 the jammed packing is accepted, its overlaps are
// above 1 % (so the refusal was not the relaxation giving up early) and below 5 %, and the DEM
// starts from it without a blow-up.
TEST_CASE("mixed bidisperse state at φ = 0.85 is jammed: refused by default, accepted with init_max_overlap",
          "[initial]") {
  DemParams p = paper_species_params(40, 16);
  p.species[1].diameter = 0.7;
  p.species[0].area_fraction = 0.40;
  p.species[1].area_fraction = 0.45;
  p.init = InitialState::mixed;
  try {
    make_initial_configuration(p);
    FAIL("expected a refusal");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("init_max_overlap") != std::string::npos);
  }
  p.init_max_overlap = 0.05;
  const Configuration c = make_initial_configuration(p);
  const double worst = max_relative_overlap(c);
  CHECK(worst > 0.01);
  CHECK(worst <= 0.05);
  Simulation sim(p, c);
  CHECK_NOTHROW(sim.advance(2000));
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

TEST_CASE("the deepest overlapping pair is found, across the periodic seam too", "[initial]") {
  Configuration c;
  c.Lx = 20;
  c.Ly = 8;
  auto add = [&](double x, double y, double r) {
    c.species.push_back(0);
    c.x.push_back(x);
    c.y.push_back(y);
    c.vx.push_back(0);
    c.vy.push_back(0);
    c.radius.push_back(r);
  };
  add(5.0, 4.0, 0.5);
  add(5.9, 4.0, 0.5);    // δ = 0.1 with grain 0: 10 % of D
  add(19.85, 2.0, 0.5);  // with grain 3 across x = 0 (distance 0.55): δ = 0.45 over D_min = 1, the deepest
  add(0.4, 2.0, 0.5);
  add(10.0, 6.0, 0.25);  // δ = 0.55 − 0.4 = 0.15 over D_min = 0.5: 30 %, below the seam pair
  add(10.4, 6.0, 0.3);
  const WorstOverlap w = deepest_pair_overlap(c);
  CHECK(w.i == 2);
  CHECK(w.j == 3);
  CHECK(w.relative == Approx(0.45).epsilon(1e-12));
  c.x[3] = 1.0;  // the seam pair now 1.15 apart: the small pair is the deepest
  const WorstOverlap v = deepest_pair_overlap(c);
  CHECK(v.i == 4);
  CHECK(v.j == 5);
  CHECK(v.relative == Approx(0.3).epsilon(1e-12));
}
