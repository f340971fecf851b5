// [analysis] parsing: defaults, species by name, the fit window as "auto" or [t0, t1], phase
// thresholds, and InputErrors that name the key.
#include <catch2/catch.hpp>
#include <memory>

#include "app/schema/section_analysis.hpp"

using namespace granmix;
using Catch::Matchers::Contains;

namespace {
AnalysisParams parse(const std::string& text, bool heavy_below = true, double Lx = 0.0) {
  const std::string file = "/tmp/granmix_analysis_case.toml";
  toml::table doc = schema::parse_toml_string(text, file);
  schema::Section root(&doc, "", std::make_shared<const std::string>(file));
  return parse_analysis(root, {"b", "s"}, heavy_below, Lx);
}
}  // namespace

TEST_CASE("analysis defaults without an [analysis] table", "[section_analysis]") {
  const auto p = parse("name = \"x\"\n", false);
  CHECK(p.heavy_species == 0);
  CHECK(p.gr_species == 0);
  CHECK_FALSE(p.heavy_below);  // from the caller's default
  CHECK(p.modes == 8);
  CHECK(p.kernel_width == 1.0);
  CHECK(p.cell == 0.5);
  CHECK(p.window == "auto");
  CHECK(p.phase.contrast_min == 0.35);
}

TEST_CASE("analysis keys are read and species are named", "[section_analysis]") {
  const auto p = parse(
      "[analysis]\nheavy = \"s\"\nheavy_below = false\nmodes = 16\nkernel_width = 0.8\n"
      "cell = 0.4\nwindow = [1.5, 6]\nfit_tolerance = 0.2\nfit_min_points = 8\nfit_min_rise = 2\n"
      "gr_r_max = 4.0\ngr_bin = 0.02\ngr_species = \"b\"\ncurve_points = 512\n"
      "contrast_min = 0.5\nsegregation_min = 0.3\nfinal_fraction = 0.2\npsi6_cutoff = 1.25\n"
      "drift_window = 0.5\ndrift_sigmas = 4\ndrift_noise_factor = 2\ndrift_min_frames = 10\n"
      "neighbour_factor = 1.1\ngr_min_prominence = 0.2\n");
  CHECK(p.heavy_species == 1);
  CHECK_FALSE(p.heavy_below);
  CHECK(p.gr_species == 0);
  CHECK(p.modes == 16);
  CHECK(p.kernel_width == 0.8);
  CHECK(p.cell == 0.4);
  CHECK(p.window == "given");
  CHECK(p.t0 == 1.5);
  CHECK(p.t1 == 6.0);
  CHECK(p.fit_tolerance == 0.2);
  CHECK(p.fit_min_points == 8);
  CHECK(p.fit_min_rise == 2.0);
  CHECK(p.gr_r_max == 4.0);
  CHECK(p.gr_bin == 0.02);
  CHECK(p.curve_points == 512);
  CHECK(p.phase.contrast_min == 0.5);
  CHECK(p.phase.segregation_min == 0.3);
  CHECK(p.phase.final_fraction == 0.2);
  CHECK(p.phase.psi6_cutoff == 1.25);
  CHECK(p.phase.drift_window == 0.5);
  CHECK(p.phase.drift_sigmas == 4.0);
  CHECK(p.phase.drift_noise_factor == 2.0);
  CHECK(p.phase.drift_min_frames == 10);
  CHECK(p.phase.neighbour_factor == 1.1);
  CHECK(p.phase.gr_min_prominence == 0.2);
  CHECK(parse("[analysis]\nwindow = \"auto\"\n").window == "auto");
  CHECK(parse("[analysis]\nheavy = \"s\"\n").gr_species == 1);  // g(r) follows heavy by default
}

TEST_CASE("analysis input errors name the key", "[section_analysis]") {
  CHECK_THROWS_WITH(parse("[analysis]\nheavy = \"bb\"\n"), Contains("analysis.heavy"));
  CHECK_THROWS_WITH(parse("[analysis]\nheavy = \"bb\"\n"), Contains("did you mean"));
  CHECK_THROWS_WITH(parse("[analysis]\nmodes = 0\n"), Contains("analysis.modes"));
  CHECK_THROWS_WITH(parse("[analysis]\nkernel_width = -1\n"), Contains("analysis.kernel_width"));
  CHECK_THROWS_WITH(parse("[analysis]\ncell = 5.0\n"), Contains("analysis.cell"));
  CHECK_THROWS_WITH(parse("[analysis]\nwindow = \"manual\"\n"), Contains("analysis.window"));
  CHECK_THROWS_WITH(parse("[analysis]\nwindow = [3.0]\n"), Contains("analysis.window"));
  CHECK_THROWS_WITH(parse("[analysis]\nwindow = [3.0, 1.0]\n"), Contains("analysis.window"));
  CHECK_THROWS_WITH(parse("[analysis]\nwindow = true\n"), Contains("analysis.window"));
  CHECK_THROWS_WITH(parse("[analysis]\ngr_bin = 6.0\n"), Contains("analysis.gr_bin"));
  CHECK_THROWS_WITH(parse("[analysis]\ncontrast_min = 1.5\n"), Contains("analysis.contrast_min"));
  CHECK_THROWS_WITH(parse("[analysis]\nmodez = 3\n"), Contains("modez"));
  CHECK_THROWS_AS(parse("[analysis]\nmodes = 200\ncurve_points = 64\n"), schema::InputError);
}

TEST_CASE("limits that depend on the tray length are checked when it is given", "[section_analysis]") {
  CHECK_NOTHROW(parse("[analysis]\ngr_r_max = 5.0\nmodes = 16\n", true, 320.0));
  CHECK_THROWS_WITH(parse("[analysis]\ngr_r_max = 5.0\n", true, 8.0), Contains("analysis.gr_r_max"));
  // Lx = 20 cm with 0.5 cm cells: 40 columns resolve 20 modes.
  CHECK_NOTHROW(parse("[analysis]\nmodes = 20\ngr_r_max = 4\n", true, 20.0));
  CHECK_THROWS_WITH(parse("[analysis]\nmodes = 21\ngr_r_max = 4\n", true, 20.0), Contains("analysis.modes"));
}
