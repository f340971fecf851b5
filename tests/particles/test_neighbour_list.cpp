// The Verlet list must hold every touching pair between rebuilds. The skin check accepts the list
// while the grains' displacements since the build stay within skin/2 of a common centre
// (Simulation::Impl::update_due), and the cells are rebuilt when the displacements since the last
// cell rebuild span a box of diagonal > outer skin − skin. Checked
// here against all N² pairs at every step: the list's elastic energy ½ kn Σ δ² must equal the one
// of every overlapping pair. A missed contact makes the list's energy smaller.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <random>
#include <set>
#include <string>
#include <utility>

#include "dem_test_util.hpp"
#include "particles/initial_state.hpp"
#include "particles/neighbour_list.hpp"
#include "particles/simulation.hpp"

using namespace granmix;
using namespace granmix::test;

namespace {

struct BruteForce {
  double energy = 0;
  int contacts = 0;
};

BruteForce all_pairs(const Configuration& c, double kn) {
  BruteForce out;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      double dx = c.x[i] - c.x[j];
      dx -= c.Lx * std::round(dx / c.Lx);
      const double dy = c.y[i] - c.y[j];
      const double delta = c.radius[i] + c.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (delta > 0) {
        out.energy += 0.5 * kn * delta * delta;
        ++out.contacts;
      }
    }
  return out;
}

// A dense gas (φ = 0.6, kn = 2e5, e = 1, no drag or noise) with thermal velocities of 20 cm/s and
// a drift vx(y): drift(y) = U for a translation, ±U for the lower and upper half for a shear.
struct Run {
  std::int64_t rebuilds = 0;   // cell rebuilds
  std::int64_t refilters = 0;  // list updates from the outer list
  std::int64_t updates() const { return rebuilds + refilters; }
  int steps_with_contacts = 0;
  double worst = 0;           // largest relative energy shortfall of the list against all pairs
  int contact_miscounts = 0;  // steps where Simulation::contacts() differs from all pairs' count
};

template <class Drift>
Run run(Drift drift, int threads, bool polydisperse = false) {
  DemParams p = paper_species_params(16, 8);
  if (polydisperse) with_paper_small_grains(p);  // D_s = 0.7 ± 17 %: pairs of many contact distances
  p.species[0].mu = p.species[1].mu = 0;
  p.species[0].area_fraction = p.species[1].area_fraction = 0.3;
  p.contact.restitution = {1.0};
  p.init = InitialState::mixed;
  p.threads = threads;
  Configuration c = make_initial_configuration(p);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 20.0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.vx[i] = drift(c.y[i]) + g(rng);
    c.vy[i] = g(rng);
  }
  Simulation sim(p, c);
  Run r;
  for (int k = 0; k < 3000; ++k) {
    sim.advance(1);
    const BruteForce want = all_pairs(sim.configuration(), p.contact.kn);
    if (static_cast<int>(sim.contacts()) != want.contacts) ++r.contact_miscounts;
    if (want.contacts == 0) continue;
    ++r.steps_with_contacts;
    r.worst = std::max(r.worst, (want.energy - sim.elastic_energy()) / want.energy);
  }
  r.rebuilds = sim.timings().rebuilds;
  r.refilters = sim.timings().refilters;
  return r;
}

}  // namespace

TEST_CASE("the pair list keeps every contact while all grains drift together, and the drift costs no rebuild",
          "[neighbours]") {
  // A uniform vx = U is a Galilean symmetry of this tray (periodic in x, walls only in y): the
  // relative motion, and so the rebuilds a correct skin check needs, are those of U = 0. U carries
  // every grain 5.4 cm in the 3000 steps (dt = 6 μs), 540 half-skins (skin 0.02 cm); a check of
  // each grain's own displacement rebuilt 660 times here, against 245 at U = 0.
  const double U = 300;  // cm/s
  const Run still = run([](double) { return 0.0; }, 1);
  for (int threads : {1, 2}) {
    const Run r = run([&](double) { return U; }, threads);
    INFO("threads " << threads << ", list updates " << r.updates() << " (U = 0: " << still.updates()
                    << "), cell rebuilds " << r.rebuilds << " (U = 0: " << still.rebuilds
                    << "), steps with contacts " << r.steps_with_contacts);
    CHECK(r.steps_with_contacts > 2500);  // a dense gas: contacts at nearly every step
    CHECK(r.worst < 1e-12);           // rounding only: the same per-pair overlaps, summed in another order
    CHECK(r.contact_miscounts == 0);  // the same δ > 0 test per pair, so the same count exactly
    // The same up to rounding (positions differ by U t, so an update may come a step earlier):
    // the list's skin check and the outer list's box both follow the relative motion only.
    CHECK(std::abs(static_cast<double>(r.updates() - still.updates())) <=
          0.05 * static_cast<double>(still.updates()) + 2);
    CHECK(std::abs(static_cast<double>(r.rebuilds - still.rebuilds)) <=
          0.05 * static_cast<double>(still.rebuilds) + 2);
  }
  CHECK(still.worst < 1e-12);
}

