// Sweep expansion and sharding, a sharded sweep gathered against the unsplit one, resume of an
// interrupted sweep, and a model-only case.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/run/runner.hpp"
#include "app/schema/case_spec.hpp"
#include "app/sweep/sweep.hpp"

namespace fs = std::filesystem;
using namespace granmix;

namespace {
int run(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
fs::path work_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("granmix-sweep-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
const char* kSweepCase = R"(name = "sweep_test"
[model]
t_end = 0.5
markers = 32
output_every = 0.25
snapshots = [0.0, 0.5]
[model.shear]
protocol = "constant"
dv0 = 1.0
[sweep]
parallel = 2
[sweep.values]
"model.c" = [0.1, 0.2, 0.3]
"model.delta" = { from = 1.0, to = 4.0, steps = 2, log = true }
)";
}  // namespace

TEST_CASE("a grid sweep is the product of its axes, last key fastest, and zip pairs them") {
  const CaseSpec spec = load_case_text(kSweepCase, "s.toml", ".", {});
  REQUIRE(spec.sweep);
  const auto points = sweep_points(*spec.sweep);
  REQUIRE(points.size() == 6);
  CHECK(points[0] == std::vector<std::string>{"model.c=0.1", "model.delta=1.0"});
  CHECK(points[1] == std::vector<std::string>{"model.c=0.1", "model.delta=4.0"});  // log range ends included
  CHECK(points[5] == std::vector<std::string>{"model.c=0.3", "model.delta=4.0"});
  // The axes in key order, not file order (toml keeps none): written delta first, c is still
  // the slow axis, so a case's point numbers do not depend on how its lines are arranged.
  std::string swapped(kSweepCase);
  const std::string c_line = "\"model.c\" = [0.1, 0.2, 0.3]\n";
  swapped.erase(swapped.find(c_line), c_line.size());
  swapped += c_line;
  const auto same = sweep_points(*load_case_text(swapped, "s.toml", ".", {}).sweep);
  CHECK(same == points);
}

TEST_CASE("zip of unequal lists and bad shard specs are input errors") {
  // Lists of 3 and 2 values cannot be zipped.
  CHECK_THROWS_AS(load_case_text(kSweepCase, "s.toml", ".", {"sweep.combine=zip"}), schema::InputError);
  std::string equal(kSweepCase);
  equal.replace(equal.find("[0.1, 0.2, 0.3]"), 15, "[0.1, 0.2]");
  const CaseSpec zip = load_case_text(equal, "s.toml", ".", {"sweep.combine=zip"});
  const auto points = sweep_points(*zip.sweep);
  REQUIRE(points.size() == 2);
  CHECK(points[1] == std::vector<std::string>{"model.c=0.2", "model.delta=4.0"});
  CHECK(parse_shard("1/3") == std::pair<int, int>{1, 3});
  for (const char* bad : {"3/2", "2/2", "-1/2", "1/0", "a/b", "1", "1/2x"})
    CHECK_THROWS_AS(parse_shard(bad), schema::InputError);
}

TEST_CASE("every point of a sweep is validated before any runs") {
  CHECK_THROWS_AS(load_case_text(std::string(kSweepCase), "s.toml", ".", {"model.c=-1"}), schema::InputError);
}

TEST_CASE(
    "a sweep split in two shards and gathered equals the unsplit sweep, and resume skips finished points") {
  const fs::path dir = work_dir("shards");
  const fs::path case_file = dir / "sweep.toml";
  std::ofstream(case_file) << kSweepCase;
  const std::string exe = GRANMIX_BINARY;
  REQUIRE(run(exe + " run " + case_file.string() + " --quiet -o " + (dir / "whole").string()) == 0);
  REQUIRE(run(exe + " run " + case_file.string() + " --quiet --shard 0/2 -o " + (dir / "shard0").string()) ==
          0);
  // A shard resubmitted with another number of points at a time is the same sweep.
  REQUIRE(run(exe + " run " + case_file.string() + " --quiet --shard 1/2 --set sweep.parallel=1 -o " +
              (dir / "shard1").string()) == 0);
  // Each shard ran only its points: p % 2 == i.
  CHECK(fs::exists(dir / "shard0" / "points" / "0000" / "summary.json"));
  CHECK_FALSE(fs::exists(dir / "shard0" / "points" / "0001"));
  CHECK(fs::exists(dir / "shard1" / "points" / "0001" / "summary.json"));
  REQUIRE(run(exe + " gather " + (dir / "shard0").string() + " " + (dir / "shard1").string() +
              " --quiet -o " + (dir / "gathered").string()) == 0);
  const std::string whole = slurp(dir / "whole" / "sweep.csv");
  const std::string both_shards = " " + (dir / "shard0").string() + " " + (dir / "shard1").string();
  CHECK(std::count(whole.begin(), whole.end(), '\n') == 7);  // header + 6 points
  CHECK(slurp(dir / "gathered" / "sweep.csv") == whole);
  // The merge names its case, and is no run: gathered again it has no points to give, and
  // --resume finds nothing to resume: both refused (exit 2), its tables kept. A run folder of
  // its own is no place for a merge either: refused, its case kept.
  CHECK(slurp(dir / "gathered" / "case.toml") == slurp(dir / "shard0" / "case.toml"));
  CHECK(run(exe + " gather " + (dir / "gathered").string() + " --quiet -o " + (dir / "gathered").string()) == 2);
  CHECK(run(exe + " run " + case_file.string() + " --quiet --resume -o " + (dir / "gathered").string()) == 2);
  CHECK(slurp(dir / "gathered" / "sweep.csv") == whole);
  CHECK_FALSE(fs::exists(dir / "gathered" / "points"));
  const std::string whole_case = slurp(dir / "whole" / "case.toml");
  CHECK(run(exe + " gather" + both_shards + " --quiet -o " + (dir / "whole").string()) == 2);
  CHECK(slurp(dir / "whole" / "case.toml") == whole_case);
  // Into one of its own shards, or a shard named twice: refused (exit 2), the shard untouched.
  const std::string shard0_csv = slurp(dir / "shard0" / "sweep.csv");
  const std::string both = " " + (dir / "shard0").string() + " " + (dir / "shard1").string();
  CHECK(run(exe + " gather" + both + " --quiet -o " + (dir / "shard0").string()) == 2);
  CHECK(run(exe + " gather" + both + " " + (dir / "shard0").string() + "/ --quiet -o " + (dir / "g2").string()) == 2);
  CHECK(slurp(dir / "shard0" / "sweep.csv") == shard0_csv);
  // One shard alone merges what it holds and says what is missing.
  const fs::path said = dir / "gather.txt";
  const int one = std::system(
      (exe + " gather " + (dir / "shard0").string() + " --quiet -o " + (dir / "g3").string() + " 2> " + said.string())
          .c_str());
  CHECK((WIFEXITED(one) && WEXITSTATUS(one) == 0));
  CHECK(slurp(said).find("3 of the sweep's 6 points are not finished") != std::string::npos);

  // Interrupt: one point lost its result (as if killed). --resume reruns only that point.
  fs::remove(dir / "whole" / "points" / "0003" / "summary.json");
  fs::remove(dir / "whole" / "summary.json");
  const auto untouched = fs::last_write_time(dir / "whole" / "points" / "0002" / "summary.json");
  // Resumed with another number of points at a time (another machine): the same run.
  REQUIRE(run(exe + " run " + case_file.string() + " --quiet --resume --set sweep.parallel=1 -o " +
              (dir / "whole").string()) == 0);
  CHECK(fs::exists(dir / "whole" / "points" / "0003" / "summary.json"));
  CHECK(fs::last_write_time(dir / "whole" / "points" / "0002" / "summary.json") == untouched);
  CHECK(slurp(dir / "whole" / "sweep.csv") == whole);
  // Another seed is another run: refused (exit 2, naming why), nothing changed.
  fs::remove(dir / "whole" / "summary.json");
  const fs::path refusal = dir / "refusal.txt";
  const int status = std::system((exe + " run " + case_file.string() + " --quiet --resume --set seed=99 -o " +
                                  (dir / "whole").string() + " > " + refusal.string() + " 2>&1")
                                     .c_str());
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 2));
  CHECK(slurp(refusal).find("holds a run of another case") != std::string::npos);
  CHECK(fs::last_write_time(dir / "whole" / "points" / "0002" / "summary.json") == untouched);
  fs::remove_all(dir);
}

