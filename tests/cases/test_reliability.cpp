// Reliability through the program: a DEM run killed with SIGKILL (at a seeded random moment) and
// resumed, or stopped with SIGTERM / SIGINT and resumed, gives frames.xyz and series.csv byte for
// byte equal to an uninterrupted run; corrupt, truncated, wrong-version and foreign checkpoints are
// refused (exit 2) without being loaded; 1 and 2 threads and repeated runs give identical files;
// a run that blows up stops with a message naming step, time, particle and likely cause and leaves
// no NaN/Inf in any file; every fuzzer-found input in tests/bad_cases/fuzz/ exits 0 or 2.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "program.hpp"

namespace fs = std::filesystem;
using granmix::test::Result;
using granmix::test::run;
using granmix::test::slurp;
using granmix::test::snapshot;
using namespace std::chrono_literals;

namespace {

fs::path work_dir(const std::string& tag) {
  const fs::path w =
      fs::temp_directory_path() / ("granmix-reliability-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(w);
  fs::create_directories(w);
  return w;
}

// The paper's two species (b heavy, s light) at phi = 0.7 on a 40 x 8 cm tray, oscillating as in
// Fig. 1a: ~280 grains. t_end = 2 s is ~83000 steps, a few seconds single-threaded (more under the
// sanitizers); frames every 0.02 s and series rows every 0.002 s make ~100 frames to compare, and a
// checkpoint every 0.05 s puts many checkpoints inside the kill window.
std::string small_case(int seed, double t_end, bool analysis) {
  std::ostringstream s;
  s << "name = \"reliability\"\nseed = " << seed << "\n"
    << "[tray]\nLx = 40.0\nLy = 8.0\nA = 1.2\nnu = 12.0\n"
    << "[species.b]\nmass = 1.0\ndiameter = 1.0\nmu = 0.28\narea_fraction = 0.35\n"
    << "[species.s]\nmass = 0.03\ndiameter = 1.0\nmu = 0.34\narea_fraction = 0.35\n"
    << "[contact]\nkn = 2.0e5\nrestitution = 0.8\n"
    << "[dem]\nt_end = " << t_end << "\ndt = 6.0e-6\ninit = \"segregated\"\ndump_every = 0.02\n"
    << "series_every = 0.002\ncheckpoint_every = 0.05\n";
  if (analysis) s << "[analysis]\nheavy = \"b\"\nmodes = 4\n";
  return s.str();
}

fs::path write_case(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// granmix run CASE -o OUT --threads T --quiet [--resume] as a child process we can signal; its
// stdout and stderr go to log.
pid_t spawn_run(const fs::path& case_file, const fs::path& out, bool resume, const fs::path& log,
                int threads = 1) {
  std::vector<std::string> args = {GRANMIX_BINARY, "run",       case_file.string(),      "-o",
                                   out.string(),   "--threads", std::to_string(threads), "--quiet"};
  if (resume) args.push_back("--resume");
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f) ::dup2(::fileno(stdout), 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return status;
}

// Waits until the child has written a checkpoint and a fraction `progress` of the reference run's
// frames.xyz (progress is measured in output, not in seconds, so a loaded machine or the sanitizers
// do not move the moment past the end of the run), then `extra` more. Returns false if the child
// ended first.
bool wait_for_progress(pid_t pid, const fs::path& out, std::uintmax_t ref_frames_bytes, double progress,
                       std::chrono::milliseconds extra) {
  const fs::path ckpt = out / "dem" / "checkpoint.bin";
  const fs::path part = out / "dem" / "frames.xyz.part";
  // 10 min: only a hung child gets near this (the whole run takes seconds).
  const auto deadline = std::chrono::steady_clock::now() + 600s;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::error_code ec;
    const auto size = fs::file_size(part, ec);
    if (fs::exists(ckpt) && !ec && size >= progress * ref_frames_bytes) {
      std::this_thread::sleep_for(extra);
      return true;
    }
    std::this_thread::sleep_for(2ms);  // polling interval: ~1/50 of a frame interval single-threaded
  }
  FAIL("the run did not progress within 10 minutes");
  return false;
}

struct Reference {
  fs::path case_file, out;
  std::string frames, series;
};

// The summary's results.dem, less its timings (wall_s, particle_steps_per_s, ...).
nlohmann::json dem_results(const fs::path& out) {
  nlohmann::json d = nlohmann::json::parse(slurp(out / "summary.json"))["results"]["dem"];
  for (const char* k : {"wall_s", "particle_steps_per_s", "model_beside_s"}) d.erase(k);
  return d;
}

// `granmix run CASE -o OUT --threads 1 --quiet [--resume]`, waited for.
Result run_granmix(const fs::path& case_file, const fs::path& out, bool resume) {
  return run(std::string(GRANMIX_BINARY) + " run " + case_file.string() + " -o " + out.string() +
             " --threads 1 --quiet" + (resume ? " --resume" : ""));
}

Reference reference_run(const fs::path& w) {
  Reference r;
  r.case_file = write_case(w, "small.toml", small_case(7, 2.0, false));
  r.out = w / "reference";
  const Result res = run_granmix(r.case_file, r.out, false);
  INFO(res.output);
  REQUIRE(res.code == 0);
  r.frames = slurp(r.out / "dem" / "frames.xyz");
  r.series = slurp(r.out / "dem" / "series.csv");
  REQUIRE(r.frames.size() > 100000);
  return r;
}

void require_identical(const Reference& ref, const fs::path& out) {
  REQUIRE(fs::exists(out / "summary.json"));
  // Byte for byte: CHECK on booleans so a failure does not print megabytes of XYZ.
  const bool frames_same = slurp(out / "dem" / "frames.xyz") == ref.frames;
  const bool series_same = slurp(out / "dem" / "series.csv") == ref.series;
  CHECK(frames_same);
  CHECK(series_same);
  // The summary too: a resumed run reports the whole run's steps, not those since the resume.
  CHECK(dem_results(out) == dem_results(ref.out));
}

// Interrupts the run in `out` with `sig` at output progress `progress`; returns the wait status.
int interrupt_run(const Reference& ref, const fs::path& out, bool resume, int sig, double progress,
                  std::chrono::milliseconds extra, const fs::path& log, int threads = 1) {
  const pid_t pid = spawn_run(ref.case_file, out, resume, log, threads);
  const bool alive = wait_for_progress(pid, out, ref.frames.size(), progress, extra);
  if (alive) ::kill(pid, sig);
  const int status = wait_status(pid);
  INFO(slurp(log));
  REQUIRE(alive);
  return status;
}

bool has_nan_or_inf(const std::string& text) {
  static const std::regex bad(R"(\b(nan|inf|infinity)\b)", std::regex::icase);
  return std::regex_search(text, bad);
}

}  // namespace

TEST_CASE(
    "a DEM run killed with SIGKILL at random moments and resumed equals the uninterrupted run byte for byte",
    "[reliability][checkpoint]") {
  const fs::path w = work_dir("kill");
  const Reference ref = reference_run(w);
  std::mt19937 rng(20050513);  // seeded: a failure is reproducible
  std::uniform_real_distribution<double> where(0.2, 0.8);
  std::uniform_int_distribution<int> jitter_ms(0, 20);  // decorrelates the kill from frame writes
  const fs::path out = w / "killed";

  // First kill in the fresh run, a second one in the resumed run, then resume to the end. The
  // interrupted runs use 2 threads and the last one 1 (the reference: 1): checkpoints of a
  // multi-threaded run resume on any thread count (a bug until checkpoint format 3).
  const double p1 = where(rng);
  const double p2 = p1 + (1.0 - p1) * where(rng) * 0.8;
  int status = interrupt_run(ref, out, false, SIGKILL, p1, std::chrono::milliseconds(jitter_ms(rng)),
                             w / "run1.log", 2);
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGKILL);
  CHECK_FALSE(fs::exists(out / "summary.json"));
  CHECK_FALSE(
      fs::exists(out / "dem" / "frames.xyz"));  // only the .part: never a truncated file that looks whole
  status = interrupt_run(ref, out, true, SIGKILL, p2, std::chrono::milliseconds(jitter_ms(rng)),
                         w / "run2.log", 2);
  REQUIRE(WIFSIGNALED(status));

