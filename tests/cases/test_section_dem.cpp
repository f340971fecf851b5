// [tray]/[species]/[contact]/[dem] -> DemParams: defaults, pair restitution, and refusals that name
// the key (dt above t_c,min/10, φ > 0.85, both area_fraction and count, A > 0 with ν = 0).
#include <catch2/catch.hpp>

#include "app/schema/section_dem.hpp"
#include "dem_text.hpp"

using namespace granmix;

namespace {
DemParams parse(const std::string& text) { return test::parse_dem_text(text); }
const std::string kBase = R"(
seed = 3
[tray]
Lx = 320.0
Ly = 16.0
A = 1.2
nu = 12.0
)" + test::kPaperSpecies + R"(
[contact]
kn = 2.0e5
restitution = 0.8
)";
}  // namespace

TEST_CASE("parse_dem reads the Fig. 1a case", "[section_dem]") {
  const DemParams p = parse(kBase + "[dem]\nt_end = 2.0\ndt = 6e-6\nband_order = [\"s\", \"b\"]\n");
  CHECK(p.seed == 3);
  REQUIRE(p.species.size() == 2);
  CHECK(p.species[1].name == "s");
  CHECK(p.species[1].mass == 0.03);
  CHECK(p.tray.A == 1.2);
  CHECK(p.dt == 6e-6);
  CHECK_FALSE(p.dt_auto);
  CHECK(p.band_order == std::vector<std::string>{"s", "b"});
  CHECK(p.noise_gamma == 0.2);
  CHECK(p.noise == NoiseDistribution::uniform);
  CHECK(p.contact.restitution == std::vector<double>(4, 0.8));
}

TEST_CASE("parse_dem: tray.sine_argument and dem.init_max_overlap", "[section_dem]") {
  CHECK_FALSE(parse(kBase).tray.angular_nu);
  CHECK(parse(kBase).init_max_overlap == 0.01);
  std::string lit = kBase;
  lit.replace(lit.find("nu = 12.0"), 9, "nu = 12.0\nsine_argument = \"nu t\"");
  const DemParams p = parse(lit + "[dem]\ninit_max_overlap = 0.05\n");
  CHECK(p.tray.angular_nu);
  CHECK(p.tray.omega() == 12.0);
  CHECK(p.tray.peak_speed() == Approx(2 * M_PI * 1.2 * 12));
  CHECK(p.init_max_overlap == 0.05);
  std::string bad = kBase;
  bad.replace(bad.find("nu = 12.0"), 9, "nu = 12.0\nsine_argument = \"nu\"");
  CHECK_THROWS_WITH(parse(bad), Catch::Contains("tray.sine_argument") && Catch::Contains("\"nu t\""));
  CHECK_THROWS_WITH(parse(kBase + "[dem]\ninit_max_overlap = 0.5\n"), Catch::Contains("dem.init_max_overlap"));
  CHECK_THROWS_WITH(parse(kBase + "[dem]\ndump_early_every = 0.5\n"), Catch::Contains("dem.dump_early_until"));
  const DemParams e = parse(kBase + "[dem]\ndump_early_every = 0.5\ndump_early_until = 20.0\n");
  CHECK(e.dump_early_every == 0.5);
  CHECK(e.dump_early_until == 20.0);
}

// tray.g reaches the DEM's tilt force (it used to be accepted and ignored), and is checked.
TEST_CASE("parse_dem: tray.g sets gravity for the tilt, and is range-checked", "[section_dem]") {
  CHECK(parse(kBase).tray.g == 981);
  std::string moon = kBase;
  moon.replace(moon.find("nu = 12.0"), 9, "nu = 12.0\ntheta = 12.0\ng = 162.0");
  const DemParams p = parse(moon);
  CHECK(p.tray.g == 162.0);
  CHECK(p.tray.theta_deg == 12.0);
  std::string bad = kBase;
  bad.replace(bad.find("nu = 12.0"), 9, "nu = 12.0\ng = -1.0");
  CHECK_THROWS_WITH(parse(bad), Catch::Contains("tray.g") && Catch::Contains("> 0"));
}

TEST_CASE("parse_dem: dt auto and pair restitution", "[section_dem]") {
  const DemParams p = parse(kBase + "[contact.restitution_pairs]\n\"b-s\" = 0.9\n[dem]\ndt = \"auto\"\n");
  CHECK(p.dt_auto);
  CHECK(resolved_dt(p) == Approx(min_contact_time(p) / 50));
  CHECK(p.contact.restitution[1] == 0.9);
  CHECK(p.contact.restitution[2] == 0.9);
  CHECK(p.contact.restitution[0] == 0.8);
}

