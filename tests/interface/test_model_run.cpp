// The model run (paper Eq. 1 with remeshing): separatrix bound and area conservation through
// remeshing for constant shear, output files, the marker cap, stiff/extreme cases without NaN,
// and the work-precision ladder.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "continuum/kinematic_field.hpp"
#include "interface/model_run.hpp"
#include "interface/work_precision.hpp"

using namespace granmix;

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
bool has_nonfinite_text(const std::string& s) {
  return s.find("nan") != std::string::npos || s.find("inf") != std::string::npos;
}
}  // namespace

TEST_CASE("constant shear: the interface stays under the separatrix and keeps its area", "[model]") {
  double rel_err[2];
  for (int level = 0; level < 2; ++level) {
    ModelParams p;
    p.shear = ShearProtocol::constant(1.0);
    p.markers = 128;
    p.h_max = 2 * p.box_length() / p.markers / (1 << level);
    p.t_end = 30;
    p.output_every = 0.5;
    p.rtol = 1e-9;
    p.atol = 1e-11;
    p.init = "sine";
    p.init_amplitude = 0.02;
    const double ysep = p.delta * std::acosh(std::exp(2 * p.c / (p.k * 1.0 * p.delta)));
    InterfaceCurve start = initial_curve(p);
    for (double& y : start.Y) y += 0.01;  // an offset, so the area is not trivially zero
    const double a0 = signed_area(start);
    double max_y = 0, max_area_err = 0;
    ModelRunOptions o;
    o.on_snapshot = [&](const InterfaceCurve& c) {
      for (double y : c.Y) max_y = std::max(max_y, y);
      max_area_err = std::max(max_area_err, std::fabs(signed_area(c) - a0));
    };
    for (int i = 0; i <= 30; ++i) p.snapshots.push_back(i);
    const auto r = run_model_from_curve(p, start, o);
    REQUIRE(r.completed);
    INFO("h_max " << p.h_max << ": max Y " << max_y << " separatrix " << ysep << " area drift "
                  << max_area_err);
    CHECK(r.rows.back().markers > 4 * 128);  // the chain stretched and was remeshed many times
    // Spline insertion may overshoot by O(h⁴κ); 1e-3 relative is far above that and far below
    // any escape across the separatrix.
    CHECK(max_y <= ysep * (1 + 1e-3));
    CHECK(max_y >= 0.5 * ysep);  // markers from near X = 0 ride up close to the separatrix
    rel_err[level] = max_area_err / std::fabs(a0);
  }
  // The flow conserves area exactly; the polygon + spline representation loses O(h²) of it as
  // the curls tighten. Halving h_max must cut the loss at least 3× (4× for second order), and
  // the finer mesh keeps the area to 0.3% over 30 s of rolling up.
  CHECK(rel_err[1] <= rel_err[0] / 3);
  CHECK(rel_err[1] <= 3e-3);
}

TEST_CASE("model run writes amplitude.csv and snapshots, finite and with the header", "[model]") {
  const std::string dir = "/tmp/granmix_test_model_out";
  std::filesystem::remove_all(dir);
  ModelParams p;
  p.shear = ShearProtocol::oscillating(2 * M_PI * 1.2 * 2.0, 2.0);
  p.markers = 64;
  p.t_end = 1.0;
  p.output_every = 0.25;
  p.snapshots = {0, 0.5, 1.0};
  int snaps = 0;
  ModelRunOptions o;
  o.out_dir = dir;
  o.on_snapshot = [&](const InterfaceCurve&) { ++snaps; };
  const auto r = run_model(p, o);
  REQUIRE(r.completed);
  CHECK(r.stop_reason.empty());
  CHECK(snaps == 3);
  CHECK(r.rows.size() == 5);  // t = 0, 0.25, 0.5, 0.75, 1
  CHECK(r.rows.back().t == Approx(1.0));
  const std::string amp = slurp(dir + "/amplitude.csv");
  CHECK(amp.rfind("t,amplitude,mode_amplitude,length,markers,steps,rhs_evals,psi_error,remesh_error\n", 0) ==
        0);
  CHECK_FALSE(has_nonfinite_text(amp));
  CHECK(std::filesystem::exists(dir + "/interface_t0.csv"));
  CHECK(std::filesystem::exists(dir + "/interface_t0.5.csv"));
  CHECK(std::filesystem::exists(dir + "/interface_t1.csv"));
  // Small-time growth: mode amplitude ≈ c t at t = 0.25 s (|Δv| t ≪ δ keeps tanh(Y) tiny... the
  // X-drift only reshapes at O(t³)); 5% covers the cubic correction here.
  CHECK(r.rows[1].mode_amplitude == Approx(p.c * 0.25).epsilon(0.05));
  CHECK(snapshot_file_name(0.0001) == "interface_t0.0001.csv");
}