  Result res;
  for (int attempt = 0; attempt < 3; ++attempt) {  // "until it finishes": one resume must do it
    res = run_granmix(ref.case_file, out, true);
    if (res.code == 0) break;
  }
  INFO(res.output);
  REQUIRE(res.code == 0);
  require_identical(ref, out);
  fs::remove_all(w);
}

TEST_CASE(
    "SIGTERM and SIGINT write a checkpoint, exit 1 with a resume hint, and --resume completes identically",
    "[reliability][checkpoint]") {
  const fs::path w = work_dir("signal");
  const Reference ref = reference_run(w);
  for (const int sig : {SIGTERM, SIGINT}) {
    DYNAMIC_SECTION("signal " << sig) {
      const fs::path out = w / ("sig" + std::to_string(sig));
      const fs::path log = w / ("sig" + std::to_string(sig) + ".log");
      const int status = interrupt_run(ref, out, false, sig, 0.4, 0ms, log);
      const std::string msg = slurp(log);
      INFO(msg);
      REQUIRE(WIFEXITED(status));
      CHECK(WEXITSTATUS(status) == 1);
      CHECK(msg.find("interrupted") != std::string::npos);
      CHECK(msg.find("--resume") != std::string::npos);
      CHECK(msg.find(out.string()) != std::string::npos);
      CHECK(fs::exists(out / "dem" / "checkpoint.bin"));
      CHECK_FALSE(fs::exists(out / "summary.json"));
      const Result res = run_granmix(ref.case_file, out, true);
      INFO(res.output);
      REQUIRE(res.code == 0);
      require_identical(ref, out);
    }
  }
  fs::remove_all(w);
}