TEST_CASE("gather lists nested results by their dotted path and their spread over the points") {
  // Three finished points of a sweep over seeds with made-up results: c = 0.5, 0.7, 0.9 (mean
  // 0.7, sample standard deviation 0.2 exactly), a growth rate only two points report, and a
  // flag, true at two points: counted, no mean.
  const fs::path dir = work_dir("statistics");
  std::string text(kSweepCase);
  const std::string axes = "\"model.c\" = [0.1, 0.2, 0.3]";
  text.erase(text.find("\"model.delta\""));  // the last line: the sweep's second axis
  text.replace(text.find(axes), axes.size(), "seed = [1, 2, 3]\n");
  std::ofstream(dir / "case.toml") << text;
  const char* results[3] = {
      R"({"results": {"compare": {"fit": {"c": 0.5, "ok": true}}, "analysis": {"growth_rate": 1.0}}})",
      R"({"results": {"compare": {"fit": {"c": 0.7, "ok": true}}, "analysis": {"growth_rate": 2.0}}})",
      R"({"results": {"compare": {"fit": {"c": 0.9, "ok": false, "message": "no fit, \"too few\" frames"}}}})"};
  for (int p = 0; p < 3; ++p) {
    const fs::path point = dir / "points" / ("000" + std::to_string(p));
    fs::create_directories(point);
    std::ofstream(point / "summary.json") << results[p];
  }
  // A copy beside the points is not a point (it would stand in for point 2).
  fs::create_directories(dir / "points" / "0002.bak");
  std::ofstream(dir / "points" / "0002.bak" / "summary.json") << results[0];
  // An earlier gather into the same folder left per-ensemble files this one does not write.
  fs::create_directories(dir / "out");
  std::ofstream(dir / "out" / "dispersion_3.png") << "old";
  std::ofstream(dir / "out" / "ensemble_growth_2.csv") << "old";
  std::ofstream(dir / "out" / "dispersion_notes.csv") << "a user's";
  REQUIRE(run(std::string(GRANMIX_BINARY) + " gather " + dir.string() + " --quiet -o " +
              (dir / "out").string()) == 0);
  CHECK_FALSE(fs::exists(dir / "out" / "dispersion_3.png"));
  CHECK_FALSE(fs::exists(dir / "out" / "ensemble_growth_2.csv"));
  CHECK(fs::exists(dir / "out" / "dispersion_notes.csv"));
  const std::string csv = slurp(dir / "out" / "sweep.csv");
  CHECK(csv.rfind("point,seed,analysis.growth_rate,compare.fit.c,compare.fit.message,compare.fit.ok\n", 0) == 0);
  // The missing growth rate stays empty; a text with commas and quotes is one quoted cell.
  CHECK(csv.find("\n2,3,,0.9,\"no fit, \"\"too few\"\" frames\",false\n") != std::string::npos);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);  // header and points 0, 1, 2
  const std::string stats = slurp(dir / "out" / "sweep_statistics.csv");
  CHECK(stats.rfind("result,n,mean,std,min,max,true\n", 0) == 0);
  CHECK(stats.find("analysis.growth_rate,2,1.5,0.7071067812,1,2,\n") != std::string::npos);
  CHECK(stats.find("compare.fit.c,3,0.7,0.2,0.5,0.9,\n") != std::string::npos);
  CHECK(stats.find("compare.fit.ok,3,,,,,2\n") != std::string::npos);
  fs::remove_all(dir);
}

