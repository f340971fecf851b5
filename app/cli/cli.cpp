// The granmix command line (CLI11). Maps exceptions to exit codes: 0 success, 1 a run failed,
// 2 bad input (case file, option, input file, output folder).
#include "app/cli/cli.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/cli/version.hpp"
#include "app/schema/schema.hpp"
#include "particles/frames_io.hpp"
#include "particles/simulation.hpp"
#if __has_include("app/run/runner.hpp")
#define GRANMIX_HAVE_RUNNER 1
#include "app/run/reanalysis.hpp"
#include "app/run/runner.hpp"
#include "app/sweep/sweep.hpp"
#endif
#if __has_include("app/cli/bench_dem.hpp")
#define GRANMIX_HAVE_BENCH 1
#include "app/cli/bench_dem.hpp"
#endif

namespace granmix {

namespace {

std::string self_path(const char* argv0) {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : p.string();
}

#ifdef GRANMIX_HAVE_RUNNER
// The options of run, check and gather, bound to their subcommands.
struct RunnerCommands {
  RunOptions run_opts;
  std::string case_file;
  std::string check_file;
  std::vector<std::string> check_overrides;
  std::vector<std::string> gather_dirs;
  std::string gather_out;
  bool gather_quiet = false;
  std::string analyze_dir;
  std::vector<std::string> analyze_overrides;
  bool analyze_quiet = false;
  CLI::App* run = nullptr;
  CLI::App* check = nullptr;
  CLI::App* gather = nullptr;
  CLI::App* analyze = nullptr;
};

void add_runner_commands(CLI::App& app, RunnerCommands& c) {
  RunOptions& run_opts = c.run_opts;
  c.run = app.add_subcommand("run", "Run a case (TOML scene) and write its report folder");
  CLI::App* run = c.run;
  run->add_option("case", c.case_file, "Case file (TOML)")->required();
  run->add_option("-o,--output", run_opts.out_dir,
                  "Report folder (default runs/<case name>, numbered if taken)");
  run->add_option("--set", run_opts.overrides, "Override a case key: section.key=value (repeatable)");
  run->add_option("--threads", run_opts.threads,
                  "Threads for the DEM; with two or more the model runs beside the comparison "
                  "(default: all cores)")
      ->check(CLI::Range(1, 1024));
  run->add_flag("--resume", run_opts.resume, "Continue an interrupted run in its folder");
  run->add_flag("--force", run_opts.force, "Replace an earlier run in the -o folder");
  run->add_flag("--quiet", run_opts.quiet, "No progress output");
  run->add_option("--shard", run_opts.shard, "Sweeps: run only points p with p % n == i (i/n)");
  run->add_flag("--sweep-point", run_opts.sweep_point, "Internal: run one point of a sweep")->group("");
  run->add_option("--thread-share", run_opts.thread_share, "Internal: a sweep point's file of its thread share")
      ->group("");

  c.check = app.add_subcommand("check", "Parse and validate a case and print its plan; runs nothing");
  c.check->add_option("case", c.check_file, "Case file (TOML)")->required();
  c.check->add_option("--set", c.check_overrides, "Override a case key: section.key=value (repeatable)");

  c.gather = app.add_subcommand("gather", "Merge sweep shard folders into one sweep summary");
  c.gather->add_option("dirs", c.gather_dirs, "Sweep (shard) folders")->required();
  c.gather->add_option("-o,--output", c.gather_out, "Folder for the merged summary")->required();
  c.gather->add_flag("--quiet", c.gather_quiet, "No progress output");

  c.analyze = app.add_subcommand("analyze",
                                 "Analyse a finished run or sweep again from its stored frames (no DEM), "
                                 "optionally with new [analysis] keys");
  c.analyze->add_option("dir", c.analyze_dir, "Run or sweep folder")->required();
  c.analyze->add_option("--set", c.analyze_overrides,
                        "Override an [analysis] key: analysis.key=value (repeatable)");
  c.analyze->add_flag("--quiet", c.analyze_quiet, "No progress output");
}
#endif

#ifdef GRANMIX_HAVE_BENCH
CLI::App* add_bench_command(CLI::App& app, BenchOptions& bench_opts) {
  auto* bench = app.add_subcommand("bench", "Measure DEM throughput on the paper's Fig. 1a system");
  bench
      ->add_option("--particles", bench_opts.particles,
                   "Disks (default: the paper's 5085; more = a longer tray)")
      ->check(CLI::Range(std::int64_t{100}, std::int64_t{100000000}));
  bench->add_option("--steps", bench_opts.steps, "Timed steps per run")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1000000000}));
  bench->add_option("--threads", bench_opts.threads, "Threads (default: 1 and 2)")
      ->check(CLI::Range(1, 1024));
  bench->add_option("--repeats", bench_opts.repeats, "Runs per thread count (median reported)")
      ->check(CLI::Range(1, 100));
  bench->add_flag("--json", bench_opts.json, "JSON on stdout");
  bench->add_option("--case", bench_opts.case_file,
                    "Take the DEM parameters from this case file instead of Fig. 1a's");
  bench->add_option(
      "--state", bench_opts.state_file,
      "Start from this configuration (CSV, or extended XYZ: its last frame), e.g. a run's dem/frames.xyz");
  bench->add_option("--states", bench_opts.states,
                    "Time the named states of this folder (its states.toml, from scripts/bench-states) "
                    "beside the reference workload");
  bench->add_option("--warmup", bench_opts.warmup, "Untimed steps before each timed run")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1000000000}));
  return bench;
}
#endif