TEST_CASE("a run stopped before its first checkpoint resumes from t = 0 and equals the uninterrupted run",
          "[reliability][checkpoint]") {
  // As a SIGKILL (or a lost batch node) right after the start leaves it: the run's marker and
  // case, the first frames in a .part file, no checkpoint. A sweep resumes such a point too.
  const fs::path w = work_dir("early");
  const Reference ref = reference_run(w);
  const fs::path out = w / "early";
  fs::create_directories(out / "dem");
  fs::copy_file(ref.out / ".granmix-run", out / ".granmix-run");
  fs::copy_file(ref.out / "case.toml", out / "case.toml");
  std::ofstream(out / "dem" / "frames.xyz.part", std::ios::binary) << ref.frames.substr(0, 5000);
  const Result res = run_granmix(ref.case_file, out, true);
  INFO(res.output);
  REQUIRE(res.code == 0);
  require_identical(ref, out);
  fs::remove_all(w);
}

TEST_CASE(
    "corrupt, truncated, wrong-version and foreign checkpoints are refused with exit 2 and never loaded",
    "[reliability][checkpoint]") {
  const fs::path w = work_dir("corrupt");
  // A short run stopped by SIGTERM (its checkpoint is the good one to spoil). No reference run
  // needed: frames.xyz of the 2 s case is ~1.6 MB, and 30 % of it is well inside the run.
  Reference ref;
  ref.case_file = write_case(w, "small.toml", small_case(7, 2.0, false));
  ref.frames.assign(1600000, ' ');
  const fs::path stopped = w / "stopped";
  const int status = interrupt_run(ref, stopped, false, SIGTERM, 0.3, 0ms, w / "stopped.log");
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 1);
  const std::string good = slurp(stopped / "dem" / "checkpoint.bin");
  REQUIRE(good.size() > 1000);

  // Another case's finished checkpoint (other seed, shorter): same layout, other case hash.
  const fs::path other_case = write_case(w, "other.toml", small_case(8, 0.1, false));
  const Result o = run_granmix(other_case, w / "other", false);
  INFO(o.output);
  REQUIRE(o.code == 0);
  const std::string foreign = slurp(w / "other" / "dem" / "checkpoint.bin");

  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5a);
  std::string version = good;
  version[32 + 8] =
      static_cast<char>(version[32 + 8] + 1);  // 32-byte run header, 8-byte magic, then the version
  const std::vector<std::pair<std::string, std::string>> spoilt = {
      {"flipped byte", flipped},
      {"truncated", good.substr(0, good.size() / 2)},
      {"header only", good.substr(0, 20)},
      {"wrong version", version},
      {"other case", foreign},
  };
  for (const auto& [what, bytes] : spoilt) {
    DYNAMIC_SECTION(what) {
      const fs::path dir = w / ("spoilt-" + std::to_string(std::hash<std::string>{}(what)));
      fs::copy(stopped, dir, fs::copy_options::recursive);
      {
        std::ofstream f(dir / "dem" / "checkpoint.bin", std::ios::binary | std::ios::trunc);
        f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      }
      const auto before = snapshot(dir);
      const Result res = run_granmix(ref.case_file, dir, true);
      INFO(res.output);
      CHECK(res.code == 2);
      CHECK(res.output.find("checkpoint") != std::string::npos);
      CHECK(res.output.find("checkpoint.bin") != std::string::npos);  // names the file
      CHECK(res.output.find("refused") != std::string::npos);
      CHECK(snapshot(dir) == before);  // nothing loaded, nothing truncated or written
    }
  }
  fs::remove_all(w);
}

