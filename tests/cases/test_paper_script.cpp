// scripts/paper: every scene's command is valid for the program, and a rerun keeps finished
// scenes and resumes interrupted ones (a stand-in program records how it was called).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "program.hpp"

namespace fs = std::filesystem;
using granmix::test::run;
using granmix::test::ScratchDir;
using granmix::test::slurp;

namespace {
const std::string kScript = std::string(GRANMIX_SOURCE_DIR) + "/scripts/paper";

// A stand-in program in folder `dir`: logs its arguments to dir/calls.txt and finishes its run
// (summary.json) unless `fail_fig2` and the case is fig2's.
fs::path stand_in(const fs::path& dir, bool fail_fig2) {
  const fs::path fake = dir / "fake-granmix";
  {
    std::ofstream f(fake);
    f << "#!/usr/bin/env bash\n"
         "echo \"$*\" >> " << (dir / "calls.txt").string() << "\n"
         "out=''; prev=''; for a in \"$@\"; do [[ $prev == -o ]] && out=$a; prev=$a; done\n"
         "mkdir -p \"$out\"\n"
      << (fail_fig2 ? "[[ $2 == *fig2_inclined.toml ]] && exit 1\n" : "")
      << "echo '{}' > \"$out/summary.json\"\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  return fake;
}
}  // namespace

TEST_CASE("scripts/paper: every scene passes granmix check", "[scripts]") {
  for (const std::string step : {"", " --steps-per-collision 20"}) {
    const auto r = run(kScript + " --check" + step + " --granmix " + GRANMIX_BINARY);
    INFO(step << ": " << r.output);
    CHECK(r.code == 0);
  }
  const auto bad = run(kScript + " --only fig9 --dry-run");
  CHECK(bad.code == 2);
  CHECK(bad.output.find("no scene 'fig9'") != std::string::npos);
}

TEST_CASE("scripts/paper: a rerun keeps finished scenes and resumes the interrupted one", "[scripts]") {
  ScratchDir d("paper");
  const fs::path fake = stand_in(d.path, true);
  const std::string cmd =
      kScript + " " + (d.path / "out").string() + " --only fig1b,fig2 --granmix " + fake.string();
  const auto first = run(cmd);
  INFO(first.output);
  CHECK(first.code == 1);  // fig2 failed
  const auto second = run(cmd);
  INFO(second.output);
  CHECK(second.output.find("fig1b finished before, kept") != std::string::npos);
  const std::string calls = slurp(d.path / "calls.txt");
  // fig1b ran once; fig2 twice, the second time with --resume; every call at dt = "auto".
  CHECK(calls.find("fig1b_mixed.toml") == calls.rfind("fig1b_mixed.toml"));
  const auto second_fig2 = calls.rfind("fig2_inclined.toml");
  CHECK(calls.find("fig2_inclined.toml") != second_fig2);
  CHECK(calls.find("--resume", second_fig2) != std::string::npos);
  CHECK(calls.find("--resume") > calls.find("fig2_inclined.toml"));
  CHECK(calls.find("dem.dt=\"auto\"") != std::string::npos);
  const std::string times = slurp(d.path / "out" / "times.csv");
  CHECK(times.rfind("scene,seconds,exit_code,finished_at\n", 0) == 0);
  const std::string report = slurp(d.path / "out" / "report.md");
  CHECK(report.find("[fig1b/report.md](fig1b/report.md)") != std::string::npos);
  CHECK(report.find("| fig2 |") != std::string::npos);
  CHECK(report.find("not finished") != std::string::npos);
}

// --steps-per-collision reaches every scene as dem.steps_per_collision (the scenes pass granmix
// check with it, above), and a folder started at one step refuses a rerun at another (its
// finished scenes would be kept and mixed with runs at the new step).
TEST_CASE("scripts/paper: --steps-per-collision sets every scene's step, once per folder", "[scripts]") {
  const auto dry = run(kScript + " --dry-run --steps-per-collision 20 --only fig1b,fig3b");
  CHECK(dry.code == 0);
  int scenes_at_20 = 0;  // fig1b and fig3b
  for (auto at = dry.output.find("--set dem.steps_per_collision=20 "); at != std::string::npos;
       at = dry.output.find("--set dem.steps_per_collision=20 ", at + 1))
    ++scenes_at_20;
  CHECK(scenes_at_20 == 2);
  CHECK(run(kScript + " --dry-run").output.find("steps_per_collision") == std::string::npos);
  CHECK(run(kScript + " --dry-run --steps-per-collision 8").code == 2);

  ScratchDir d("paper_steps");
  const fs::path fake = stand_in(d.path, false);
  const std::string base =
      kScript + " " + (d.path / "out").string() + " --only fig2 --granmix " + fake.string();
  CHECK(run(base + " --steps-per-collision 20").code == 0);
  CHECK(slurp(d.path / "out" / "report.md").find("t_c,min / 20") != std::string::npos);
  const auto other = run(base);
  CHECK(other.code == 2);
  CHECK(other.output.find("made with --steps-per-collision 20, not 50") != std::string::npos);
  CHECK(run(base + " --steps-per-collision 20").code == 0);
  // A folder with scenes and no record of its step is at the default, 50.
  fs::remove(d.path / "out" / "steps_per_collision");
  CHECK(run(base + " --steps-per-collision 20").output.find("made with --steps-per-collision 50, not 20") !=
        std::string::npos);
}
