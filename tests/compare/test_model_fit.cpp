// The model fit and the mode scan on synthetic data from the model itself, with a known c and k.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "analysis/spectrum.hpp"
#include "compare/alignment.hpp"
#include "compare/model_fit.hpp"
#include "interface/interface_curve.hpp"

using namespace granmix;

TEST_CASE("the model fit recovers a known c from synthetic amplitude data") {
  ModelParams mp;
  mp.shear = ShearProtocol::constant(1.0);  // cm/s
  mp.k = 5.0;
  mp.delta = 1.0;
  mp.periods = 1;
  mp.rtol = 1e-9;
  mp.atol = 1e-11;
  InterfaceCurve initial;
  initial.L = 2 * M_PI / mp.k;
  initial.time = 0.0;
  for (int i = 0; i < 64; ++i) {
    initial.X.push_back(initial.L * i / 64.0);
    initial.Y.push_back(0.02 * std::sin(mp.k * initial.X.back() + 0.3));
  }
  mp.L = initial.L;
  std::vector<double> times;
  for (int i = 0; i <= 10; ++i) times.push_back(0.2 * i);
  AnalysisParams ap;
  ModelParams truth = mp;
  truth.c = 0.17;  // cm/s
  const ModelCurves data = model_curves(truth, initial, times, 1, ap);
  REQUIRE(data.ok);
  REQUIRE(data.total.a.size() == times.size());
  mp.c = 0.1;  // start away from the truth
  const ParameterFit fit = fit_model(mp, initial, times, data.total.a, true, false, 1, ap);
  REQUIRE(fit.ok);
  // The data are the model itself at rtol 1e-9 (fit runs at 1e-9 too): c is recovered to ~1e-6;
  // 1e-4 leaves room for the finite-difference Jacobian's convergence tolerance.
  CHECK(fit.values[0] == Approx(0.17).epsilon(1e-4));
}

// k is a mode of the periodic box: synthetic data from the model with k = 2π·3/L and c = 0.17
// (initial interface a mix of modes 2 and 3, so that k changes the shape of the growth, not only
// its rate). The scan over m = 1 … 5 with c fitted at each must pick m = 3 and recover c; every
// other mode leaves a residual well above the one at the truth.
TEST_CASE("the mode scan recovers a known k = 2 pi m / L and c from synthetic amplitude data") {
  ModelParams mp;
  mp.shear = ShearProtocol::constant(1.0);  // cm/s
  mp.delta = 1.0;
  mp.periods = 1;
  mp.rtol = 1e-9;
  mp.atol = 1e-11;
  InterfaceCurve initial;
  initial.L = 4 * M_PI;  // cm
  initial.time = 0.0;
  for (int i = 0; i < 128; ++i) {
    const double X = initial.L * i / 128.0;
    initial.X.push_back(X);
    initial.Y.push_back(0.02 * std::sin(2 * 2 * M_PI * X / initial.L) +
                        0.01 * std::sin(3 * 2 * M_PI * X / initial.L + 0.4));
  }
  mp.L = initial.L;
  std::vector<double> times;
  for (int i = 0; i <= 12; ++i) times.push_back(0.25 * i);
  AnalysisParams ap;
  ModelParams truth = mp;
  truth.c = 0.17;
  truth.k = 2 * M_PI * 3 / initial.L;
  // The scan starts each mode from the interface aligned to it; the data, made at m = 3, too.
  const ModelCurves data = model_curves(truth, aligned_initial(initial, 3), times, 3, ap);
  REQUIRE(data.ok);
  mp.c = 0.1;
  const ModeScan scan = scan_model_mode(mp, initial, times, data.total.a, true, false, 1, 5, ap);
  REQUIRE(scan.modes.size() == 5);
  CHECK(scan.best_mode == 3);
  REQUIRE(scan.best.ok);
  CHECK(scan.best.values[0] == Approx(0.17).epsilon(1e-4));
  for (std::size_t q = 0; q < scan.modes.size(); ++q) {
    INFO("mode " << scan.modes[q] << " rms " << scan.rms[q]);
    // Measured: the truth leaves 8e-12 cm (integrator noise at rtol 1e-9), the nearest wrong modes
    // 3.6e-3 cm. The bound 1e-6 cm (1e-4 of the 0.02 cm initial amplitude) sits far between both.
    if (scan.modes[q] != 3) CHECK((!std::isfinite(scan.rms[q]) || scan.rms[q] > 100 * scan.best.rms + 1e-6));
  }
}

