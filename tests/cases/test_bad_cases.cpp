// The bad-input catalogue (tests/bad_cases/*.toml): every case must be refused with exit code 2,
// a message that contains the case's "# expect:" text and names the file, and no change to an
// existing report folder (each is run with -o <finished run> --force, so a case that slipped
// through validation would visibly replace that run).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "program.hpp"

namespace fs = std::filesystem;
using granmix::test::Result;
using granmix::test::run;
using granmix::test::slurp;
using granmix::test::snapshot;

namespace {

std::string header_value(const std::string& text, const std::string& tag) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(tag, 0) == 0) return line.substr(tag.size());
  return "";
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size())
    s.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE("every bad case exits 2 with a clear message and leaves an existing run untouched") {
  const fs::path bad_dir = fs::path(GRANMIX_SOURCE_DIR) / "tests" / "bad_cases";
  const std::string exe = GRANMIX_BINARY;
  const fs::path work = fs::temp_directory_path() / ("granmix-bad-cases-" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);

  // A finished run to protect: a tiny model-only case.
  const fs::path good = work / "good.toml";
  std::ofstream(good) << "name = \"good\"\n[model]\nt_end = 0.2\nmarkers = 32\noutput_every = 0.1\n"
                         "[model.shear]\nprotocol = \"constant\"\ndv0 = 1.0\n";
  const fs::path existing = work / "existing-run";
  const Result made = run(exe + " run " + good.string() + " -o " + existing.string() + " --quiet");
  INFO(made.output);
  REQUIRE(made.code == 0);
  REQUIRE(fs::exists(existing / "summary.json"));
  const auto before = snapshot(existing);

  int count = 0;
  for (const auto& e : fs::directory_iterator(bad_dir)) {
    if (e.path().extension() != ".toml") continue;
    ++count;
    const std::string text = slurp(e.path());
    const std::string expect = header_value(text, "# expect: ");
    std::string args = header_value(text, "# args: ");
    std::string case_path = e.path().string();
    if (args.find("@MISSING_CASE@") != std::string::npos) {
      case_path = (bad_dir / "there_is_no_such_case.toml").string();
      replace_all(args, "@MISSING_CASE@", "");
    }
    replace_all(args, "@EXISTING_RUN@", existing.string());
    if (args.find("-o ") == std::string::npos) args += " -o " + existing.string() + " --force";
    const Result r = run(exe + " run " + case_path + " --quiet " + args);
    INFO("case " << e.path().filename().string() << "\n" << r.output);
    CHECK(r.code == 2);
    CHECK_FALSE(expect.empty());
    CHECK(r.output.find(expect) != std::string::npos);
    CHECK(r.output.find("granmix: error: ") != std::string::npos);
    // One message, naming the file it is about (the case, or the input file it refers to).
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    CHECK(snapshot(existing) == before);
    // What run refuses at load, check refuses too (cases with options of run's own aside).
    if (header_value(text, "# args: ").empty()) {
      const Result c = run(exe + " check " + case_path);
      CHECK(c.code == 2);
      CHECK(c.output.find(expect) != std::string::npos);
    }
  }
  CHECK(count >= 30);
  fs::remove_all(work);
}

TEST_CASE("granmix check accepts every shipped case") {
  const fs::path cases = fs::path(GRANMIX_SOURCE_DIR) / "cases";
  int n = 0;
  for (const auto& e : fs::directory_iterator(cases)) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    const Result r = run(std::string(GRANMIX_BINARY) + " check " + e.path().string());
    INFO(e.path().filename().string() << "\n" << r.output);
    CHECK(r.code == 0);
    CHECK(r.output.find("modules:") != std::string::npos);
  }
  CHECK(n >= 7);
}

TEST_CASE("command-line errors exit 2, --help exits 0") {
  CHECK(run(std::string(GRANMIX_BINARY) + " run").code == 2);         // missing case
  const Result unknown = run(std::string(GRANMIX_BINARY) + " frobnicate");
  CHECK(unknown.code == 2);
  CHECK(unknown.output.find("unknown command \"frobnicate\"; the commands are run, check") != std::string::npos);
  // A command's option before the command: named, with where it goes (not "a subcommand is required").
  const Result early = run(std::string(GRANMIX_BINARY) + " --quiet run x.toml");
  CHECK(early.code == 2);
  CHECK(early.output.find("--quiet is not an option of granmix itself") != std::string::npos);
  CHECK(early.output.find("granmix run --quiet") != std::string::npos);
  const Result valued = run(std::string(GRANMIX_BINARY) + " -o out gather a b");  // past the value to the command
  CHECK(valued.code == 2);
  CHECK(valued.output.find("granmix gather -o") != std::string::npos);
  const Result neither = run(std::string(GRANMIX_BINARY) + " --quiet check x.toml");  // check has no --quiet
  CHECK(neither.code == 2);
  CHECK(neither.output.find("nor of check") != std::string::npos);
  CHECK(run(std::string(GRANMIX_BINARY) + " --version").code == 0);
  CHECK(run(std::string(GRANMIX_BINARY) + " run x.toml --threads 0").code == 2);
  // --shard splits a sweep: on a case without one it is refused, naming the case.
  const Result shard = run(std::string(GRANMIX_BINARY) + " run " + GRANMIX_SOURCE_DIR +
                           "/cases/model_constant_shear.toml --shard 0/2 -o /nonexistent/never-written");
  CHECK(shard.code == 2);
  CHECK(shard.output.find("model_constant_shear.toml: --shard 0/2 splits a sweep") != std::string::npos);
  CHECK(run(std::string(GRANMIX_BINARY) + " --help").code == 0);
  // The distance-kernel switch of the environment: an unknown name is refused before any work.
  const Result bad =
      run("GRANMIX_PAIR_KERNEL=avx3 " + std::string(GRANMIX_BINARY) + " bench --steps 10 --threads 1");
  CHECK(bad.code == 2);
  CHECK(bad.output.find("GRANMIX_PAIR_KERNEL") != std::string::npos);
  CHECK(run("GRANMIX_PAIR_KERNEL=portable " + std::string(GRANMIX_BINARY) + " bench --steps 10 --threads 1")
            .code == 0);
}

