// InterfaceCurve geometry: amplitude, fundamental-mode amplitude, length, signed area ∮ Y dX.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "interface/interface_curve.hpp"

using namespace granmix;

TEST_CASE("geometry of a sine chain", "[curve]") {
  const double k = 5, L = 2 * M_PI / k * 2;  // two wavelengths
  const auto c = InterfaceCurve::sine(L, 200, 0.03, k, 0.1);
  CHECK(amplitude(c) == Approx(0.03).epsilon(1e-3));  // max of samples: cos(π/100) ≈ 1 − 5e-4
  // Trapezoid on a periodic band-limited function is exact up to rounding.
  CHECK(mode_amplitude(c, 2) == Approx(0.03).epsilon(1e-12));
  CHECK(mode_amplitude(c, 1) == Approx(0.0).margin(1e-14));
  CHECK(signed_area(c) == Approx(0.1 * L).epsilon(1e-12));
  // Arc length of a shallow sine: L (1 + (εk)²/4) to O((εk)⁴); polygon error ~(h k)² ε² ≪ 1e-5.
  const double ek = 0.03 * k;
  CHECK(length(c) == Approx(L * (1 + ek * ek / 4 - 3 * std::pow(ek, 4) / 64)).epsilon(1e-5));
  CHECK(length(InterfaceCurve::flat(L, 10)) == Approx(L));
}

TEST_CASE("signed area of a curled (multi-valued) chain is the polygon area", "[curve]") {
  // A chain going right, up, back left, up and right again: overhang of width 0.5, height 1.
  InterfaceCurve c;
  c.L = 2;
  c.X = {0, 1.5, 1.5, 1.0, 1.0};
  c.Y = {0, 0, 1, 1, 2};
  // ∮ Y dX: segments (1.5,1)→(1,1): −0.5; (1,2)→(2,0) closing: 1·1 = 1. Total 0.5.
  CHECK(signed_area(c) == Approx(0.5));
}

TEST_CASE("from_file reads X,Y with a header and rejects bad lines", "[curve]") {
  const std::string p = "/tmp/granmix_test_curve.csv";
  std::ofstream(p) << "X,Y\n0,0\n0.5,0.1\n1,0\n1.5,-0.1\n";
  const auto c = InterfaceCurve::from_file(p, 2.0);
  REQUIRE(c.size() == 4);
  CHECK(c.Y[1] == 0.1);
  const std::string q = "/tmp/granmix_test_curve_bad.csv";
  std::ofstream(q) << "X,Y\n0,0\n0.5,zz\n1,0\n";
  CHECK_THROWS_WITH(InterfaceCurve::from_file(q, 2.0), Catch::Matchers::Contains(q + ":3"));
}
