// The model fit and the mode scan on synthetic data from the model itself, with a known c and k.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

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
  const ModelCurves data = model_curves(truth, initial, times, 3, ap);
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