TEST_CASE(
    "the same case and seed give identical DEM, analysis, model and comparison files "
    "for 1 and 2 threads and on a rerun",
    "[reliability][determinism]") {
  const fs::path w = work_dir("determinism");
  // 0.3 s: 50000 steps, 16 frames for the analysis. Two OpenMP threads on a loaded 2-core machine
  // spend much of each step in barriers, so this case is kept short. With 2 threads the model
  // module (its Δv is the tray's) runs beside the DEM, which lends it one thread meanwhile; the
  // comparison has no fit (which would take seconds here).
  const std::string model_and_compare =
      "[model]\nt_end = 0.3\nc = 0.1\n[model.shear]\nprotocol = \"oscillating\"\n[compare]\nfit = []\n";
  const fs::path case_file = write_case(w, "det.toml", small_case(11, 0.3, true) + model_and_compare);
  const std::string exe = GRANMIX_BINARY;
  // OMP_WAIT_POLICY=passive: threads sleep at barriers instead of spinning, which on an
  // oversubscribed CI machine is much faster; results do not depend on it.
  const std::vector<std::pair<std::string, std::string>> runs = {
      {"t1", exe + " run " + case_file.string() + " --threads 1 --quiet -o " + (w / "t1").string()},
      {"t1-again",
       exe + " run " + case_file.string() + " --threads 1 --quiet -o " + (w / "t1-again").string()},
      {"t2", "OMP_WAIT_POLICY=passive " + exe + " run " + case_file.string() + " --threads 2 --quiet -o " +
                 (w / "t2").string()},
  };
  for (const auto& [name, cmd] : runs) {
    const Result r = run(cmd);
    INFO(name << ": " << r.output);
    REQUIRE(r.code == 0);
  }
  std::vector<std::string> files = {"dem/frames.xyz", "dem/series.csv"};
  for (const auto& e : fs::directory_iterator(w / "t1" / "analysis"))
    if (e.path().extension() == ".csv") files.push_back("analysis/" + e.path().filename().string());
  REQUIRE(files.size() >= 5);  // modes, growth, stripes, spectrum_final, gr at least
  files.insert(files.end(), {"model/amplitude.csv", "compare/amplitudes.csv"});
  for (const auto& f : files)
    for (const char* other : {"t1-again", "t2"}) {
      INFO(f << " against " << other);
      const std::string a = slurp(w / "t1" / f);
      CHECK(!a.empty());
      CHECK((a == slurp(w / other / f)));
    }
  // report.md lists the same figures in the same order (the model's before the comparison's).
  const auto figures = [](const std::string& md) {
    std::vector<std::string> out;
    std::istringstream in(md);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("![", 0) == 0) out.push_back(line);
    return out;
  };
  // The model ran beside the DEM with 2 threads (the DEM on one meanwhile), after it with 1.
  const auto dem_of = [&](const char* run) {
    return nlohmann::json::parse(slurp(w / run / "summary.json"))["results"]["dem"];
  };
  // (How long the DEM ran lent is not asserted: this short model may end before the DEM's first
  // stretch, as it did once in a sanitized CI run under load, and then the DEM lent nothing.)
  CHECK_FALSE(dem_of("t1").contains("model_beside_s"));
  CHECK(dem_of("t2").contains("model_beside_s"));
  const auto listed = figures(slurp(w / "t1" / "report.md"));
  CHECK(listed.size() >= 9);  // DEM, analysis, model and comparison figures
  CHECK(listed == figures(slurp(w / "t2" / "report.md")));
  fs::remove_all(w);
}