// 50 s of constant shear from 64 markers, a row every second (the chain stretches: markers grow).
namespace {
ModelParams long_constant_shear() {
  ModelParams p;
  p.shear = ShearProtocol::constant(1.0);
  p.markers = 64;
  p.t_end = 50;
  p.output_every = 1;
  return p;
}
}  // namespace

TEST_CASE("the marker cap stops the run with a clear message and keeps the output", "[model]") {
  ModelParams p = long_constant_shear();
  p.max_markers = 80;
  const auto r = run_model(p);
  CHECK_FALSE(r.completed);
  INFO(r.stop_reason);
  CHECK(r.stop_reason.find("max_markers") != std::string::npos);
  CHECK(r.rows.size() >= 2);  // rows up to the stop are kept
  CHECK(r.rows.back().t < 50);
  REQUIRE_FALSE(r.snapshots.empty());
  for (double y : r.snapshots.back().Y) CHECK(std::isfinite(y));
}

// The runner stops a model beside a DEM that failed or was interrupted: should_stop is asked
// between integration stretches, and the run ends there as a stopped one, its output kept.
TEST_CASE("should_stop ends the run early with the output up to there", "[model]") {
  const ModelParams p = long_constant_shear();
  const auto dir = std::filesystem::temp_directory_path() / "granmix_test_model_stop";
  std::filesystem::remove_all(dir);
  ModelRunOptions o;
  o.out_dir = dir.string();
  int asked = 0;
  o.should_stop = [&asked] { return ++asked > 5; };
  const auto r = run_model(p, o);
  CHECK_FALSE(r.completed);
  INFO(r.stop_reason);
  CHECK(r.stop_reason.find("stopped on request") != std::string::npos);
  CHECK(asked == 6);
  REQUIRE(r.rows.size() >= 2);
  CHECK(r.rows.back().t < 10);  // 5 stretches of at most output_every = 1 s
  REQUIRE_FALSE(r.snapshots.empty());
  CHECK(r.snapshots.back().time == Approx(r.rows.back().t));
  // On disk: the rows and the snapshot at t = 0 (the next is at t_end/4), not the stopped state.
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  CHECK(files == std::vector<std::string>{"amplitude.csv", "interface_t0.csv"});
  std::filesystem::remove_all(dir);
  o.should_stop = [] { return false; };
  CHECK(run_model(p, o).completed);
}

