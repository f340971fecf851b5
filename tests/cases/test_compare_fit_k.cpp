// compare.fit = ["c", "k"] on a short quickstart: the fitted runs are the model at the scanned
// mode m', started from the interface aligned to m' and scored on the DEM's |h_m'|, whatever
// mode the comparison chose for its prediction.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/csv_line.hpp"
#include "program.hpp"

namespace fs = std::filesystem;
using granmix::test::run;
using granmix::test::slurp;

TEST_CASE("a fitted k runs and scores the model at the scanned mode") {
  granmix::test::ScratchDir dir("compare_fit_k");
  const std::string out = (dir.path / "run").string();
  const auto r = run(std::string(GRANMIX_BINARY) + " run " + GRANMIX_SOURCE_DIR +
                     "/cases/quickstart.toml --quiet --threads 1 -o " + out +
                     " --set dem.t_end=2.5 --set 'dem.snapshots=[0,2.5]' --set 'analysis.window=[0.5,2.5]'"
                     " --set model.t_end=2 --set 'model.snapshots=[0,2]' --set 'compare.fit=[\"c\",\"k\"]'");
  INFO(r.output);
  REQUIRE(r.code == 0);
  const auto compare = nlohmann::json::parse(slurp(fs::path(out) / "summary.json"))["results"]["compare"];
  REQUIRE(compare["fit"]["ok"].get<bool>());
  const int m = compare["mode"].get<int>(), k_mode = compare["fit"]["k_mode"].get<int>();
  CHECK(std::abs(k_mode - m) <= 3);
  // This run is deterministic (one thread): the scan picks m' = 8 against m = 6, so the test
  // sees a fitted mode other than the compared one, where the two could be confused.
  REQUIRE(k_mode != m);
  const auto csv = granmix::read_csv_columns((fs::path(out) / "compare/amplitudes.csv").string());
  const std::string dem_column = k_mode == m ? "dem_mode_amplitude" : "dem_mode_" + std::to_string(k_mode) + "_amplitude";
  REQUIRE(csv.count(dem_column));
  for (const char* name : {"fitted_measured", "fitted_prescribed"}) {
    INFO(name);
    const auto& v = compare[name];
    REQUIRE(v["ok"].get<bool>());
    CHECK(v["mode"].get<int>() == k_mode);
    // Its RMS is against the DEM's |h_m'| (the table's 6 digits: 1e-4 relative).
    const auto& model = csv.at(std::string("model_") + name + "_mode_amplitude");
    const auto& dem = csv.at(dem_column);
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < dem.size(); ++i)
      if (std::isfinite(model[i])) {
        sum += (dem[i] - model[i]) * (dem[i] - model[i]);
        ++n;
      }
    REQUIRE(n >= 3);
    CHECK(std::sqrt(sum / n) == Approx(v["rms_cm"].get<double>()).epsilon(1e-4));
    // The same interface at the start: the model's |h_m'| there is the DEM's, up to the model
    // chain's resampling of the DEM's columns (0.9 % here; 5 % leaves room for another m').
    CHECK(model.front() == Approx(dem.front()).epsilon(0.05));
  }
}