TEST_CASE("a compared dominant mode at the analysis's last one is flagged, a chosen compare.mode is not",
          "[cases][compare]") {
  const fs::path w = work_dir("mode-cap");
  // analysis.modes = 1: whatever mode dominates, the one found is the last analysed.
  const std::string scene = small_case(5, 0.3, false) + "[analysis]\nheavy = \"b\"\nmodes = 1\n" +
                            "[model]\nt_end = 0.3\nc = 0.1\n[model.shear]\nprotocol = \"oscillating\"\n" +
                            "[compare]\nfit = []\n";
  // Runs the scene (plus extra lines in [compare]) into w/name: stderr and stdout, and the
  // summary's comparison.
  const auto compare_of = [&](const std::string& name, const std::string& extra) {
    const Result r = run_granmix(write_case(w, name + ".toml", scene + extra), w / name, false);
    INFO(r.output);
    REQUIRE(r.code == 0);
    const auto summary = nlohmann::json::parse(slurp(w / name / "summary.json"));
    CHECK(summary["results"]["compare"]["mode"].get<int>() == 1);
    return std::make_pair(r.output, summary["results"]["compare"]);
  };
  const auto [said, automatic] = compare_of("auto", "");
  CHECK(automatic["mode_at_cap"].get<bool>());
  CHECK(automatic["note"].get<std::string>().find("analysis.modes = 1") != std::string::npos);
  CHECK(said.find("raise analysis.modes") != std::string::npos);  // on stderr, even with --quiet
  CHECK(slurp(w / "auto" / "report.md").find("compare.note") != std::string::npos);
  const auto [said_chosen, chosen] = compare_of("chosen", "mode = 1\n");
  CHECK_FALSE(chosen["mode_at_cap"].get<bool>());
  CHECK_FALSE(chosen.contains("note"));
  CHECK(said_chosen.find("raise analysis.modes") == std::string::npos);
  fs::remove_all(w);
}

TEST_CASE(
    "a DEM run that blows up stops with step, time, particle and cause, exit 1, and no NaN or Inf in any "
    "file",
    "[reliability][numerical]") {
  const fs::path w = work_dir("blowup");
  // Four grains; in "collision" a b and an s grain fly at each other at 5000 cm/s (0.03 cm per
  // step), so they overlap by more than D/2 within a few steps of touching (after ~70 steps and
  // several checkpoints); in "overflow" a grain has |v| = 1.4e300 cm/s, finite, but its kinetic
  // energy overflows to inf; in "crossing" a grain at 10^7 cm/s crosses the 8 cm tray within a
  // step, which the walls' single reflection cannot bring back.
  const std::vector<std::pair<std::string, std::string>> setups = {
      {"collision", "b,10.0,4.0,5000.0,0.0,0.5\ns,15.0,4.0,-5000.0,0.0,0.5\n"},
      {"overflow", "b,10.0,4.0,1e300,1e300,0.5\ns,15.0,4.0,0.0,0.0,0.5\n"},
      {"crossing", "b,10.0,4.0,0.0,1e7,0.5\ns,15.0,4.0,0.0,0.0,0.5\n"},
  };
  for (const auto& [name, grains] : setups) {
    DYNAMIC_SECTION(name) {
      std::ofstream(w / (name + ".csv")) << "species,x,y,vx,vy,radius\n"
                                         << grains << "b,20.0,2.0,0.0,0.0,0.5\ns,30.0,6.0,0.0,0.0,0.5\n";
      std::ostringstream c;
      c << "name = \"blowup\"\nseed = 3\n[tray]\nLx = 40.0\nLy = 8.0\n"
        << "[species.b]\nmass = 1.0\ndiameter = 1.0\nmu = 0.28\ncount = 2\n"
        << "[species.s]\nmass = 0.03\ndiameter = 1.0\nmu = 0.34\ncount = 2\n"
        << "[contact]\nkn = 2.0e5\n"
        << "[dem]\nt_end = 0.1\ndt = 6.0e-6\ninit = \"file\"\ninit_file = \"" << name << ".csv\"\n"
        << "dump_every = 0.0001\nseries_every = 0.00003\ncheckpoint_every = 0.0001\n"
        << "[analysis]\nheavy = \"b\"\n";
      const fs::path case_file = write_case(w, name + ".toml", c.str());
      const fs::path out = w / name;
      const Result r = run_granmix(case_file, out, false);
      INFO(r.output);
      CHECK(r.code == 1);
      CHECK(std::regex_search(r.output,
                              std::regex(R"(step \d+ \(t = [0-9.e+-]+ s\): particle \d+ \(species [bs])")));
      CHECK(r.output.find("likely cause") != std::string::npos);
      CHECK_FALSE(fs::exists(out / "summary.json"));
      if (name == "collision")
        CHECK(fs::exists(out / "dem" / "checkpoint.bin"));  // the last good one is kept
      if (name == "crossing")  // 60 cm in a step: finite, but beyond both walls
        CHECK(r.output.find("is outside the walls (0, Ly = 8 cm)") != std::string::npos);
      // Every text file (the binary checkpoint and PNGs could hold the bytes "nan" by chance).
      for (const auto& e : fs::recursive_directory_iterator(out)) {
        if (!e.is_regular_file() || e.path().extension() == ".bin" || e.path().extension() == ".png")
          continue;
        INFO(e.path());
        CHECK_FALSE(has_nan_or_inf(slurp(e.path())));
      }
    }
  }
  fs::remove_all(w);
}

