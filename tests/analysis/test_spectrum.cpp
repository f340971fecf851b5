// Spectra: FFT normalisation on pure cosines, stripe wavelength from particles in stripes, and the
// periodic resampling of model curves.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "analysis/spectrum.hpp"
#include "analysis/synthetic_configs.hpp"
#include "continuum/coarse_grain.hpp"

using namespace granmix;
namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("mode amplitudes of a pure cosine equal its amplitude", "[spectrum]") {
  const int n = 128;
  const double L = 64.0;
  for (int m : {1, 3, 7, 20}) {
    std::vector<double> h(n);
    for (int j = 0; j < n; ++j) h[j] = 5.0 + 0.37 * std::cos(2 * kPi * m * (j * L / n) / L + 0.4);
    const auto a = mode_amplitudes(h, 24);
    for (int k = 1; k <= 24; ++k) {
      // 1e-12: a double-precision FFT of length 128 is accurate to ~1e-15 relative.
      if (k == m)
        CHECK(std::abs(a[k - 1] - 0.37) < 1e-12);
      else
        CHECK(std::abs(a[k - 1]) < 1e-12);
    }
  }
}

TEST_CASE("a reused plan gives the same amplitudes and the Nyquist mode is not doubled", "[spectrum]") {
  const int n = 16;
  RealFft fft(n);
  std::vector<double> h(n);
  for (int j = 0; j < n; ++j) h[j] = 0.8 * std::cos(kPi * j);  // m = n/2
  const auto a1 = mode_amplitudes(fft, h, 8);
  const auto a2 = mode_amplitudes(fft, h, 8);
  CHECK(std::abs(a1[7] - 0.8) < 1e-12);  // exact arithmetic up to rounding
  CHECK(a1 == a2);
  CHECK_THROWS_AS(mode_amplitudes(fft, h, 9), std::invalid_argument);
}

TEST_CASE("stripe spectrum of a cosine profile: peak wavelength and first moment", "[spectrum]") {
  const int n = 256;
  const double L = 128.0;
  std::vector<double> c(n);
  for (int j = 0; j < n; ++j) c[j] = 0.5 + 0.3 * std::sin(2 * kPi * 8 * (j + 0.5) / n);
  const auto s = stripe_spectrum(c, L);
  REQUIRE(s.ok);
  CHECK(s.peak_mode == 8);
  CHECK(s.lambda_peak == Approx(16.0).epsilon(1e-12));
  // A single mode: <k> = k_8, so lambda_mean = lambda_peak up to FFT rounding.
  CHECK(s.lambda_mean == Approx(16.0).epsilon(1e-9));
  double total = 0;
  for (double v : s.S) total += v;
  CHECK(total == Approx(0.3 * 0.3 / 2).epsilon(1e-12));  // Parseval: variance of the profile
  const auto flat = stripe_spectrum(std::vector<double>(n, 0.4), L);
  CHECK_FALSE(flat.ok);
}

TEST_CASE("particles in stripes: lambda recovered within one grid cell", "[spectrum][stripes]") {
  const double Lx = 96.0, Ly = 16.0, D = 1.0, cell = 0.5;
  for (double lambda : {12.0, 16.0, 24.0}) {
    // Jittered lattice; each grain's stripe is decided with a boundary shifted by noise of 0.5 D.
    auto pts = testing::hex_lattice(Lx, Ly, D, 0.15, 7);
    std::mt19937 rng(11);
    std::normal_distribution<double> nb(0.0, 0.5);
    auto c = testing::make_config(pts, Lx, Ly, D, [&](double x, double) {
      const double u = std::fmod(x + nb(rng) + Lx, lambda);
      return u < 0.5 * lambda;
    });
    const auto field = coarse_grain(c, 0, 1.0, cell);
    const auto s = stripe_spectrum(stripe_profile(field), Lx);
    REQUIRE(s.ok);
    CHECK(std::abs(s.lambda_peak - lambda) <= cell);
    // The first moment is pulled to shorter wavelengths by the odd harmonics of the square
    // profile and by counting noise; it stays within 25 % for these sharp stripes.
    CHECK(s.lambda_mean == Approx(lambda).epsilon(0.25));
    // The direct 1D profile of the grains gives the same peak.
    const auto p = stripe_profile(c, 0, 1.0, field.nx);
    const auto s2 = stripe_spectrum(p.c, Lx);
    CHECK(std::abs(s2.lambda_peak - lambda) <= cell);
  }
}

TEST_CASE("periodic resampling of scattered markers", "[spectrum]") {
  const double L = 10.0;
  std::vector<double> x, h;
  // Markers in shuffled order, shifted by one period, on a piecewise linear (tent) curve.
  for (int i = 0; i < 40; ++i) {
    const double xi = (i * 7 % 40) * L / 40 + 0.1;
    x.push_back(xi + L);
    h.push_back(xi < 5.0 ? xi : 10.0 - xi);
  }
  const auto u = resample_periodic(x, h, L, 20);
  for (int j = 1; j < 20; ++j) {
    const double xj = j * L / 20;
    const double want = xj < 5.0 ? xj : 10.0 - xj;
    // Linear interpolation is exact on each linear piece; the kink at 5 lies between markers.
    if (std::abs(xj - 5.0) > 0.3) CHECK(u[j] == Approx(want).margin(1e-12));
  }
  // x = 0 lies between the last marker (9.85 -> 0.15) and the first (0.1 -> 0.1): wraps.
  CHECK(u[0] == Approx(0.1 + (0.15 - 0.1) * (0.1 / 0.25)).margin(1e-12));
}

TEST_CASE("2D structure factor of stripes peaks at (2 pi / lambda, 0)", "[spectrum]") {
  const int nx = 128, ny = 32;
  const double Lx = 64.0, Ly = 16.0;
  std::vector<double> c(static_cast<std::size_t>(nx) * ny);
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      c[static_cast<std::size_t>(iy) * nx + ix] =
          0.5 + 0.4 * std::cos(2 * kPi * 4 * (ix + 0.5) / nx) + 0.1 * std::cos(2 * kPi * 2 * iy / ny);
  const auto s = structure_factor_2d(c, nx, ny, Lx, Ly);
  CHECK(s.peak_kx == Approx(2 * kPi * 4 / Lx));
  CHECK(s.peak_ky == 0.0);
  // A cosine of amplitude a puts (a/2)^2 at +k (the -k half is not stored for kx > 0).
  CHECK(s.S[4] == Approx(0.04).epsilon(1e-10));
  CHECK(s.S[2 * s.nkx] == Approx(0.0025).epsilon(1e-10));  // the y mode at j = 2
}