TEST_CASE("stiff and extreme cases complete or stop cleanly, never NaN", "[model][extreme]") {
  struct Case {
    const char* name;
    ShearProtocol shear;
    double k, t_end;
  };
  const std::vector<Case> cases = {
      {"dv0 = 1e4", ShearProtocol::constant(1e4), 5, 0.2},
      {"k = 1e3", ShearProtocol::constant(1.0), 1e3, 2.0},
      {"nu = 1e3 Hz, 1e3 periods", ShearProtocol::oscillating(2 * M_PI * 1.2 * 1e3, 1e3), 5, 1.0},
      {"dv0 = 1e4, k = 1e3", ShearProtocol::constant(1e4), 1e3, 0.01},
  };
  for (const auto& cs : cases) {
    for (const std::string method : {"bdf", "adams"}) {
      ModelParams p;
      p.shear = cs.shear;
      p.k = cs.k;
      p.t_end = cs.t_end;
      p.output_every = cs.t_end / 10;
      p.markers = 64;
      p.max_markers = 20000;
      p.method = method;
      p.rtol = 1e-6;
      p.atol = 1e-9 / cs.k;
      const auto r = run_model(p);
      INFO(cs.name << " " << method << ": " << (r.completed ? "completed" : r.stop_reason));
      CHECK((r.completed || !r.stop_reason.empty()));
      CHECK_FALSE(r.rows.empty());
      for (const auto& row : r.rows) {
        CHECK(std::isfinite(row.amplitude));
        CHECK(std::isfinite(row.length));
      }
      for (const auto& c : r.snapshots)
        for (std::size_t i = 0; i < c.size(); ++i) CHECK((std::isfinite(c.X[i]) && std::isfinite(c.Y[i])));
      // Constant shear: the separatrix bound holds in every regime.
      // (where the mesh resolves the separatrix height; coarser meshes cut across the curls).
      const double ysep_k = std::acosh(std::exp(2 * p.c / (p.k * cs.shear(0))));
      if (cs.shear.is_constant() && p.resolved_h_max() < ysep_k / 4) {
        const double dv = cs.shear(0);
        const double ysep = std::acosh(std::exp(2 * p.c / (p.k * dv)));
        for (const auto& c : r.snapshots)
          for (double y : c.Y) CHECK(y <= ysep * (1 + 1e-2));
      }
    }
  }
}

TEST_CASE("a shear too strong for any number of remesh checks stops at once with the reason", "[model][extreme]") {
  // Δv0 = 1e150: the mesh is checked every 0.5 δ / Δv0 = 5e-151 s, 2e150 checks in 1 s. Each
  // is cheap, so no step limit ever stopped the run; it stops before the first, keeping t = 0.
  ModelParams p;
  p.shear = ShearProtocol::constant(1e150);
  p.t_end = 1.0;
  p.markers = 64;
  const auto r = run_model(p);
  CHECK_FALSE(r.completed);
  CHECK(r.stop_reason.find("remesh checks") != std::string::npos);
  REQUIRE_FALSE(r.rows.empty());
  for (const auto& row : r.rows) CHECK(std::isfinite(row.amplitude));
}

TEST_CASE("work-precision: error falls with rtol, psi reference for constant shear",
          "[model][work_precision]") {
  ModelParams p;
  p.shear = ShearProtocol::constant(1.0);
  p.markers = 32;
  p.t_end = 5;
  const auto rows = work_precision(p, {"bdf", "adams", "rk8pd", "msbdf"}, {1e-5, 1e-9});
  REQUIRE(rows.size() == 8);
  for (std::size_t i = 0; i < rows.size(); i += 2) {
    INFO(rows[i].method << ": " << rows[i].error << " -> " << rows[i + 1].error);
    CHECK(rows[i].error_kind == "psi");
    CHECK(rows[i].error >= 0);
    CHECK(rows[i + 1].error < rows[i].error);
    CHECK(rows[i + 1].steps > rows[i].steps);  // tighter tolerance costs steps
  }
  ModelParams q = p;
  q.shear = ShearProtocol::oscillating(6.0, 1.0);
  const auto osc = work_precision(q, {"bdf", "rk8pd"}, {1e-4, 1e-8});
  for (const auto& r : osc) CHECK(r.error_kind == "reference");
  CHECK(osc[1].error < osc[0].error);
  const std::string path = "/tmp/granmix_test_wp.csv";
  write_work_precision_csv(osc, path);
  CHECK(slurp(path).rfind("method,rtol,steps,rhs_evals,wall_s,error", 0) == 0);
}