// A model-only case takes A from [tray] and may give the frequency in [model.shear]: the DEM's
// "A > 0 needs nu" check does not apply; the [tray] keys are still validated.
TEST_CASE("model-only case: tray A with the frequency in model.shear, tray keys still checked") {
  const std::string text =
      "name = \"m\"\n[tray]\nA = 1.2\n[model]\nt_end = 1.0\n[model.shear]\nprotocol = \"oscillating\"\nnu = "
      "2.0\n";
  const CaseSpec spec = load_case_text(text, "m.toml", ".", {});
  REQUIRE(spec.model);
  CHECK_FALSE(spec.dem);
  CHECK(spec.model->shear(1.0 / 8) == Approx(2 * M_PI * 1.2 * 2).epsilon(1e-12));  // peak at a quarter period
  CHECK_THROWS_WITH(load_case_text(text, "m.toml", ".", {"tray.Ly=-2"}), Catch::Contains("tray.Ly"));
}

TEST_CASE("sweep points are costed by grains x steps, so the densest Fig. 3a point starts first") {
  const CaseSpec spec = load_case(std::string(GRANMIX_SOURCE_DIR) + "/cases/fig3a_phase_diagram.toml", {});
  const std::vector<std::string> dt = {"dem.dt=\"auto\""};
  const double dilute = estimated_point_cost(
      spec, dt, {"seed=1", "species.b.area_fraction=0.1", "species.s.area_fraction=0.1"});
  const double dense = estimated_point_cost(
      spec, dt, {"seed=1", "species.b.area_fraction=0.4", "species.s.area_fraction=0.45"});
  // The runs made 1,944 and 8,432 grains at these points (4.34x); the estimate from the area
  // fractions (mean disk area with the polydispersity) gives 1,945 and 8,426 (ratio off by
  // 0.1 %). 5 %: scheduling needs the order, not the count, and the truncated size distribution
  // of a wider polydispersity shifts the mean area by a few per cent.
  CHECK(dense / dilute == Approx(8432.0 / 1944.0).epsilon(0.05));
  // Steps: dt = 6 us in the file against "auto" (17.25 us) for the same grains.
  const double at_file_dt = estimated_point_cost(
      spec, {}, {"seed=1", "species.b.area_fraction=0.1", "species.s.area_fraction=0.1"});
  CHECK(at_file_dt / dilute == Approx(1.72506e-5 / 6e-6).epsilon(1e-3));
}

