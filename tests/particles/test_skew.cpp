// Time-skewed blocks (ExecutionOptions::skew, particles/skew_blocks.cpp): several steps per pass over
// slabs of cell columns must give the plain step loop's trajectory bit for bit, through list
// updates that fall inside a block (the block is undone and run again up to the update), list
// refilters made before a block (at other steps than the plain loop's: they change no result), block
// lengths cut short by the advance() calls, both integrators and noise kinds, polydisperse grains
// with masses ∝ D² (the generic force loop), and a checkpoint taken between blocks.
#include <algorithm>
#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>

#include "dem_test_util.hpp"
#include "particles/simulation.hpp"

using namespace granmix;
using namespace granmix::test;

namespace {
// p with the time-skewed blocks forced on or off (or left to their automatic choice) and the
// block shape "G,W,L".
DemParams with_blocks(DemParams p, SkewMode mode, const char* shape = nullptr) {
  p.execution.skew = mode;
  if (shape) p.execution.skew_shape = parse_skew_shape(shape);
  return p;
}

// A driven strip of the paper's system (φ = 0.78, oscillating tray, noise), 80 cm: 63 cell
// columns, i.e. 31 slabs of 2 columns. Shape "2,8,4": a trapezoid of 8 slabs, then two leaning
// tiles (the last one takes the rest) and the periodic seam; "2,12,4": two tiles; "2,16,4": one
// tile spanning the tray (it holds both the first and the last slab); "2,3,4": a first tile of 8
// slabs (2L), then tiles of 3.
DemParams strip() { return paper_driven_strip(80); }

// The state after `steps` steps in advance() calls of `chunk` steps, plain or skewed.
Configuration run(const DemParams& p, bool skewed, int steps, int chunk, Simulation::Timings* tm = nullptr,
                  const char* blocks = "2,8,4") {
  Simulation sim(with_blocks(p, skewed ? SkewMode::on : SkewMode::off, blocks));
  for (int done = 0; done < steps; done += chunk) sim.advance(std::min(chunk, steps - done));
  if (tm) *tm = sim.timings();
  return sim.configuration();
}
}  // namespace

TEST_CASE("time-skewed blocks give the plain loop's trajectory bit for bit", "[skew]") {
  DemParams p = strip();
  std::string variant = "paper system, uniform kicks";
  SECTION("paper system") {}
  SECTION("verlet, gaussian noise, polydisperse small grains with mass ∝ D², clipped dashpot") {
    p.integrator = Integrator::verlet;
    p.noise = NoiseDistribution::gaussian;
    with_paper_small_grains(p);
    p.mass_scales_with_area = true;
    p.contact.clip_attractive = true;
    variant = "verlet/gaussian/polydisperse";
  }
  SECTION("polydisperse small grains, species masses (Fig. 3: the AVX-512 law reads the radii)") {
    with_paper_small_grains(p);
    variant = "polydisperse, species masses";
  }
  INFO(variant);
  const int steps = 3000;
  const Configuration plain = run(p, false, steps, 3000);
  for (const char* blocks : {"2,8,4", "2,12,4", "2,16,4", "2,3,4"}) {
    INFO("block shape " << blocks);
    Simulation::Timings tm;
    const Configuration skewed = run(p, true, steps, 3000, &tm, blocks);
    // The blocks really ran, and list updates fell inside some (undone and run again): with
    // blocks of 4 steps no rate of the reach is known (it is measured over blocks of ≥ 8), and
    // 15–20 of the ≈ 22 list updates per 3000 steps here land inside one.
    CHECK(tm.skewed_blocks > 300);
    CHECK(tm.skewed_undone > 5);
    CHECK(tm.refilters + tm.rebuilds > 10);
    CHECK(same_state(plain, skewed));
  }
  // Calls of 7 steps: blocks of 4 and 3, every call ending with the plain loop's forces.
  CHECK(same_state(run(p, false, 2100, 7), run(p, true, 2100, 7)));
}

TEST_CASE("a checkpoint between time-skewed blocks resumes bit for bit", "[skew][checkpoint]") {
  const DemParams p = with_blocks(strip(), SkewMode::on, "2,8,4");
  Simulation a(p);
  a.advance(1501);
  CHECK(resumes_alike(a, p, 1000));
  CHECK(same_state(a.configuration(), run(p, false, 2501, 2501)));
}

TEST_CASE("the time-skewed blocks' settings refuse what they cannot use", "[skew]") {
  const DemParams p = strip();
  CHECK_THROWS_WITH(parse_skew_mode("yes"), Catch::Contains("auto, on or off"));
  for (const char* bad : {"2,8", "2,0,4", "0,8,4", "2,8,4x", "2,200,300", "2,8,1"}) {
    INFO(bad);
    CHECK_THROWS_WITH(parse_skew_shape(bad), Catch::Contains("G,W,L"));
  }
  DemParams bad_shape = p;
  bad_shape.execution.skew_shape = SkewShape{2, 8, 1};
  CHECK_THROWS_AS(Simulation(bad_shape), std::invalid_argument);
  // The command-line tools' environment variables: the error names the variable.
  ExecutionOptions from_env;
  const auto lookup = [](const char* name) -> const char* {
    return std::string(name) == "GRANMIX_SKEW" ? "yes" : nullptr;
  };
  CHECK_THROWS_WITH(apply_environment(from_env, lookup), Catch::Contains("GRANMIX_SKEW"));
  // A tray with fewer slabs than one trapezoid runs the plain loop (and says so in its timings).
  Simulation sim(with_blocks(p, SkewMode::on, "8,16,8"));
  sim.advance(100);
  CHECK(sim.timings().skewed_blocks == 0);
}