namespace {

// The DEM-like scene of the quickstart case: an 80 cm box, mode m = 6, the half-jump of its tray
// (27 cm/s, period 0.52 s) tabulated every 5 ms with 3 cm/s noise as a measured Δv(t) is, δ = 1
// cm, a rough initial interface (0.04 cm per grid point, as a coarse-grained DEM interface) whose
// mode 6 is in phase with sin(kX) (as the comparison aligns it), and the comparison's integrator
// tolerance. The roughness under the strong shear makes the model remesh often: its |h_m| is then
// a noisy function of c on small scales, which stalled the fit at its start.
struct OscillatingScene {
  ModelParams mp;
  InterfaceCurve initial;
  std::vector<double> times;
  int m = 6;
  OscillatingScene() {
    initial.L = 80.0;  // cm
    initial.time = 0.0;
    const double k = 2 * M_PI * m / initial.L;
    for (int i = 0; i < 160; ++i) {
      const double X = initial.L * i / 160.0;
      initial.X.push_back(X);
      initial.Y.push_back(0.01 * std::sin(k * X) + 0.02 * std::cos(2 * M_PI * 3 * X / initial.L + 1.0) +
                          0.015 * std::sin(2 * M_PI * 11 * X / initial.L + 0.4));
    }
    std::mt19937 rng(3);
    std::normal_distribution<double> rough(0.0, 0.04), jitter(0.0, 3.0);
    for (auto& y : initial.Y) y += rough(rng);
    std::vector<double> tt, dv;
    for (int i = 0; i <= 2400; ++i) {
      tt.push_back(0.005 * i);                                        // s
      dv.push_back(27.0 * std::sin(12.0 * tt.back()) + jitter(rng));  // cm/s
    }
    mp.shear = ShearProtocol::table(tt, dv);
    mp.k = k;
    mp.delta = 1.0;
    mp.L = initial.L;
    mp.init = "file";
    mp.markers = 160;
    mp.rtol = 1e-4;  // what the comparison's fit runs at
    mp.atol = 1e-6;
    for (int i = 1; i <= 20; ++i) times.push_back(0.5236 * i);  // s, after the first drive period
  }
};

// |h_m| of the model's interfaces with Gaussian noise of s.d. `noise` (cm) added to every
// marker's Y: the synthetic DEM.
std::vector<double> noisy_mode_amplitude(const ModelParams& truth, const OscillatingScene& s, double noise,
                                         unsigned seed) {
  const ModelCurves mc = model_curves(truth, s.initial, s.times, s.m, AnalysisParams{});
  REQUIRE(mc.ok);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  std::vector<double> out;
  for (const auto& c : mc.snapshots) {
    if (c.X.empty() || c.time < s.times.front() - 1e-9) continue;
    std::vector<double> Y = c.Y;
    for (auto& y : Y) y += gauss(rng);
    out.push_back(
        mode_amplitudes(resample_periodic(c.X, Y, c.L, 256), s.m)[static_cast<std::size_t>(s.m - 1)]);
  }
  return out;
}

}  // namespace

// The comparison's own setting: |h_m| of a noisy model interface under the tabulated drive,
// fitted at rtol 1e-4 from a start 50 % away, in both directions. A fit that stays at its start
// (the symptom this guards against) misses by 33-50 %.
TEST_CASE("the fit of c on |h_m| moves from its start to a known c under an oscillating shear") {
  for (const auto& [c_true, c_start] : {std::pair{0.15, 0.1}, std::pair{0.1, 0.15}}) {
    OscillatingScene s;
    ModelParams truth = s.mp;
    truth.c = c_true;  // cm/s
    const std::vector<double> data = noisy_mode_amplitude(truth, s, 0.03, 7);
    REQUIRE(data.size() == s.times.size());
    ModelParams start = s.mp;
    start.c = c_start;
    const ParameterFit fit =
        fit_model(start, s.initial, s.times, data, true, false, s.m, AnalysisParams{}, true);
    REQUIRE(fit.ok);
    INFO("c = " << fit.values[0] << " +- " << fit.errors[0] << " after " << fit.iterations << " iterations");
    // 5 %: the position noise (0.03 cm per marker, 160 markers) moves |h_m| by ~0.003 cm against
    // a growth of ~1 cm, and the model's remeshing noise is ~1 % of it: both far below 5 %.
    CHECK(fit.values[0] == Approx(c_true).epsilon(0.05));
    // The quoted error covers the distance to the truth (4 errors: a tail of 6e-5 for a Gaussian
    // error) and is not absurdly large (below 10 % of c).
    CHECK(std::fabs(fit.values[0] - c_true) < 4 * fit.errors[0]);
    CHECK(fit.errors[0] < 0.1 * c_true);
  }
}

TEST_CASE("the fit of c and delta on |h_m| recovers both under an oscillating shear") {
  OscillatingScene s;
  ModelParams truth = s.mp;
  truth.c = 0.15;     // cm/s
  truth.delta = 0.6;  // cm
  const std::vector<double> data = noisy_mode_amplitude(truth, s, 0.03, 11);
  ModelParams start = s.mp;
  start.c = 0.1;
  start.delta = 1.0;
  const ParameterFit fit =
      fit_model(start, s.initial, s.times, data, true, true, s.m, AnalysisParams{}, true);
  REQUIRE(fit.ok);
  INFO("c = " << fit.values[0] << " +- " << fit.errors[0] << ", delta = " << fit.values[1] << " +- "
              << fit.errors[1]);
  CHECK(fit.values[0] == Approx(0.15).epsilon(0.05));  // as above
  // δ enters only through the shear's nonlinear term, but there strongly (|h_m| at 10 s moves by
  // ~30 % between δ = 0.6 and 1 cm): 5 % is well within reach.
  CHECK(fit.values[1] == Approx(0.6).epsilon(0.05));
}
