// Marker integrators against the analytic structure of the kinematic flow (paper Eq. 1):
// ψ conservation, the turning height at X = π/k, small-time expansion, hyperbolic growth
// e^{σt}, σ = √(Δv c k/δ), and agreement of CVODE BDF, CVODE Adams and GSL.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "interface/cvode_advector.hpp"

using namespace granmix;

namespace {
const double kDv = 1.0, kC = 0.1, kK = 5.0, kDelta = 1.0;

KinematicField constant_field(double dv = kDv) { return {ShearProtocol::constant(dv), kC, kK, kDelta}; }

std::vector<double> flat_chain(int n, double L) {
  std::vector<double> y(2 * n);
  for (int i = 0; i < n; ++i) y[2 * i] = L * i / n;
  return y;
}

double max_psi_drift(const std::string& method, double rtol) {
  const auto f = constant_field();
  auto in = make_integrator(method, f, {rtol, rtol * 1e-2, 1000000, 0});
  const double L = 2 * M_PI / kK;
  auto y0 = flat_chain(32, L);
  in->reset(0, y0);
  auto y = y0;
  in->advance(10.0, y);
  double drift = 0;
  for (std::size_t i = 0; i < y.size(); i += 2)
    drift = std::max(drift, std::fabs(f.psi(y[i], y[i + 1], kDv) - f.psi(y0[i], y0[i + 1], kDv)));
  return drift;
}
}  // namespace

TEST_CASE("constant shear: every marker conserves psi within a tolerance scaling with rtol", "[advector]") {
  const double scale = kC / kK;  // ψ varies by 2c/k over the cat's eye
  for (const std::string m : {"bdf", "adams", "rk8pd"}) {
    const double loose = max_psi_drift(m, 1e-6), tight = max_psi_drift(m, 1e-10);
    INFO(m << ": drift " << loose << " at rtol 1e-6, " << tight << " at 1e-10");
    // Local errors are ~rtol |X| with |X| up to ~3 cm; over 10 s (≈ 25 step-size decades of
    // accumulation for BDF) the global error stays below 1000 rtol in units of c/k.
    CHECK(loose <= 1000 * 1e-6 * scale);
    CHECK(tight <= 1000 * 1e-10 * scale);
    // Four decades of rtol must buy at least two decades of ψ accuracy.
    CHECK(loose / std::max(tight, 1e-300) > 100);
  }
}

TEST_CASE("a marker started flat at X0 crosses X = pi/k at the height psi predicts", "[advector]") {
  const auto f = constant_field();
  const double xstar = M_PI / kK;
  for (double X0 : {0.05, 0.3, 0.55}) {
    auto in = make_integrator("bdf", f, {1e-12, 1e-14, 1000000, 0});
    std::vector<double> y = {X0, 0.0};
    in->reset(0, y);
    // Step until X passes π/k, then bisect the crossing time by re-integrating from the bracket.
    double ta = 0, dt = 0.05;
    std::vector<double> ya = y;
    while (true) {
      std::vector<double> yb = ya;
      in->reset(ta, ya);
      in->advance(ta + dt, yb);
      if (yb[0] >= xstar) break;
      ya = yb;
      ta += dt;
      REQUIRE(ta < 500);
    }
    double lo = 0, hi = dt;
    std::vector<double> ym;
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      ym = ya;
      in->reset(ta, ya);
      in->advance(ta + mid, ym);
      (ym[0] < xstar ? lo : hi) = mid;
    }
    const double expect = kDelta * std::acosh(std::exp((kC / kK) * (1 + std::cos(kK * X0)) / (kDv * kDelta)));
    INFO("X0 = " << X0);
    CHECK(ym[0] == Approx(xstar).epsilon(1e-9));
    CHECK(ym[1] == Approx(expect).epsilon(1e-6));  // the required 1e-6 relative
  }
}