TEST_CASE("the pair list keeps every contact across a shear band", "[neighbours]") {
  // Lower half at +U, upper half at −U: the grains at the middle meet new neighbours at 2U, and no
  // common centre helps, so the list is rebuilt often and must still miss nothing.
  const double U = 150;
  const Run r = run([&](double y) { return y < 4 ? U : -U; }, 1);
  INFO("list updates " << r.updates() << ", cell rebuilds " << r.rebuilds);
  CHECK(r.steps_with_contacts > 2500);
  CHECK(r.worst < 1e-12);
  // The box spans the relative drift 2U t (0.0018 cm a step) and more: at least one list update
  // per skin of it (0.02 cm), 270 in the 3000 steps, most of them refilters; and one cell rebuild
  // per outer skin − skin of it (0.25 cm), 21.
  CHECK(r.updates() >= 270);
  CHECK(r.refilters > r.rebuilds);
  CHECK(r.rebuilds >= 21);
  SECTION("polydisperse small grains, 2 threads") {
    // Each pair's own cut (R_i + R_j + skin)², stored in the outer list, decides the refilter.
    const Run q = run([&](double y) { return y < 4 ? U : -U; }, 2, true);
    INFO("list updates " << q.updates() << ", cell rebuilds " << q.rebuilds);
    CHECK(q.steps_with_contacts > 2500);
    CHECK(q.worst < 1e-12);
    CHECK(q.refilters > q.rebuilds);
  }
}

