// End-to-end analysis of synthetic runs: frames whose interface grows as a e^{sigma t} sin(k_m x)
// and saturates, and model curves given as (t, x, h) arrays.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "analysis/analyze_run.hpp"
#include "analysis/synthetic_configs.hpp"

using namespace granmix;
namespace fs = std::filesystem;
namespace {
constexpr double kPi = 3.14159265358979323846;

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}
}  // namespace

TEST_CASE("analyze_frames: growing interface, files and dominant mode", "[analyze_run]") {
  const double Lx = 64.0, Ly = 16.0, D = 1.0, sigma = 0.8;
  const int m = 3;
  const auto pts = testing::hex_lattice(Lx, Ly, D, 0.1, 12);
  std::vector<Configuration> frames;
  for (int f = 0; f <= 40; ++f) {
    const double t = 0.25 * f;  // a = 0.05 e^{0.8 t} reaches the plateau 4 cm at t = 5.5
    const double a = std::min(4.0, 0.05 * std::exp(sigma * t));
    frames.push_back(testing::make_config(
        pts, Lx, Ly, D, [&](double x, double y) { return y < 8.0 + a * std::sin(2 * kPi * m * x / Lx); }, t));
  }
  AnalysisParams p;
  p.modes = 6;
  p.fit_tolerance = 0.1;
  const fs::path dir = fs::temp_directory_path() / "granmix_test_analysis";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto r = analyze_frames(frames, p, dir.string());
  REQUIRE(r.times.size() == frames.size());
  REQUIRE(r.fits.size() == 6);
  CHECK(r.dominant_mode == m);
  CHECK(r.final_largest_mode == m);
  CHECK(r.dominant_wavelength == Approx(Lx / m));
  const GrowthFit& g = r.fits[m - 1];
  REQUIRE(g.ok);
  // The measured h is a grain-resolution staircase (error ~0.1 cm), so amplitudes below ~0.3 cm
  // sit on a floor; above it the growth is clean: 5 % on sigma.
  CHECK(g.sigma == Approx(sigma).epsilon(0.05));
  CHECK(g.t_end <= 5.5 + 0.25);  // the plateau is not in the window
  // The final amplitude is the imposed 4 cm within a grain's fraction.
  CHECK(r.amplitudes.back()[m - 1] == Approx(4.0).margin(0.5));
  CHECK(r.has_phase);
  CHECK_FALSE(r.phase.label.empty());
  // The flat start has the same composition in every column: no stripes, no wavelength.
  CHECK(r.stripes.front().contrast == 0.0);
  CHECK_FALSE(r.stripes.front().ok);

  // The logistic description of the dominant mode sees the 4 cm plateau.
  REQUIRE(r.logistic.size() == 6);
  REQUIRE(r.logistic[m - 1].ok);
  CHECK(r.logistic[m - 1].K == Approx(4.0).margin(0.5));
  for (const char* name : {"modes.csv", "growth.csv", "stripes.csv", "spectrum_final.csv", "gr.csv",
                           "interface_final.csv", "growth_models.csv"})
    CHECK(fs::exists(dir / name));
  const auto modes = lines((dir / "modes.csv").string());
  CHECK(modes.front() == "t,m1,m2,m3,m4,m5,m6");
  CHECK(modes.size() == frames.size() + 1);
  const auto growth = lines((dir / "growth.csv").string());
  CHECK(growth.front() == "mode,k,sigma,sigma_err,r2,t_begin,t_end,points,ok");
  CHECK(growth.size() == 7);
  for (const auto& name :
       {"modes.csv", "growth.csv", "stripes.csv", "spectrum_final.csv", "gr.csv", "growth_models.csv"})
    for (const auto& l : lines((dir / name).string())) {
      CHECK(l.find("nan") == std::string::npos);
      CHECK(l.find("inf") == std::string::npos);
    }
  fs::remove_all(dir);
}