TEST_CASE("a runaway overlap inside a time-skewed block is reported as the plain loop reports it",
          "[skew][errors]") {
  // Two grains pushed deep into each other at 1e4 cm/s beside resting contacts (as in
  // test_determinism.cpp), on a 20 cm tray: 15 cell columns, slabs of one column, blocks of 4.
  DemParams p = paper_species_params(20, 4);
  std::vector<Grain> grains = {{0, 2, 2, 5e3, 0, 0.5}, {0, 3.05, 2, -5e3, 0, 0.5}};
  for (int k = 0; k < 8; ++k) {
    const double x = 6 + 1.5 * k;
    grains.push_back({0, x, k % 2 ? 1.0 : 3.0, 0, 0, 0.5});
    grains.push_back({0, x, k % 2 ? 1.999 : 2.001, 0, 0, 0.5});
  }
  const auto message = [&](SkewMode mode) {
    Simulation sim(with_blocks(p, mode, "1,2,4"), make_config(p, grains));
    sim.advance(1);  // the first step after the start is always a plain one
    std::string what;
    try {
      sim.advance(30);  // δ passes R within ≈ 5 steps
    } catch (const NumericalError& e) {
      what = e.what();
    }
    return std::make_pair(what, sim.timings().skewed_blocks);
  };
  const auto plain = message(SkewMode::off), skewed = message(SkewMode::on);
  CHECK_THAT(plain.first, Catch::Contains("runaway overlap"));
  CHECK(skewed.first == plain.first);  // the same step, time and grain
  CHECK(skewed.second > 0);            // a block ran into it (and was undone)
}

TEST_CASE("time-skewed blocks refilter the list before the block it would not last through", "[skew]") {
  // The reach of the displacements (their largest distance from the centre) grows steadily
  // between list updates, so skew_plan ends a block before the reach passes skin/2, or refilters
  // the list first. Here, blocks of up to 16 steps on slabs of one column: 2 of 22 list updates
  // fell inside a block (undone and run again); with a tenth of the interval between updates as
  // the block length (skew_plan's rule while no rate is known) 17 of 19 did.
  const DemParams p = strip();
  Simulation::Timings tm;
  const Configuration skewed = run(p, true, 3000, 3000, &tm, "1,8,16");
  const std::int64_t updates = tm.refilters + tm.rebuilds;
  INFO("blocks " << tm.skewed_blocks << ", undone " << tm.skewed_undone << ", list updates " << updates);
  REQUIRE(updates > 10);
  CHECK(tm.skewed_undone * 5 < updates);
  CHECK(same_state(run(p, false, 3000, 3000), skewed));
}

TEST_CASE("two threads on a tray for time-skewed blocks run them on one thread", "[skew][threads]") {
  // From 5·10⁵ grains (SkewMode::automatic), or at any size with SkewMode::on, a team of two
  // advances on one thread in blocks: faster there than two in the plain loop, and the same
  // trajectory, since it does not depend on the team.
  DemParams p = strip();
  const Configuration plain = run(p, false, 1500, 1500);
  p.threads = 2;
  {
    Simulation sim(with_blocks(p, SkewMode::on, "2,8,4"));
    sim.advance(1500);
    CHECK(sim.threads() == 2);
    CHECK(sim.timings().team == 1);
    CHECK(sim.timings().skewed_blocks > 100);
    CHECK(same_state(plain, sim.configuration()));
  }
  // auto on this small tray, and off: the team of two in the plain loop.
  for (SkewMode mode : {SkewMode::automatic, SkewMode::off}) {
    INFO(to_string(mode));
    Simulation sim(with_blocks(p, mode));
    sim.advance(300);
    CHECK(sim.timings().team == 2);
    CHECK(sim.timings().skewed_blocks == 0);
  }
}

TEST_CASE("the default block shape on a tray long enough for it gives the plain loop's trajectory",
          "[skew]") {
  // The other cases use small shapes on an 80 cm strip; the default one (8 columns per slab, 32
  // slabs per tile, 64 steps) needs a first tile of 128 slabs. A 2000 cm strip (≈ 3.2·10⁴ grains)
  // has 196 slabs: the first tile, two leaning ones (the last takes the rest) and the seam, with
  // the carry area between them, refilters before blocks and a predicted re-sort.
  const DemParams p = paper_driven_strip(2000);
  Simulation::Timings tm;
  const Configuration skewed = run(p, true, 2500, 2500, &tm, "8,32,64");
  INFO("blocks " << tm.skewed_blocks << ", undone " << tm.skewed_undone << ", refilters " << tm.refilters
                 << ", cell rebuilds " << tm.rebuilds);
  // (Measured: 41 blocks, 35 refilters and one re-sort after the first build in the 2500 steps.)
  CHECK(tm.skewed_blocks >= 20);
  CHECK(tm.refilters >= 10);
  CHECK(tm.rebuilds >= 2);
  CHECK(same_state(run(p, false, 2500, 2500), skewed));
}