// granmix bench --case/--state: the grains come from the state file (10 here, whatever the case's
// area fractions say), the parameters from the case; inconsistent input exits 2 naming the option.
TEST_CASE("bench --state times a saved configuration, bad --case/--state input exits 2") {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("granmix_bench_state_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  {
    std::ofstream c(d / "small.toml");
    c << "name = \"small\"\n[tray]\nLx = 20.0\nLy = 4.0\nA = 1.2\nnu = 12.0\n"
         "[species.b]\nmass = 1.0\ndiameter = 1.0\nmu = 0.28\narea_fraction = 0.3\n"
         "[species.s]\nmass = 0.03\ndiameter = 1.0\nmu = 0.34\narea_fraction = 0.3\n"
         "[dem]\nt_end = 0.01\n";
    std::ofstream s(d / "state.csv");
    s << "# Lx=20 Ly=4\nspecies,x,y,vx,vy,radius\n";
    for (int k = 0; k < 10; ++k) s << (k % 2 ? "s" : "b") << "," << 1.0 + 2 * k << ",2,0,0,0.5\n";
    std::ofstream w(d / "wrong.csv");
    w << "# Lx=20 Ly=4\nspecies,x,y,vx,vy,radius\nq,1,2,0,0,0.5\n";
    std::ofstream o(d / "outside.csv");  // y = 9 in a 4 cm tray: refused by the reader
    o << "# Lx=20 Ly=4\nspecies,x,y,vx,vy,radius\nb,1,9,0,0,0.5\n";
  }
  const std::string exe = std::string(GRANMIX_BINARY) + " bench --steps 50 --threads 1 --repeats 1";
  const std::string small = " --case " + (d / "small.toml").string();
  const Result ok = run(exe + small + " --state " + (d / "state.csv").string() + " --json");
  CHECK(ok.code == 0);
  CHECK(ok.output.find("\"particles\": 10") != std::string::npos);
  // The reference tray is 320 x 16 cm: a 20 x 4 state needs its case.
  const Result tray = run(exe + " --state " + (d / "state.csv").string());
  CHECK(tray.code == 2);
  CHECK(tray.output.find("--case") != std::string::npos);
  const Result species = run(exe + small + " --state " + (d / "wrong.csv").string());
  CHECK(species.code == 2);
  CHECK(species.output.find("species 'q'") != std::string::npos);
  const Result outside = run(exe + small + " --state " + (d / "outside.csv").string());
  CHECK(outside.code == 2);
  CHECK(outside.output.find("outside.csv:3: y = 9 cm is outside the tray") != std::string::npos);
  const Result missing = run(exe + small + " --state " + (d / "none.xyz").string());
  CHECK(missing.code == 2);
  CHECK(missing.output.find("none.xyz") != std::string::npos);
  CHECK(run(exe + small + " --state " + (d / "state.csv").string() + " --particles 500").code == 2);
  CHECK(run(exe + " --case " + (d / "nocase.toml").string()).code == 2);
  fs::remove_all(d);
}

TEST_CASE("a compare window with too few frames is refused before the DEM starts") {
  // The Fig. 1a scene with frames every 20 s: compare.window [0, 20] s holds 2 frames (t = 0, 20).
  // Refused at load time, so nothing is written and it takes far less than the 7 min of DEM
  // it would otherwise run first (10 s allows a loaded machine; the DEM alone takes minutes).
  const std::string exe = GRANMIX_BINARY;
  granmix::test::ScratchDir scratch("compare-window");
  const fs::path out = scratch.path / "run";
  const auto t0 = std::chrono::steady_clock::now();
  const Result r =
      run(exe + " run " + GRANMIX_SOURCE_DIR + "/cases/fig1a_segregated.toml --quiet -o " + out.string() +
          " --set 'dem.dt=\"auto\"' --set dem.t_end=640 --set dem.dump_every=20.0"
          " --set dem.dump_early_every=0 --set 'analysis.window=\"auto\"'"
          " --set 'compare.window=[0.0, 20.0]'");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(r.output.find("compare.window") != std::string::npos);
  CHECK(r.output.find("dem.dump_every") != std::string::npos);
  CHECK(r.output.find("fig1a_segregated.toml") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  CHECK(seconds < 10.0);
}
