// The DEM work-precision ladder: its "auto" rung and its default reference follow
// dem.steps_per_collision, and a rung's restitution error is the step's own.
#include <catch2/catch.hpp>

#include "app/run/dem_work_precision.hpp"
#include "dem_text.hpp"

using namespace granmix;

TEST_CASE("dem_work_precision: the auto rung and its reference at steps_per_collision", "[work_precision]") {
  const DemParams dem = test::parse_dem_text(R"(
[tray]
Lx = 20.0
Ly = 8.0
A = 1.2
nu = 12.0
)" + test::kPaperSpecies + R"(
[dem]
t_end = 0.02
dt = "auto"
steps_per_collision = 100
)");
  DemWorkPrecisionParams wp;
  wp.dts = {0.0};  // "auto" alone: the reference is its step / 4
  const auto rows = dem_work_precision(dem, wp, AnalysisParams{});
  REQUIRE(rows.size() == 2);
  const double tc = min_contact_time(dem);
  CHECK(rows[1].label == "auto");
  CHECK(rows[1].dt == Approx(tc / 100).epsilon(1e-12));
  CHECK(rows[0].dt == Approx(tc / 400).epsilon(1e-12));
  // The step's restitution error is 0.12-0.33 % between 144 and 50 steps a contact
  // (docs/cases-dem.md, the paper's grains): within 0.5 % of the requested 0.8 at 100 and 400
  // steps, and the rung's error is measured against the reference, not against itself.
  for (const auto& row : rows)
    for (double e : row.restitution) CHECK(e == Approx(0.8).epsilon(5e-3));
  CHECK(rows[1].restitution_error > 0);
  CHECK(rows[1].restitution_error < 5e-3);
}