TEST_CASE("analyze_frames on stripes: wavelength, spectrum and phase", "[analyze_run]") {
  const double Lx = 64.0, Ly = 16.0, D = 1.0, lambda = 16.0;
  std::vector<Configuration> frames;  // a fresh packing per frame: the grains move (not glassy)
  for (int f = 0; f < 3; ++f)
    frames.push_back(testing::make_config(
        testing::rsa_gas(Lx, Ly, D, 0.45, 17 + f), Lx, Ly, D,
        [&](double x, double) { return std::fmod(x, lambda) < 0.5 * lambda; }, f));
  AnalysisParams p;
  const auto r = analyze_frames(frames, p, "");
  REQUIRE(r.stripes.back().ok);
  CHECK(std::abs(r.stripes.back().lambda_peak - lambda) <= p.cell);
  CHECK(r.stripes.back().contrast > 0.7);
  REQUIRE(!r.spectrum_S.empty());
  const auto peak = std::max_element(r.spectrum_S.begin(), r.spectrum_S.end()) - r.spectrum_S.begin();
  CHECK(r.spectrum_k[peak] == Approx(2 * kPi / lambda));
  CHECK(r.phase.label == "stripes-fluid");
  CHECK(r.gr_r.size() == 100);  // 5 cm / 0.05 cm
}

TEST_CASE("analyze_frames rejects more modes than the grid resolves", "[analyze_run]") {
  const double Lx = 8.0, Ly = 8.0;
  auto c = testing::make_config(testing::hex_lattice(Lx, Ly, 1.0, 0.0, 1), Lx, Ly, 1.0,
                                [](double, double y) { return y < 4; });
  AnalysisParams p;
  p.modes = 20;  // 16 columns resolve 8 modes
  p.gr_r_max = 3.0;
  CHECK_THROWS_AS(analyze_frames({c}, p, ""), std::invalid_argument);
}

TEST_CASE("analyze_curves fits model interfaces given as arrays", "[analyze_run]") {
  const double L = 2 * kPi / 5.0 * 4;  // four wavelengths of k_X = 5 (the paper's model)
  std::vector<double> t;
  std::vector<std::vector<double>> xs, hs;
  for (int s = 0; s <= 50; ++s) {
    t.push_back(0.1 * s);
    std::vector<double> x, h;
    for (int i = 0; i < 300; ++i) {  // non-uniform markers
      const double u = (i + 0.3 * std::sin(i)) * L / 300;
      x.push_back(u);
      h.push_back(1e-3 * std::exp(1.2 * t.back()) * std::cos(2 * kPi * 4 * u / L));
    }
    xs.push_back(x);
    hs.push_back(h);
  }
  AnalysisParams p;
  p.modes = 8;
  const auto r = analyze_curves(t, xs, hs, L, p, "");
  CHECK(r.dominant_mode == 4);
  REQUIRE(r.fits[3].ok);
  // Linear interpolation of 75 markers per wavelength scales every curve by the same factor,
  // so the rate is exact up to rounding.
  CHECK(r.fits[3].sigma == Approx(1.2).epsilon(1e-6));
  CHECK(r.fits[3].t_begin == Approx(0.0));
  CHECK(r.fits[3].t_end == Approx(5.0));
}

// The analysis indexes species (heavy, gr_species) in the case's order; a frame that numbers them
// otherwise (frames read in order of first appearance, say) would have the light grains analysed
// as heavy. With the case's order given, such a frame is refused, naming both orders.
TEST_CASE("analyze_frames refuses frames whose species order is not the case's", "[analyze_run]") {
  const double Lx = 16.0, Ly = 8.0;
  Configuration c = testing::make_config(testing::hex_lattice(Lx, Ly, 1.0, 0.0, 1), Lx, Ly, 1.0,
                                         [](double, double y) { return y < 4; });
  REQUIRE(c.species_names.size() == 2);
  AnalysisParams p;
  p.modes = 2;
  p.gr_r_max = 3.0;
  p.species_names = c.species_names;
  CHECK_NOTHROW(analyze_frames({c}, p, ""));
  std::swap(p.species_names[0], p.species_names[1]);
  CHECK_THROWS_WITH(analyze_frames({c}, p, ""),
                    Catch::Contains("(" + c.species_names[0] + ", " + c.species_names[1] + ")") &&
                        Catch::Contains("case's species order"));
}