// CLI11 reads an unknown first word, or a command's option before the command, as a missing
// command ("A subcommand is required"): say which word, where it goes, and the commands there are.
bool known_command(CLI::App& app, int argc, char** argv) {
  std::string names;
  const auto commands = app.get_subcommands([](CLI::App*) { return true; });
  for (const CLI::App* sub : commands) names += (names.empty() ? "" : ", ") + sub->get_name();
  const auto command_named = [&](const std::string& word) -> CLI::App* {
    for (CLI::App* sub : commands)
      if (sub->check_name(word)) return sub;
    return nullptr;
  };
  if (argc < 2) return true;  // no command: CLI11 says one is required
  const std::string first = argv[1];
  if (first[0] != '-') {
    if (command_named(first)) return true;
    std::cerr << "granmix: error: unknown command \"" << first << "\"; the commands are " << names
              << " (granmix --help)\n";
    return false;
  }
  // granmix's own options are --help and --version; every other belongs to a command, after it.
  if (first == "-h" || first == "--help" || first == "--help-all" || first == "--version") return true;
  CLI::App* later = nullptr;  // the command given after the option (skipping option values)
  for (int k = 2; k < argc && !later; ++k) later = command_named(argv[k]);
  const std::string opt = first.substr(0, first.find('='));
  std::cerr << "granmix: error: " << opt << " is not an option of granmix itself";
  if (later && later->get_option_no_throw(opt))
    std::cerr << "; " << later->get_name() << "'s options follow it: granmix " << later->get_name() << " " << opt
              << " ...\n";
  else if (later)
    std::cerr << ", nor of " << later->get_name() << " (granmix " << later->get_name() << " --help)\n";
  else
    std::cerr << "; a command's options follow it (the commands are " << names << ")\n";
  return false;
}

}  // namespace

int cli_main(int argc, char** argv) {
  CLI::App app{"granmix: shear instabilities in granular mixtures (DEM, interface model, analysis)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("granmix ") + version_string() + " (" + git_commit() + ")");

#ifdef GRANMIX_HAVE_RUNNER
  RunnerCommands cmd;
  add_runner_commands(app, cmd);
#endif
#ifdef GRANMIX_HAVE_BENCH
  BenchOptions bench_opts;
  CLI::App* bench = add_bench_command(app, bench_opts);
#endif

  if (!known_command(app, argc, argv)) return 2;

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  // GRANMIX_PAIR_KERNEL, GRANMIX_SKEW, GRANMIX_SKEW_SHAPE, GRANMIX_EXTRA_REFILTERS override a case's
  // [dem.execution] (bench: the workload's); a bad value exits 2 before anything is written.
  const EnvironmentLookup environment = [](const char* name) -> const char* { return std::getenv(name); };
  try {
    ExecutionOptions check;
    apply_environment(check, environment);
  } catch (const std::invalid_argument& e) {
    std::cerr << "granmix: error: " << e.what() << "\n";
    return 2;
  }

  try {
#ifdef GRANMIX_HAVE_RUNNER
    if (*cmd.run) {
      cmd.run_opts.self_exe = self_path(argv[0]);
      CaseSpec spec = load_case(cmd.case_file, cmd.run_opts.overrides, cmd.run_opts.sweep_point);
      if (spec.dem) apply_environment(spec.dem->execution, environment);
      return run_case(spec, cmd.run_opts);
    }
    if (*cmd.check) {
      const CaseSpec spec = load_case(cmd.check_file, cmd.check_overrides);
      if (spec.sweep) validate_sweep_points(spec, cmd.check_overrides);  // as run does
      std::cout << describe_plan(spec);
      return 0;
    }
    if (*cmd.gather) return gather_sweeps(cmd.gather_dirs, cmd.gather_out, cmd.gather_quiet);
    if (*cmd.analyze) return analyze_stored(cmd.analyze_dir, cmd.analyze_overrides, cmd.analyze_quiet);
#endif
#ifdef GRANMIX_HAVE_BENCH
    if (*bench) return run_bench_command(bench_opts);
#endif
  } catch (const schema::InputError& e) {
    std::cerr << "granmix: error: " << e.what() << "\n";
    return 2;
  } catch (const FormatError& e) {  // a malformed frames or state file (file:line in the message)
    std::cerr << "granmix: error: " << e.what() << "\n";
    return 2;
  } catch (const CheckpointError& e) {  // a corrupt, truncated or foreign checkpoint is bad input
    std::cerr << "granmix: error: checkpoint refused, nothing was loaded: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "granmix: run failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace granmix