TEST_CASE("a run that fails stops the model running beside the DEM", "[reliability][numerical]") {
  const fs::path w = work_dir("beside-stop");
  // With 2 threads the model (its shear is given, not the DEM's) runs beside the DEM from the
  // start. Its 1000 s of oscillating shear would take tens of minutes (Fig. 1a's 10 s take 15 s)
  // or stop at the marker cap after tens of seconds of model time; stopped with the run, it ends
  // within its first output intervals (0.1 s). The failure: the blow-up test's "overflow"
  // start (the DEM throws at its first series row).
  std::ofstream(w / "overflow.csv")
      << "species,x,y,vx,vy,radius\nb,10.0,4.0,1e300,1e300,0.5\n"
      << "s,15.0,4.0,0.0,0.0,0.5\nb,20.0,2.0,0.0,0.0,0.5\ns,30.0,6.0,0.0,0.0,0.5\n";
  const std::string model =
      "[model]\nt_end = 1000.0\nc = 0.1\n[model.shear]\nprotocol = \"oscillating\"\nU = 90.0\nnu = 1.9\n";
  struct Setup {
    std::string name, text, said;
    int code;
  };
  const std::vector<Setup> setups = {
      {"dem-fails",
       "name = \"beside\"\nseed = 3\n[tray]\nLx = 40.0\nLy = 8.0\n"
       "[species.b]\nmass = 1.0\ndiameter = 1.0\nmu = 0.28\ncount = 2\n"
       "[species.s]\nmass = 0.03\ndiameter = 1.0\nmu = 0.34\ncount = 2\n[contact]\nkn = 2.0e5\n"
       "[dem]\nt_end = 0.1\ndt = 6.0e-6\ninit = \"file\"\ninit_file = \"overflow.csv\"\ndump_every = 0.0001\n"
       "series_every = 0.00003\n" +
           model,
       "not finite", 1},
  };
  // (A [compare] window with fewer than 3 frames is refused when the case loads, before the DEM
  // and the model start: tests/cases/test_bad_cases.cpp.)
  for (const auto& [name, text, said, code] : setups) {
    INFO(name);
    const fs::path case_file = write_case(w, name + ".toml", text);
    const fs::path out = w / name;
    const Result r = run("OMP_WAIT_POLICY=passive " + std::string(GRANMIX_BINARY) + " run " +
                         case_file.string() + " -o " + out.string() + " --threads 2 --quiet");
    INFO(r.output);
    CHECK(r.code == code);
    CHECK(r.output.find(said) != std::string::npos);                  // the run's error, not the model's
    const std::string rows = slurp(out / "model" / "amplitude.csv");  // written as the model stops
    REQUIRE(rows.size() > 10);
    std::istringstream in(rows);
    std::string line, last;
    while (std::getline(in, line))
      if (!line.empty()) last = line;
    CHECK(std::stod(last.substr(0, last.find(','))) < 5.0);  // model time of its last row, s
  }
  fs::remove_all(w);
}

TEST_CASE("every fuzzer-found case in tests/bad_cases/fuzz is checked or refused, never a crash",
          "[reliability][fuzz]") {
  const fs::path dir = fs::path(GRANMIX_SOURCE_DIR) / "tests" / "bad_cases" / "fuzz";
  REQUIRE(fs::is_directory(dir));
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
    ++n;
    const Result r = run(std::string(GRANMIX_BINARY) + " check '" + e.path().string() + "'");
    INFO(e.path() << "\n" << r.output);
    CHECK((r.code == 0 || r.code == 2));
    CHECK(r.output.find("runtime error") == std::string::npos);  // UBSan
    CHECK(r.output.find("Sanitizer") == std::string::npos);
  }
  CHECK(n > 0);
}
