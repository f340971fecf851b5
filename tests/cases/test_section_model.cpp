// [model] / [model.shear] parsing: defaults from [tray], every protocol, relative table paths and
// InputErrors that carry file and line.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <memory>

#include "app/schema/section_model.hpp"

using namespace granmix;
using Catch::Matchers::Contains;

namespace {
ModelParams parse(const std::string& text, TrayDefaults tray = {1.2, 12.0},
                  const std::string& file = "/tmp/granmix_model_case.toml") {
  toml::table doc = schema::parse_toml_string(text, file);
  schema::Section root(&doc, "", std::make_shared<const std::string>(file));
  return parse_model(root, tray);
}
}  // namespace

TEST_CASE("model defaults and the oscillating protocol from [tray]", "[section_model]") {
  const auto p = parse("[model]\nt_end = 20.0\nperiods = 2\n[model.shear]\nprotocol = \"oscillating\"\n");
  CHECK(p.t_end == 20.0);
  CHECK(p.k == 5.0);
  CHECK(p.box_length() == Approx(2 * 2 * M_PI / 5));
  // U = 2πAν with A = 1.2 cm, ν = 12 Hz; at t = 1/(4ν) the sine peaks.
  CHECK(p.shear(1.0 / 48) == Approx(2 * M_PI * 1.2 * 12).epsilon(1e-12));
  CHECK_FALSE(p.shear_from_dem);
}

TEST_CASE("tray sine_argument = nu t: the model's default drive has frequency nu/2pi Hz, U = 2 pi A nu", "[section_model]") {
  const auto p = parse("[model]\n[model.shear]\nprotocol = \"oscillating\"\n", {1.2, 12.0, true});
  const double U = 2 * M_PI * 1.2 * 12, quarter = 0.25 * 2 * M_PI / 12;  // period 2π/12 s
  CHECK(p.shear(quarter) == Approx(U).epsilon(1e-12));
  CHECK(p.shear(2 * quarter) == Approx(0.0).margin(1e-9 * U));
  // An explicit [model.shear] nu stays in Hz.
  const auto q = parse("[model]\n[model.shear]\nprotocol = \"oscillating\"\nnu = 2.0\n", {1.2, 12.0, true});
  CHECK(q.shear(1.0 / 8) == Approx(2 * M_PI * 1.2 * 2).epsilon(1e-12));
}

TEST_CASE("constant, dem, table and sum protocols", "[section_model]") {
  CHECK(parse("[model]\n[model.shear]\nprotocol = \"constant\"\ndv0 = 711.0\n").shear(3.0) == 711.0);
  const auto d = parse("[model]\n[model.shear]\nprotocol = \"dem\"\n");
  CHECK(d.shear_from_dem);
  CHECK(d.shear_column == "delta_v");

  std::ofstream("/tmp/granmix_model_series.csv") << "t,phi,delta_v\n0,1,0\n2,1,4\n";
  const auto t = parse("[model]\n[model.shear]\nprotocol = \"table\"\ntable = \"granmix_model_series.csv\"\n");
  CHECK(t.shear(1.0) == Approx(2.0));  // relative to the case file's folder (/tmp)

  const auto s = parse(
      "[model]\n[model.shear]\nprotocol = \"sum\"\n"
      "[model.shear.terms.drift]\nprotocol = \"constant\"\ndv0 = 3.0\n"
      "[model.shear.terms.shake]\nprotocol = \"oscillating\"\nU = 2.0\nnu = 1.0\n");
  CHECK(s.shear(0.25) == Approx(5.0));
}

TEST_CASE("model input errors name file, line and key", "[section_model]") {
  CHECK_THROWS_AS(parse("[model]\nk = -1.0\n"), schema::InputError);
  CHECK_THROWS_WITH(parse("[model]\nrtol = 1.5\n"), Contains("model.rtol"));
  CHECK_THROWS_WITH(parse("[model]\nmarkers = 4\n"), Contains("model.markers"));
  CHECK_THROWS_WITH(parse("[model]\nmethod = \"euler\"\n"), Contains("model.method"));
  CHECK_THROWS_WITH(parse("[model]\nt_end = 0.0\n"), Contains("model.t_end"));
  CHECK_THROWS_WITH(parse("[model]\n[model.shear]\nprotocol = \"constant\"\n"), Contains("dv0"));
  CHECK_THROWS_WITH(parse("[model]\n[model.shear]\nprotocol = \"oscillating\"\n", {0, 0}),
                    Contains("nu"));
  CHECK_THROWS_WITH(parse("[model]\nt_end = 1.0\nmarkerz = 3\n"), Contains("markerz"));

  std::ofstream("/tmp/granmix_model_bad.csv") << "t,delta_v\n0,1\n2,2\n1,3\n";
  CHECK_THROWS_WITH(
      parse("[model]\n[model.shear]\nprotocol = \"table\"\ntable = \"granmix_model_bad.csv\"\n"),
      Contains("granmix_model_bad.csv:4") && Contains("model.shear.table"));
  std::ofstream("/tmp/granmix_model_text.csv") << "t,delta_v\n0,1\nx,2\n";
  CHECK_THROWS_WITH(
      parse("[model]\n[model.shear]\nprotocol = \"table\"\ntable = \"granmix_model_text.csv\"\n"),
      Contains("granmix_model_text.csv:3"));
}

TEST_CASE("the shipped model_*.toml cases parse", "[section_model]") {
  for (const char* name : {"model_constant_shear", "model_oscillating", "model_work_precision",
                           "model_extreme_dv", "model_extreme_k", "model_extreme_nu"}) {
    const std::string file = std::string(GRANMIX_SOURCE_DIR) + "/cases/" + name + ".toml";
    toml::table doc = schema::parse_toml_file(file);
    schema::Section root(&doc, "", std::make_shared<const std::string>(file));
    schema::Section tray = root.table("tray");
    const TrayDefaults td{tray.number("A", 0.0), tray.number("nu", 0.0)};
    INFO(name);
    const ModelParams p = parse_model(root, td);
    CHECK(p.t_end > 0);
    CHECK_FALSE(p.shear.empty());
  }
  const std::string wpf = std::string(GRANMIX_SOURCE_DIR) + "/cases/model_work_precision.toml";
  toml::table doc = schema::parse_toml_file(wpf);
  schema::Section root(&doc, "", std::make_shared<const std::string>(wpf));
  CHECK(parse_model(root, {}).wp_methods.size() == 4);
}