TEST_CASE("the list holds exactly the pairs closer than R_i + R_j + skin", "[neighbours]") {
  // A dense polydisperse mixture (φ = 0.8, D_s = 0.7 ± 17 %) on a short tray, positions put in
  // slot order as the simulation keeps them. Every pair is checked against all N² pairs (periodic
  // in x): none missing, none extra, none twice, and each with the image shift that makes it near.
  DemParams p = paper_species_params(24, 8);
  p.species[1].diameter = 0.7;
  p.species[1].polydispersity = 0.17;
  p.species[0].area_fraction = p.species[1].area_fraction = 0.4;
  p.init = InitialState::mixed;
  const Configuration c = make_initial_configuration(p);
  const std::size_t n = c.size();
  const double skin = 0.06;
  double dmax = 0;
  for (double rk : c.radius) dmax = std::max(dmax, 2 * rk);
  NeighbourList nl;
  nl.configure(c.Lx, c.Ly, dmax, skin);
  std::vector<std::int32_t> order;
  nl.cell_order(c.x.data(), c.y.data(), n, order);
  std::vector<double> x(n), y(n), r(n);
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = c.x[static_cast<std::size_t>(order[k])];
    y[k] = c.y[static_cast<std::size_t>(order[k])];
    r[k] = c.radius[static_cast<std::size_t>(order[k])];
  }
  nl.build(x.data(), y.data(), r.data(), n);
  const PairList& list = nl.pairs;
  std::set<std::pair<std::int32_t, std::int32_t>> listed;
  for (std::size_t q = 0; q < list.n; ++q) {
    const std::int32_t i = list.i[q], j = list.j[q];
    CHECK(listed.insert({std::min(i, j), std::max(i, j)}).second);  // no pair twice
    const double rs = r[static_cast<std::size_t>(i)] + r[static_cast<std::size_t>(j)];
    CHECK(list.contact2[q] == rs * rs);
    // The stored image shift gives the minimum-image separation.
    const double dx = x[static_cast<std::size_t>(i)] - x[static_cast<std::size_t>(j)] + list.shift[q];
    CHECK(std::abs(dx) < 0.5 * c.Lx);
  }
  std::size_t within = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      double dx = x[i] - x[j];
      dx -= c.Lx * std::round(dx / c.Lx);
      const double dy = y[i] - y[j], cut = r[i] + r[j] + skin;
      if (dx * dx + dy * dy < cut * cut) {
        ++within;
        CHECK(listed.count({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)}) == 1);
      }
    }
  CHECK(within == list.n);
  CHECK(list.n > 3 * n / 2);  // dense: about two listed neighbours per grain (575 for 289 grains)

  SECTION("built in parts over the columns, with the cells assigned by range, the list is the same") {
    // The step loop's path: each thread assigns the cells of its grains, one thread sorts, each
    // builds the pairs of its run of columns from grains already in slot order (slot k = grain k).
    for (int parts : {1, 2, 3}) {
      NeighbourList split;
      split.configure(c.Lx, c.Ly, dmax, skin);
      split.prepare_cells(n);
      split.assign_cells(x.data(), y.data(), n / 3, n);  // in two pieces, the later one first
      split.assign_cells(x.data(), y.data(), 0, n / 3);
      std::vector<std::int32_t> again;
      split.cell_order_assigned(n, again);
      for (std::size_t k = 0; k < n; ++k)
        REQUIRE(again[k] == static_cast<std::int32_t>(k));  // already sorted
      split.prepare_sorted(parts);
      const int nx = split.columns();
      for (int q = 0; q < parts; ++q)
        split.build_part(q, nx * q / parts, nx * (q + 1) / parts, x.data(), y.data(), r.data());
      INFO("parts " << parts);
      REQUIRE(split.size() == list.n);
      std::size_t k = 0;
      for (int q = 0; q < parts; ++q) {
        const PairList& part = split.part(q);
        for (std::size_t u = 0; u < part.n; ++u, ++k) {
          CHECK(part.i[u] == list.i[k]);
          CHECK(part.j[u] == list.j[k]);
          CHECK(part.shift[u] == list.shift[k]);
          CHECK(part.contact2[u] == list.contact2[k]);
        }
      }
    }
  }
}

TEST_CASE("refilters at other steps change no result: the cell rebuilds alone set the order of the sums",
          "[neighbours][determinism]") {
  // The touching pairs are those of the outer list, in its order, whatever refiltered list holds
  // them, so a list refiltered after every step, or every 7th, must give the default run's
  // trajectory bit for bit, on 1 and 2 threads; the cell rebuilds (re-sorts, which change the
  // order) come at the steps the displacements since the last one set. The driven strip of the
  // paper's mixture, 12000 steps: 8 cell rebuilds after the first build, 120 refilters by default.
  const DemParams base = paper_driven_strip(40);
  const auto run_with = [&](int every, int threads, Simulation::Timings& tm) {
    DemParams p = base;
    p.execution.extra_refilters = every;
    p.threads = threads;
    Simulation sim(p);
    sim.advance(12000);
    tm = sim.timings();
    return sim.configuration();
  };
  Simulation::Timings plain;
  const Configuration want = run_with(0, 1, plain);
  INFO("default: " << plain.refilters << " refilters, " << plain.rebuilds << " cell rebuilds");
  REQUIRE(plain.rebuilds >= 3);  // the first build and at least two re-sorts during the run
  for (int every : {1, 7})
    for (int threads : {1, 2}) {
      Simulation::Timings tm;
      const Configuration got = run_with(every, threads, tm);
      INFO("every " << every << " steps, " << threads << " threads: " << tm.refilters << " refilters");
      CHECK(tm.refilters > plain.refilters + 1500);  // (12000 / 7 = 1714 extra at least)
      CHECK(tm.rebuilds == plain.rebuilds);
      CHECK(same_state(got, want));
    }
  DemParams bad = base;
  bad.execution.extra_refilters = -1;
  CHECK_THROWS_WITH(Simulation(bad), Catch::Contains("extra refilters"));
  CHECK_THROWS_WITH(parse_extra_refilters("0"), Catch::Contains("≥ 1"));
}