// steps_per_collision sets dt = "auto"'s divisor; below 10 steps per contact (the limit an explicit
// dt has) and beside an explicit dt it is refused, naming the key.
TEST_CASE("parse_dem: steps_per_collision sets the automatic step", "[section_dem]") {
  const DemParams p = parse(kBase + "[dem]\ndt = \"auto\"\nsteps_per_collision = 20\n");
  CHECK(p.steps_per_collision == 20);
  CHECK(resolved_dt(p) == Approx(min_contact_time(p) / 20).epsilon(1e-14));
  CHECK(resolved_dt(parse(kBase + "[dem]\ndt = \"auto\"\n")) == Approx(resolved_dt(p) / 2.5).epsilon(1e-14));
  CHECK_THROWS_WITH(parse(kBase + "[dem]\ndt = \"auto\"\nsteps_per_collision = 8\n"),
                    Catch::Contains("dem.steps_per_collision") && Catch::Contains("10"));
  CHECK_THROWS_WITH(parse(kBase + "[dem]\ndt = 6e-6\nsteps_per_collision = 20\n"),
                    Catch::Contains("dem.steps_per_collision") && Catch::Contains("\"auto\" only"));
}

// The skin defaults to "auto": 0.02 D at the paper's dt = 6 μs, ∝ dt above it, at most 0.1 D.
TEST_CASE("parse_dem: skin auto grows with dt, an explicit skin is kept", "[section_dem]") {
  const DemParams paper = parse(kBase);
  CHECK(paper.skin == 0);  // auto
  CHECK(resolved_skin(paper) == Approx(0.02));
  const DemParams automatic = parse(kBase + "[dem]\ndt = \"auto\"\n");
  CHECK(resolved_skin(automatic) == Approx(0.02 * resolved_dt(automatic) / 6e-6));
  CHECK(resolved_skin(automatic) > 0.05);  // dt auto = 17 μs for the paper's grains
  const DemParams small = parse(kBase + "[dem]\ndt = 2e-6\n");
  CHECK(resolved_skin(small) == Approx(0.02));  // never below 0.02
  const DemParams large = parse(kBase + "[dem]\ndt = 8e-5\n");
  CHECK(resolved_skin(large) == Approx(0.1));  // capped
  CHECK(parse(kBase + "[dem]\nskin = 0.3\n").skin == 0.3);
  CHECK(parse(kBase + "[dem]\nskin = \"auto\"\ndt = \"auto\"\n").skin == 0);
  CHECK_THROWS_WITH(parse(kBase + "[dem]\nskin = 0.0\n"), Catch::Contains("dem.skin"));
  CHECK_THROWS_WITH(parse(kBase + "[dem]\nskin = \"wide\"\n"), Catch::Contains("dem.skin") && Catch::Contains("auto"));
}

// The outer list's skin: "auto" = skin + 0.25 D; an explicit one is kept, and one below the skin
// is refused with the key and the skin named.
TEST_CASE("parse_dem: outer_skin auto is the skin + 0.25, an explicit one must reach the skin", "[section_dem]") {
  const DemParams paper = parse(kBase);
  CHECK(paper.outer_skin == 0);  // auto
  CHECK(resolved_outer_skin(paper) == Approx(resolved_skin(paper) + 0.25));
  const DemParams automatic = parse(kBase + "[dem]\ndt = \"auto\"\n");
  CHECK(resolved_outer_skin(automatic) == Approx(resolved_skin(automatic) + 0.25));
  CHECK(parse(kBase + "[dem]\nouter_skin = 0.5\n").outer_skin == 0.5);
  CHECK(resolved_outer_skin(parse(kBase + "[dem]\nouter_skin = 0.02\n")) == Approx(0.02));  // = skin: one level
  CHECK_THROWS_WITH(parse(kBase + "[dem]\nskin = 0.1\nouter_skin = 0.05\n"),
                    Catch::Contains("dem.outer_skin") && Catch::Contains("at least the skin"));
  CHECK_THROWS_WITH(parse(kBase + "[dem]\nouter_skin = 3.0\n"), Catch::Contains("dem.outer_skin"));
}

TEST_CASE("parse_dem refuses bad input with the key named", "[section_dem]") {
  CHECK_THROWS_WITH(parse(kBase + "[dem]\ndt = 1e-4\n"), Catch::Contains("dem.dt") && Catch::Contains("t_c,min/10"));
  std::string too_dense = kBase;
  too_dense.replace(too_dense.find("0.41"), 4, "0.55");
  CHECK_THROWS_WITH(parse(too_dense), Catch::Contains("0.85"));
  std::string both = kBase;
  both.replace(both.find("area_fraction = 0.41"), 20, "area_fraction = 0.41\ncount = 10");
  CHECK_THROWS_AS(parse(both), schema::InputError);
  std::string no_nu = kBase;
  no_nu.replace(no_nu.find("nu = 12.0"), 9, "nu = 0.0");
  CHECK_THROWS_WITH(parse(no_nu), Catch::Contains("tray.nu"));
  CHECK_THROWS_AS(parse(kBase + "[dem]\ninit = \"file\"\ninit_file = \"/nonexistent.csv\"\n"), schema::InputError);
  CHECK_THROWS_AS(parse(kBase + "[dem]\ntypo_key = 1\n"), schema::InputError);
  CHECK_THROWS_AS(parse("[tray]\nLx = 10.0\n"), schema::InputError);
}
