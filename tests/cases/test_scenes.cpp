// End-to-end: the paper's Fig. 1a scene, shortened to 6 drive periods, 3.14 s (5085 grains, 5e5
// steps, ~1 min), with frames every half period and the growth fitted over [0.25, 3.14] s (the
// first half period moves the light band by ~2 pi A and leaves a jump, not growth), run through
// the program. The interface modulation must grow, with a fitted dominant mode, and the
// report must show every figure it names.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

TEST_CASE("fig1a shortened: the interface modulation grows with a dominant mode, and the report is complete",
          "[scene][slow]") {
  const fs::path out = fs::temp_directory_path() / ("granmix-fig1a-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(GRANMIX_BINARY) + " run " + GRANMIX_SOURCE_DIR +
                          "/cases/fig1a_segregated.toml --quiet --threads 1 -o " + out.string() +
                          " --set dem.t_end=3.1416 --set dem.dump_every=0.2617993877991494 --set dem.dump_early_every=0"
                          " --set 'dem.snapshots=[0,3]' --set 'analysis.window=[0.25,3.1416]'"
                          " --set dem.checkpoint_every=0 --set model.t_end=3 --set 'model.snapshots=[0,3]'"
                          " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  std::ifstream in(out / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  const auto& a = s["results"]["analysis"];
  // A mode was fitted as growing exponentially, and its rate is resolved (more than 3 sigma).
  REQUIRE(a.contains("growth_rate"));
  CHECK(a["dominant_mode"].get<int>() >= 1);
  CHECK(a["growth_rate"].get<double>() > 3 * a["growth_rate_err"].get<double>());
  CHECK(a["growth_rate"].get<double>() > 0.1);  // 1/s: it visibly grows within the 3 s run
  // The comparison fitted c with an error bar.
  CHECK(s["results"]["compare"]["fit"]["ok"].get<bool>());
  CHECK(s["results"]["compare"]["fit"]["c_err"].get<double>() > 0);
  // Every picture report.md embeds exists.
  std::ifstream md(out / "report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  const std::regex image(R"(!\[[^\]]*\]\(([^)]+)\))");
  int figures = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), image); it != std::sregex_iterator(); ++it) {
    ++figures;
    CHECK(fs::exists(out / (*it)[1].str()));
  }
  CHECK(figures >= 10);
  fs::remove_all(out);
}