TEST_CASE("small times: Y = c t sin(kX0) + c^2 k dv t^3 sin cos / 6 + O(t^5)", "[advector]") {
  const auto f = constant_field();
  const double L = 2 * M_PI / kK;
  auto y0 = flat_chain(16, L);
  double dev[2];
  const double ts[2] = {0.05, 0.1};
  for (int j = 0; j < 2; ++j) {
    auto in = make_integrator("bdf", f, {1e-12, 1e-16, 1000000, 0});
    in->reset(0, y0);
    auto y = y0;
    in->advance(ts[j], y);
    double m = 0;
    const double t = ts[j];
    for (std::size_t i = 0; i < y.size(); i += 2) {
      const double X0 = y0[i], s = std::sin(kK * X0), co = std::cos(kK * X0);
      const double r = y[i + 1] - kC * t * s;
      m = std::max(m, std::fabs(r));
      // The t³ coefficient by Picard iteration; relative residual of next order ~ (σt)² ≈ 5e-3.
      CHECK(r == Approx(kC * kC * kK * kDv * s * co * t * t * t / 6).margin(1e-2 * kC * kC * kK * t * t * t));
    }
    dev[j] = m;
  }
  // Doubling t multiplies the deviation from c t sin kX by 2³ (within the O(t⁵) correction).
  CHECK(dev[1] / dev[0] == Approx(8.0).epsilon(0.02));
}

TEST_CASE("a perturbation at the hyperbolic point grows as exp(sigma t)", "[advector]") {
  const auto f = constant_field();
  const double sigma = std::sqrt(kDv * kC * kK / kDelta);
  // Unstable eigenvector of [[0, Δv/δ], [ck, 0]]: (Δv/δ, σ).
  const double ex = kDv / kDelta, ey = sigma, n = std::hypot(ex, ey);
  const double eps = 1e-9;
  for (const std::string m : {"bdf", "adams"}) {
    auto in = make_integrator(m, f, {1e-11, 1e-20, 1000000, 0});
    std::vector<double> y = {eps * ex / n, eps * ey / n};
    in->reset(0, y);
    const double T = std::log(1e4) / sigma;  // grows to 1e-5: nonlinear terms ~ (1e-5)² relative
    in->advance(T, y);
    INFO(m);
    CHECK(std::hypot(y[0], y[1]) / eps == Approx(std::exp(sigma * T)).epsilon(1e-6));
  }
}

TEST_CASE("CVODE BDF, CVODE Adams and GSL agree on the oscillating case", "[advector]") {
  const double U = 2 * M_PI * 1.2 * 2.0;  // A = 1.2 cm, ν = 2 Hz
  KinematicField f{ShearProtocol::oscillating(U, 2.0), kC, kK, kDelta};
  const double L = 2 * M_PI / kK;
  const auto y0 = flat_chain(24, L);
  const double rtol = 1e-8, atol = 1e-10;
  std::vector<std::vector<double>> out;
  for (const std::string m : {"bdf", "adams", "rk8pd", "msbdf"}) {
    auto in = make_integrator(m, f, {rtol, atol, 1000000, 0});
    auto y = y0;
    in->reset(0, y);
    in->advance(3.0, y);
    CHECK(in->stats().steps > 0);
    CHECK(in->stats().rhs_evals >= in->stats().steps);
    out.push_back(y);
  }
  for (std::size_t a = 1; a < out.size(); ++a) {
    double d = 0;
    for (std::size_t i = 0; i < y0.size(); ++i) d = std::max(d, std::fabs(out[a][i] - out[0][i]));
    INFO("method " << a << " differs from bdf by " << d);
    // Each run's global error is ~10–100 × (rtol |y| + atol) over 6 periods; |y| ≲ 1.3 cm.
    CHECK(d <= 300 * (rtol * 1.3 + atol));
  }
}

TEST_CASE("extreme parameters finish or fail cleanly, never with NaN", "[advector][extreme]") {
  // k = 1e3, Δv = 1e4: σ = √(1e4 · 0.1 · 1e3) = 1e3 /s.
  KinematicField f{ShearProtocol::constant(1e4), 0.1, 1e3, 1.0};
  for (const std::string m : {"bdf", "adams"}) {
    auto in = make_integrator(m, f, {1e-8, 1e-12, 200000, 0});
    auto y = flat_chain(16, 2 * M_PI / 1e3);
    in->reset(0, y);
    try {
      in->advance(0.05, y);
    } catch (const IntegrationError& e) {
      CHECK(std::string(e.what()).find("failed") != std::string::npos);
    }
    for (double v : y) CHECK(std::isfinite(v));
  }
  // A too-small step budget gives a clear IntegrationError, not a hang or garbage.
  auto in = make_integrator("bdf", f, {1e-10, 1e-14, 10, 0});
  auto y = flat_chain(16, 2 * M_PI / 1e3);
  in->reset(0, y);
  CHECK_THROWS_WITH(in->advance(1.0, y), Catch::Matchers::Contains("CV_TOO_MUCH_WORK"));
  for (double v : y) CHECK(std::isfinite(v));
}