TEST_CASE("a sweep of a case with an init file beside it gathers its points, run from elsewhere") {
  // The report folder's case.toml is re-read to gather the points: the init file it names must
  // still be found from there (relative names are kept as absolute paths).
  const fs::path dir = work_dir("init-file");
  std::ofstream(dir / "state.csv") << "species,x,y,vx,vy,radius\nb,5.0,2.0,0,0,0.5\ns,10.0,6.0,0,0,0.5\n";
  std::ofstream(dir / "c.toml") << "name = \"from_file\"\n[tray]\nLx = 24.0\nLy = 8.0\nA = 1.2\nnu = 12.0\n"
                                   "[species.b]\nmass = 1.0\ndiameter = 1.0\nmu = 0.28\narea_fraction = 0.3\n"
                                   "[species.s]\nmass = 0.03\ndiameter = 1.0\nmu = 0.34\narea_fraction = 0.3\n"
                                   "[contact]\nkn = 2.0e5\nrestitution = 0.8\n"
                                   "[dem]\nt_end = 0.01\ninit = \"file\"\ninit_file = \"state.csv\"\n"
                                   "dump_every = 0.005\n[sweep]\nparallel = 1\n[sweep.values]\nseed = [1, 2]\n";
  const std::string exe = GRANMIX_BINARY;
  REQUIRE(run("cd / && " + exe + " run " + (dir / "c.toml").string() + " --quiet -o " + (dir / "out").string()) == 0);
  const std::string csv = slurp(dir / "out" / "sweep.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);  // header and the two seeds
  CHECK(slurp(dir / "out" / "case.toml").find((dir / "state.csv").string()) != std::string::npos);
  REQUIRE(run("cd / && " + exe + " gather " + (dir / "out").string() + " --quiet -o " + (dir / "again").string()) == 0);
  CHECK(slurp(dir / "again" / "sweep.csv") == csv);
  // The same case in another checkout (another absolute path for its init file) is the same
  // sweep: shards run in both gather into one.
  fs::create_directories(dir / "elsewhere");
  fs::copy_file(dir / "c.toml", dir / "elsewhere" / "c.toml");
  fs::copy_file(dir / "state.csv", dir / "elsewhere" / "state.csv");
  REQUIRE(run(exe + " run " + (dir / "c.toml").string() + " --quiet --shard 0/2 -o " + (dir / "s0").string()) == 0);
  REQUIRE(run(exe + " run " + (dir / "elsewhere" / "c.toml").string() + " --quiet --shard 1/2 -o " +
              (dir / "s1").string()) == 0);
  REQUIRE(run(exe + " gather " + (dir / "s0").string() + " " + (dir / "s1").string() + " --quiet -o " +
              (dir / "both").string()) == 0);
  CHECK(slurp(dir / "both" / "sweep.csv") == csv);
  fs::remove_all(dir);
}

TEST_CASE("points run at once: the cores seen, at most what a Slurm task was given") {
  CHECK(points_at_once(8, nullptr) == 8);
  CHECK(points_at_once(64, "4") == 4);  // a site that binds nothing: the task's 4, not the node's 64
  CHECK(points_at_once(2, "4") == 2);   // bound to 2 cores: the binding wins
  CHECK(points_at_once(8, "") == 8);    // empty, malformed or non-positive: ignored
  CHECK(points_at_once(8, "4x") == 8);
  CHECK(points_at_once(8, "0") == 8);
  CHECK(points_at_once(0, nullptr) == 1);
}

TEST_CASE("the seeds of a sweep share one run of a model that does not read the seed") {
  // Three seeds at each of two c: the first seed of each c runs the model, the others copy it,
  // and what they copy is what a run of their own (no sweep) writes, byte for byte.
  const fs::path dir = work_dir("model-share");
  const std::string scene = "name = \"share\"\n[model]\nt_end = 0.5\nmarkers = 32\noutput_every = 0.25\n"
                            "snapshots = [0.0, 0.5]\n[model.shear]\nprotocol = \"constant\"\ndv0 = 1.0\n";
  std::ofstream(dir / "one.toml") << scene;
  std::ofstream(dir / "sweep.toml") << scene
                                    << "[sweep]\nparallel = 1\n[sweep.values]\n\"model.c\" = [0.1, 0.2]\n"
                                       "seed = [1, 2, 3]\n";
  const std::string exe = GRANMIX_BINARY;
  REQUIRE(run(exe + " run " + (dir / "sweep.toml").string() + " --quiet -o " + (dir / "s").string()) == 0);
  REQUIRE(run(exe + " run " + (dir / "one.toml").string() + " --quiet --set seed=3 --set model.c=0.2 -o " +
              (dir / "alone").string()) == 0);
  int copies = 0;
  for (const auto& e : fs::directory_iterator(dir / "s" / "points"))
    copies += e.path().filename().string().rfind("model-", 0) == 0;
  CHECK(copies == 2);  // one per c
  const auto shared = [&](const char* point) {
    return slurp(dir / "s" / "points" / point / "summary.json").find("model_shared_from") != std::string::npos;
  };
  CHECK_FALSE(shared("0000"));
  CHECK(shared("0001"));
  CHECK(shared("0002"));
  CHECK_FALSE(shared("0003"));
  CHECK(shared("0005"));  // c = 0.2, seed 3
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "alone" / "model")) {
    ++files;
    INFO(e.path().filename());
    CHECK(slurp(dir / "s" / "points" / "0005" / "model" / e.path().filename()) == slurp(e.path()));
  }
  CHECK(files >= 3);
  CHECK_FALSE(fs::exists(dir / "s" / "points" / "0005" / "model" / "shared_model.json"));
  // The copied run's record is the run of its own's: its figures, in order, with their captions,
  // and its model results but for the time it took.
  auto copied = nlohmann::json::parse(slurp(dir / "s" / "points" / "0005" / "summary.json"));
  auto own = nlohmann::json::parse(slurp(dir / "alone" / "summary.json"));
  CHECK(copied["figures"] == own["figures"]);
  copied["results"]["model"].erase("wall_s");
  own["results"]["model"].erase("wall_s");
  CHECK(copied["results"]["model"] == own["results"]["model"]);
  // Resumed, the sweep clears its copies (they served the code that made them).
  fs::remove(dir / "s" / "points" / "0004" / "summary.json");
  fs::remove(dir / "s" / "summary.json");
  REQUIRE(run(exe + " run " + (dir / "sweep.toml").string() + " --quiet --resume -o " + (dir / "s").string()) == 0);
  CHECK_FALSE(shared("0004"));  // it ran its model: no copy was left to take
  fs::remove_all(dir);
}
