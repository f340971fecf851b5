// granmix analyze: a stored run or sweep analysed again from its frames gives the same files when
// nothing changed, new labels when a criterion changed, and refuses keys outside [analysis].
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "program.hpp"

namespace fs = std::filesystem;
using granmix::test::run;
using granmix::test::slurp;

namespace {
// Two seeds of a small dilute tray (its grains move several diameters: not glassy), 2 s, a frame
// every 0.25 s: a few seconds on one core.
const char* kCase = R"(name = "reanalysis_test"
[tray]
Lx = 24.0
Ly = 8.0
A = 1.2
nu = 12.0
sine_argument = "nu t"
[species.b]
mass = 1.0
diameter = 1.0
mu = 0.28
area_fraction = 0.15
[species.s]
mass = 0.03
diameter = 1.0
mu = 0.34
area_fraction = 0.15
[dem]
t_end = 2.0
dt = "auto"
init = "mixed"
dump_every = 0.25
[analysis]
heavy = "b"
modes = 4
gr_r_max = 4.0
[sweep]
parallel = 2
[sweep.values]
seed = [1, 2]
)";

std::map<std::string, std::string> analysis_files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (e.is_regular_file() && e.path().extension() == ".csv" && rel.find("dem/") == std::string::npos)
      out[rel] = slurp(e.path());
  }
  return out;
}
}  // namespace

TEST_CASE("granmix analyze reproduces a stored sweep's files, and relabels it when a criterion changes") {
  granmix::test::ScratchDir dir("reanalysis");
  std::ofstream(dir / "case.toml") << kCase;
  const std::string exe = GRANMIX_BINARY, sweep = (dir / "sweep").string();
  REQUIRE(run(exe + " run " + (dir / "case.toml").string() + " --quiet -o " + sweep).code == 0);
  const auto before = analysis_files(sweep);
  REQUIRE(before.count("points/0000/analysis/wavelength.csv"));
  REQUIRE(before.count("ensembles.csv"));

  // Nothing changed: every analysis CSV and the sweep tables come back byte for byte.
  const auto same = run(exe + " analyze " + sweep + " --quiet");
  REQUIRE(same.code == 0);
  CHECK(analysis_files(sweep) == before);

  // A key outside [analysis] is refused (exit 2) and nothing is touched.
  const auto summary_before = slurp(fs::path(sweep) / "points/0000/summary.json");
  const auto bad = run(exe + " analyze " + sweep + " --set dem.t_end=1");
  CHECK(bad.code == 2);
  CHECK(bad.output.find("only [analysis] keys") != std::string::npos);
  CHECK(slurp(fs::path(sweep) / "points/0000/summary.json") == summary_before);
  CHECK(run(exe + " analyze " + dir.string()).code == 2);  // not a run folder

  // A criterion changed: a blocked threshold of 1000 diameters makes every point glassy.
  REQUIRE(run(exe + " analyze " + sweep + " --quiet --set analysis.blocked_displacement=1000").code == 0);
  for (const char* p : {"points/0000", "points/0001"}) {
    const auto s = nlohmann::json::parse(slurp(fs::path(sweep) / p / "summary.json"));
    CHECK(s["results"]["analysis"]["phase"] == "glassy");
    CHECK(s["parameters"]["analysis"]["blocked_displacement"] == 1000);
    CHECK(s["reanalysis"]["overrides"][0] == "analysis.blocked_displacement=1000");
  }
  const std::string ensembles = slurp(fs::path(sweep) / "ensembles.csv");
  CHECK(ensembles.find(",glassy,1") != std::string::npos);  // both seeds agree
  CHECK(ensembles != before.at("ensembles.csv"));
  // One run folder on its own, back to the case's own keys.
  REQUIRE(run(exe + " analyze " + sweep + "/points/0000 --quiet").code == 0);
  CHECK(slurp(fs::path(sweep) / "points/0000/analysis/stripes.csv") ==
        before.at("points/0000/analysis/stripes.csv"));
  const auto s = nlohmann::json::parse(slurp(fs::path(sweep) / "points/0000/summary.json"));
  CHECK(s["results"]["analysis"]["phase"] != "glassy");
  CHECK(slurp(fs::path(sweep) / "points/0000/report.md").find("analysis/gr.png") != std::string::npos);

  // A run whose summary.json keeps no figure list: the figures are read back from report.md.
  const fs::path point = fs::path(sweep) / "points/0001";
  auto stored = nlohmann::json::parse(slurp(point / "summary.json"));
  REQUIRE(stored.contains("figures"));
  const auto figures = stored["figures"];
  stored.erase("figures");
  std::ofstream(point / "summary.json") << stored.dump(2);
  REQUIRE(run(exe + " analyze " + point.string() + " --quiet").code == 0);
  const auto again = nlohmann::json::parse(slurp(point / "summary.json"));
  CHECK(again["figures"] == figures);  // the same figures, in the same order

  // A frame with a NaN position is bad input (exit 2, file and line), and the run is untouched.
  const fs::path broken = dir / "broken";
  fs::copy(point, broken, fs::copy_options::recursive);
  std::string frames = slurp(broken / "dem/frames.xyz");
  const std::size_t grain = frames.find('\n', frames.find("Properties=")) + 1;  // the first grain's line
  const std::size_t x = frames.find(' ', grain) + 1;
  frames.replace(x, frames.find(' ', x) - x, "nan");
  std::ofstream(broken / "dem/frames.xyz") << frames;
  const auto summary = slurp(broken / "summary.json");
  const auto nan_run = run(exe + " analyze " + broken.string() + " --quiet");
  CHECK(nan_run.code == 2);
  CHECK(nan_run.output.find("frames.xyz:3: position, velocity and radius must be finite") != std::string::npos);
  CHECK(slurp(broken / "summary.json") == summary);
}
