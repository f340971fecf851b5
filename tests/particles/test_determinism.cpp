// Reproducibility: the same seed gives identical frames.xyz for 1 and 2 threads; a checkpoint
// reproduces the uninterrupted trajectory bit for bit (in memory and through run_dem --resume);
// corrupt or foreign checkpoints are refused. Also: no grain ever leaves the tray.
#include <omp.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "dem_test_util.hpp"
#include "particles/dem_run.hpp"
#include "particles/frames_io.hpp"
#include "particles/initial_state.hpp"
#include "particles/simulation.hpp"

using namespace granmix;
using namespace granmix::test;
namespace fs = std::filesystem;

namespace {
// A dense driven strip of the paper's system (φ = 0.78, oscillating tray, noise).
DemParams dense_params() {
  DemParams p = paper_driven_strip(30);
  p.t_end = 0.03;  // 5000 steps
  p.dump_every = 0.006;
  p.series_every = 0.0006;
  return p;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("granmix_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

// 3 threads too: more threads than this machine's cores (the spin barrier must yield) and an
// uneven three-way split of the rebuild's cell columns and arrays.
TEST_CASE("same seed, 1, 2 and 3 threads: identical frames.xyz, grains stay in the tray", "[determinism]") {
  DemParams p = dense_params();
  std::string frames[3];
  for (int t = 1; t <= 3; ++t) {
    p.threads = t;
    const fs::path dir = fresh_dir("threads" + std::to_string(t));
    DemRunOptions opt;
    opt.out_dir = dir.string();
    const DemRunResult r = run_dem(p, opt);
    CHECK_FALSE(r.interrupted);
    CHECK(r.steps == 5000);
    frames[t - 1] = slurp((dir / "frames.xyz").string());
    CHECK(fs::exists(dir / "series.csv"));
    CHECK_FALSE(fs::exists(dir / "frames.xyz.part"));
    const auto all = read_xyz_frames((dir / "frames.xyz").string());
    REQUIRE(all.size() == 6);
    for (const auto& c : all)
      for (std::size_t i = 0; i < c.size(); ++i) {
        REQUIRE((c.x[i] >= 0 && c.x[i] < c.Lx));
        REQUIRE((c.y[i] >= c.radius[i] && c.y[i] <= c.Ly - c.radius[i]));
      }
    fs::remove_all(dir);
  }
  CHECK(frames[0].size() > 1000);
  CHECK(frames[0] == frames[1]);
  CHECK(frames[0] == frames[2]);
}

// An advance call nested in an active parallel region gets a team of one thread (nesting off),
// so the same Simulation alternates between 2-thread and 1-thread steps: its pair list (built in
// two parts by two threads) must be joined, its contact buffers read by one thread. The
// trajectory must stay that of a 1-thread run.
TEST_CASE("a team size that changes between advance calls keeps the trajectory", "[determinism]") {
  DemParams p = dense_params();
  p.threads = 1;
  Simulation one(p);
  one.advance(3000);
  p.threads = 2;
  Simulation mixed(p);
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  for (int round = 0; round < 3; ++round) {
    mixed.advance(500);  // 2 threads
#pragma omp parallel num_threads(2)
    {
#pragma omp master
      mixed.advance(500);  // nested: 1 thread
    }
  }
  omp_set_max_active_levels(levels);
  CHECK(mixed.step() == 3000);
  CHECK(same_state(one.configuration(), mixed.configuration()));
}

// limit_threads lends cores (the runner's model beside the DEM): run_dem asks threads_now before
// each stretch of steps. A 3-thread run that alternates between 1, 2 and all 3 threads must write
// the same frames and series as a 1-thread run, and count the time it ran with fewer threads.
TEST_CASE("run_dem with a varying thread limit writes the files of a 1-thread run", "[determinism]") {
  DemParams p = dense_params();
  p.threads = 1;
  const fs::path one = fresh_dir("limit1");
  DemRunOptions o1;
  o1.out_dir = one.string();
  CHECK(run_dem(p, o1).lent_s == 0);
  p.threads = 3;
  const fs::path varied = fresh_dir("limit3");
  DemRunOptions o3;
  o3.out_dir = varied.string();
  int asked = 0;
  o3.threads_now = [&asked] { return (asked++) % 3; };  // 0 (all), 1, 2, 0, …
  const DemRunResult r = run_dem(p, o3);
  CHECK(asked > 6);  // 5000 steps in stretches that end at each of the 50 series rows at least
  CHECK(r.lent_s > 0);
  CHECK(r.lent_s < r.wall_s);
  for (const char* f : {"/frames.xyz", "/series.csv"}) {
    INFO(f);
    const std::string a = slurp(one.string() + f);
    CHECK(a.size() > 1000);
    CHECK((a == slurp(varied.string() + f)));
  }
  Simulation s(p);
  CHECK_THROWS_AS(s.limit_threads(-1), std::invalid_argument);
  fs::remove_all(one);
  fs::remove_all(varied);
}

// The rebuild fills radii, masses and the OU coefficients from per-species constants when every
// grain has its species' ones, and permutes them grain by grain otherwise: polydisperse grains
// with m ∝ D² take the second path, which must be as thread-independent as the first. The
// rebuilds must happen (a run without any would not test them): the outer skin equal to the skin
// makes every list update a cell rebuild.
TEST_CASE("polydisperse grains with m ∝ D²: the same trajectory for 1, 2 and 3 threads", "[determinism]") {
  DemParams p = dense_params();
  p.species[1].polydispersity = 0.15;
  p.mass_scales_with_area = true;
  p.outer_skin = resolved_skin(p);
  p.threads = 1;
  const Configuration start = make_initial_configuration(p);
  Simulation one(p, start);
  one.advance(3000);
  REQUIRE(one.timings().rebuilds >= 5);
  const Configuration want = one.configuration();
  // Every grain keeps its own radius and mass through the rebuilds' reordering.
  CHECK(want.radius == start.radius);
  CHECK(want.mass == start.mass);
  REQUIRE(std::set<double>(want.radius.begin(), want.radius.end()).size() > 100);
  for (int threads : {2, 3}) {
    p.threads = threads;
    Simulation more(p);
    more.advance(3000);
    INFO("threads " << threads);
    CHECK(same_state(want, more.configuration()));
  }
}

// The same grains with the default outer skin: the list updates are filters of the outer list
// (each pair's own cut), and 1 and 2 threads still give one trajectory.
TEST_CASE("polydisperse grains with m ∝ D² and the outer list: the same trajectory for 1 and 2 threads",
          "[determinism]") {
  DemParams p = dense_params();
  p.species[1].polydispersity = 0.15;
  p.mass_scales_with_area = true;
  p.threads = 1;
  Simulation a(p);
  a.advance(3000);
  REQUIRE(a.timings().refilters > 0);
  p.threads = 2;
  Simulation b(p);
  b.advance(3000);
  CHECK(same_state(a.configuration(), b.configuration()));
}

// The load balance moves grains to the faster thread; any split must keep the trajectory. Fixed
// speeds make the split reproducible: 1 : 3 asks for shares 1/4 : 3/4 (the clamp's edge). Each
// rebuild moves the share halfway to that and rounds to a cell boundary, so it settles within
// about a column (≈ 16 of the strip's ≈ 480 grains, 3.4 %) of it; the margin allows 1.5 columns.
// 4 : 1 : 4 asks for ≈ 0.16 for the middle thread (equal would be 1/3). The split changes at cell
// rebuilds: the outer skin equal to the skin makes every list update one, as many as the shares
// need to settle in 3000 steps.
TEST_CASE("the load balance follows the thread speeds and no split changes the trajectory", "[determinism]") {
  DemParams p = dense_params();
  p.outer_skin = resolved_skin(p);
  p.threads = 1;
  Simulation one(p);
  one.advance(3000);
  const Configuration want = one.configuration();
  SECTION("2 threads, speeds 1 : 3") {
    p.threads = 2;
    Simulation two(p);
    two.set_thread_speeds({1.0, 3.0});
    two.advance(3000);
    const auto share = two.timings().grain_share;
    REQUIRE(share.size() == 2);
    CHECK(share[0] == Approx(0.25).margin(0.05));
    CHECK(share[0] + share[1] == Approx(1.0));
    CHECK(same_state(want, two.configuration()));
  }
  SECTION("3 threads, speeds 4 : 1 : 4") {
    p.threads = 3;
    Simulation three(p);
    three.set_thread_speeds({4.0, 1.0, 4.0});
    three.advance(3000);
    const auto share = three.timings().grain_share;
    REQUIRE(share.size() == 3);
    CHECK(share[1] < 0.16 + 0.05);
    CHECK(share[0] > 0.42 - 0.05);
    CHECK(same_state(want, three.configuration()));
  }
  SECTION("measured speeds stay within the clamp") {
    p.threads = 2;
    Simulation two(p);
    two.advance(3000);
    const auto share = two.timings().grain_share;
    REQUIRE(share.size() == 2);
    CHECK(share[0] >= 0.25 - 0.05);
    CHECK(share[0] <= 0.75 + 0.05);
    CHECK(same_state(want, two.configuration()));
  }
  CHECK_THROWS_AS(one.set_thread_speeds({1.0, 0.0}), std::invalid_argument);
}

TEST_CASE("checkpoint save/load continues the trajectory bit for bit", "[checkpoint]") {
  DemParams p = dense_params();
  p.threads = 2;
  Simulation a(p);
  a.advance(1501);  // not a multiple of 4: the resumed run must keep the kick-every-4th-step phase
  std::stringstream ck;
  a.save_checkpoint(ck, 77);
  a.advance(1500);
  Simulation b(p);
  const std::string bytes = ck.str();
  {
    std::istringstream in(bytes);
    b.load_checkpoint(in, 77);
  }
  CHECK(b.step() == 1501);
  b.advance(1500);
  CHECK(same_state(a.configuration(), b.configuration()));

  SECTION("resumed with another thread count") {
    // The restored contact kicks belong to no thread's range: with 1 or 3 threads every thread
    // must still read all of them (a scatter that skipped them would diverge at once).
    for (int threads : {1, 3}) {
      DemParams q = p;
      q.threads = threads;
      Simulation c(q);
      std::istringstream in(bytes);
      c.load_checkpoint(in, 77);
      c.advance(1500);
      INFO("threads " << threads);
      CHECK(same_state(a.configuration(), c.configuration()));
    }
  }

  SECTION("between cell rebuilds, after grains crossed cells") {
    // A common drift of 300 cm/s (0.0018 cm a step) triggers no list update (the checks follow
    // the relative motion), so the grains cross cells between cell rebuilds: a resumed run must
    // build the outer list from the positions of its last cell rebuild, not the present ones
    // (whose cell order differs: another pair order, other sums).
    Configuration c = make_initial_configuration(p);
    for (double& v : c.vx) v += 300;
    Simulation d(p, c);
    d.advance(1501);
    REQUIRE(d.timings().refilters > d.timings().rebuilds);
    CHECK(resumes_alike(d, p, 1500));
  }

  SECTION("corrupt, foreign and truncated checkpoints are refused") {
    Simulation c(p);
    std::string bad = bytes;
    bad[bad.size() / 2] ^= 0x10;
    std::istringstream in1(bad);
    CHECK_THROWS_AS(c.load_checkpoint(in1, 77), CheckpointError);
    std::istringstream in2(bytes);
    CHECK_THROWS_AS(c.load_checkpoint(in2, 78), CheckpointError);
    std::istringstream in3(bytes.substr(0, bytes.size() - 9));
    CHECK_THROWS_AS(c.load_checkpoint(in3, 77), CheckpointError);
    std::string magic = bytes;
    magic[0] = 'X';
    std::istringstream in4(magic);
    CHECK_THROWS_AS(c.load_checkpoint(in4, 77), CheckpointError);
  }
}

TEST_CASE("run_dem: interrupted then resumed gives byte-identical outputs", "[checkpoint]") {
  DemParams p = dense_params();
  // A resume is constructed from a placeholder grain of the first species: make that species the
  // small polydisperse one (D = 0.7 cm ± 17 %) beside 1 cm grains, so the cells must be sized from
  // the loaded grains (sized from the placeholder, b–s pairs are missed and the runs differ).
  p.species[0].diameter = 0.7;
  p.species[0].polydispersity = 0.17;
  p.snapshots = {0.012306};  // step 2051 (odd)
  p.checkpoint_every = 0.003;
  const fs::path d1 = fresh_dir("full"), d2 = fresh_dir("resumed");
  DemRunOptions o1;
  o1.out_dir = d1.string();
  o1.case_hash = 5;
  run_dem(p, o1);

  DemRunOptions o2 = o1;
  o2.out_dir = d2.string();
  int snapshots = 0;
  o2.on_snapshot = [&](const Configuration&) {
    ++snapshots;
    request_stop();
  };
  const DemRunResult r1 = run_dem(p, o2);
  CHECK(r1.interrupted);
  CHECK(snapshots == 1);
  CHECK(fs::exists(d2 / "checkpoint.bin"));
  CHECK(fs::exists(d2 / "frames.xyz.part"));
  CHECK_FALSE(fs::exists(d2 / "frames.xyz"));
  o2.resume = true;
  o2.on_snapshot = nullptr;
  const DemRunResult r2 = run_dem(p, o2);
  CHECK_FALSE(r2.interrupted);
  CHECK(r1.steps + r2.steps == 5000);
  CHECK(slurp((d1 / "frames.xyz").string()) == slurp((d2 / "frames.xyz").string()));
  CHECK(slurp((d1 / "series.csv").string()) == slurp((d2 / "series.csv").string()));

  o2.case_hash = 6;  // a different case must not resume from this checkpoint
  CHECK_THROWS_AS(run_dem(p, o2), CheckpointError);
  fs::remove_all(d1);
  fs::remove_all(d2);
}

TEST_CASE("dt above t_c,min/10 is refused, NaN state gives NumericalError", "[errors]") {
  DemParams p = paper_species_params(20, 4);
  p.dt = 1e-4;  // s-s contact time ≈ 0.86 ms
  CHECK_THROWS_AS(Simulation(p, make_config(p, {{0, 5, 1, 0, 0, 0.5}})), std::invalid_argument);
  p.dt = 6e-6;
  auto run_nan = [&] {
    Simulation sim(p, make_config(p, {{0, 5, 1, std::nan(""), 0, 0.5}}));
    sim.advance(100);
  };
  CHECK_THROWS_AS(run_nan(), NumericalError);
  // Two grains pushed deep into each other at 1e4 cm/s: runaway overlap.
  auto run_overlap = [&] {
    Simulation sim(p, make_config(p, {{0, 5, 2, 5e3, 0, 0.5}, {0, 6.05, 2, -5e3, 0, 0.5}}));
    sim.advance(1000);
  };
  CHECK_THROWS_WITH(run_overlap(), Catch::Contains("runaway overlap") && Catch::Contains("dt"));
  // The same beside eight resting contacts further along x: the colliding pair is the first of
  // nine touching pairs, so the vectorised force loop (eight pairs per round) sees it.
  auto run_overlap_among_contacts = [&] {
    std::vector<Grain> grains = {{0, 2, 2, 5e3, 0, 0.5}, {0, 3.05, 2, -5e3, 0, 0.5}};
    for (int k = 0; k < 8; ++k) {
      const double x = 6 + 1.5 * k;
      grains.push_back({0, x, k % 2 ? 1.0 : 3.0, 0, 0, 0.5});
      grains.push_back({0, x, k % 2 ? 1.999 : 2.001, 0, 0, 0.5});  // overlap 0.001 cm
    }
    Simulation sim(p, make_config(p, grains));
    sim.advance(30);  // δ passes R within ≈ 5 steps; the resting pairs stay in contact ≈ 500
  };
  CHECK_THROWS_WITH(run_overlap_among_contacts(),
                    Catch::Contains("runaway overlap") && Catch::Contains("dt"));
}

// Dense early frames: every 200 steps up to step 2000, then every 1000 steps (the multiples of
// 1000 below 2000 coincide with early ones and are written once). Interrupted inside the early
// phase and resumed, the frames are byte-identical to an uninterrupted run.
TEST_CASE("run_dem: dump_early_every writes dense early frames, also across a resume", "[checkpoint]") {
  DemParams p = dense_params();  // dt 6 μs: 5000 steps to t_end
  p.dump_every = 0.006;          // 1000 steps
  p.dump_early_every = 0.0012;   // 200 steps ...
  p.dump_early_until = 0.012;    // ... up to step 2000
  p.checkpoint_every = 0.003;
  const fs::path d1 = fresh_dir("early_full"), d2 = fresh_dir("early_resumed");
  DemRunOptions o1;
  o1.out_dir = d1.string();
  o1.case_hash = 9;
  run_dem(p, o1);
  const auto frames = read_xyz_frames((d1 / "frames.xyz").string());
  std::vector<long> steps;
  for (const auto& f : frames) steps.push_back(std::lround(f.time / 6e-6));
  const std::vector<long> want = {0,    200,  400,  600,  800,  1000, 1200,
                                  1400, 1600, 1800, 2000, 3000, 4000, 5000};
  CHECK(steps == want);

  p.snapshots = {0.0066};  // step 1100, between two early frames
  DemRunOptions o2 = o1;
  o2.out_dir = d2.string();
  o2.on_snapshot = [&](const Configuration&) { request_stop(); };
  CHECK(run_dem(p, o2).interrupted);
  o2.resume = true;
  o2.on_snapshot = nullptr;
  CHECK_FALSE(run_dem(p, o2).interrupted);
  CHECK(slurp((d1 / "frames.xyz").string()) == slurp((d2 / "frames.xyz").string()));
  fs::remove_all(d1);
  fs::remove_all(d2);
}
