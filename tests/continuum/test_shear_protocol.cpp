// ShearProtocol: constant, oscillating U sin(2πνt + φ), GSL-interpolated tables and sums; CSV
// reading with errors that name file and line.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <string>

#include "continuum/shear_protocol.hpp"

using granmix::ShearProtocol;
using granmix::TableInterp;

namespace {
std::string write_tmp(const std::string& name, const std::string& text) {
  const std::string path = std::string("/tmp/granmix_test_") + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST_CASE("oscillating shear is U sin(2 pi nu t + phi) and sums add term by term", "[shear]") {
  const double U = 2 * M_PI * 1.2 * 12;  // paper: U = 2πAν, A = 1.2 cm, ν = 12 Hz
  const auto p = ShearProtocol::oscillating(U, 12.0, 0.3) + ShearProtocol::constant(-2.0);
  for (double t : {0.0, 0.01, 0.0417, 0.5, 3.3}) {
    // Same formula evaluated independently; 1e-12 relative is a few ulps of the largest term.
    CHECK(p(t) == Approx(U * std::sin(2 * M_PI * 12.0 * t + 0.3) - 2.0).epsilon(1e-12));
  }
  CHECK(p.bound() == Approx(U + 2.0));
  CHECK(p.max_frequency() == 12.0);
  CHECK_FALSE(p.is_constant());
  CHECK(ShearProtocol::constant(3.0).is_constant());
  CHECK(ShearProtocol()(1.0) == 0.0);
  // A quarter period after t = 0 with φ = 0 the sine peaks at U.
  CHECK(ShearProtocol::oscillating(5.0, 2.0)(0.125) == Approx(5.0).epsilon(1e-14));
}

TEST_CASE("linear table interpolates exactly and holds the end values", "[shear]") {
  const auto p = ShearProtocol::table({0, 1, 3}, {0, 2, -2});
  CHECK(p(0.5) == Approx(1.0));  // linear data: exact up to rounding
  CHECK(p(2.0) == Approx(0.0).margin(1e-15));
  CHECK(p(-1.0) == 0.0);   // held before the table
  CHECK(p(10.0) == -2.0);  // held after
  CHECK(p.bound() == 2.0);
}

TEST_CASE("steffen table is monotone between monotone samples", "[shear]") {
  const auto p = ShearProtocol::table({0, 1, 2, 3}, {0, 0.1, 5, 5.1}, TableInterp::steffen);
  double last = p(0.0);
  for (int i = 1; i <= 300; ++i) {
    const double v = p(i * 0.01);
    CHECK(v >= last - 1e-14);  // Steffen's method cannot overshoot monotone data
    last = v;
  }
  CHECK(p(2.0) == Approx(5.0));  // passes through the samples
}

TEST_CASE("shear tables reject bad data with clear messages", "[shear]") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(ShearProtocol::table({0}, {1}), Contains("at least 2 rows"));
  CHECK_THROWS_WITH(ShearProtocol::table({0, 1}, {1, 2}, TableInterp::steffen), Contains("at least 3 rows"));
  CHECK_THROWS_WITH(ShearProtocol::table({0, 2, 1}, {1, 2, 3}), Contains("strictly increasing"));
  CHECK_THROWS_WITH(ShearProtocol::table({0, 1, 1}, {1, 2, 3}), Contains("repeats"));
  CHECK_THROWS_WITH(ShearProtocol::table({0, 1, 2}, {1, NAN, 3}), Contains("not finite"));
  CHECK_THROWS_AS(ShearProtocol::table({0, 1}, {1}), std::invalid_argument);
}

TEST_CASE("from_csv reads a DEM-style series and names file and line in errors", "[shear]") {
  using Catch::Matchers::Contains;
  const auto good = write_tmp("series.csv", "t,phi,delta_v\n0,0.5,1\n1,0.5,3\n2,0.5,5\n");
  const auto p = ShearProtocol::from_csv(good, "delta_v");
  CHECK(p(1.5) == Approx(4.0));

  const auto unsorted = write_tmp("unsorted.csv", "t,delta_v\n0,1\n2,3\n1,5\n");
  CHECK_THROWS_WITH(ShearProtocol::from_csv(unsorted), Contains(unsorted + ":4"));
  const auto text = write_tmp("text.csv", "t,delta_v\n0,1\n1,abc\n");
  CHECK_THROWS_WITH(ShearProtocol::from_csv(text), Contains(text + ":3"));
  const auto nocol = write_tmp("nocol.csv", "t,v\n0,1\n1,2\n");
  CHECK_THROWS_WITH(ShearProtocol::from_csv(nocol), Contains("no column 'delta_v'"));
  const auto shortt = write_tmp("short.csv", "t,delta_v\n0,1\n");
  CHECK_THROWS_WITH(ShearProtocol::from_csv(shortt), Contains("at least 2 rows"));
  CHECK_THROWS_WITH(ShearProtocol::from_csv("/nonexistent/x.csv"), Contains("/nonexistent/x.csv"));
}
