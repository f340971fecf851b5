// Remeshing on a periodic spline: segments end within [h_min, h_max], the chain stays closed with
// period L, new markers lie on the smooth curve, and the signed area ∮ Y dX is kept.
#include <catch2/catch.hpp>
#include <cmath>

#include "interface/remesh.hpp"

using namespace granmix;

namespace {
// A smooth periodic chain with very uneven spacing: parameter u, X = u + 0.25 sin(2πu/L)·L/(2π).
InterfaceCurve uneven(double L, int n, double eps, double k) {
  InterfaceCurve c;
  c.L = L;
  for (int i = 0; i < n; ++i) {
    const double u = L * i / n;
    const double x = u + 0.9 * std::sin(2 * M_PI * u / L) * L / (2 * M_PI);
    c.X.push_back(x);
    c.Y.push_back(eps * std::sin(k * x));
  }
  return c;
}
}  // namespace

TEST_CASE("remeshing keeps every segment within [h_min, h_max] and the chain periodic", "[remesh]") {
  const double k = 5, L = 2 * M_PI / k, eps = 0.05;
  const auto c = uneven(L, 40, eps, k);
  const RemeshOptions o{L / 60, L / 200, 100000};
  REQUIRE(needs_remesh(c, o));
  RemeshStats st;
  const auto r = remesh(c, o, &st);
  CHECK(st.inserted > 0);
  CHECK(st.dropped > 0);  // the compressed end of the uneven chain has segments < h_min
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double h = segment_length(r, i);
    CHECK(h <= o.h_max);
    CHECK(h >= o.h_min);
  }
  CHECK_FALSE(needs_remesh(r, o));
  // Closed and periodic: same L, first marker kept, X increasing over one period here.
  CHECK(r.L == L);
  CHECK(r.X[0] == c.X[0]);
  CHECK(r.Y[0] == c.Y[0]);
  CHECK(r.X.back() < r.X[0] + L);
  // New markers lie on Y = ε sin(kX): cubic spline error ~ h⁴ κ' ≈ (0.03)⁴·ε k⁴ ≈ 4e-5 at most
  // on the coarsest original segments.
  for (std::size_t i = 0; i < r.size(); ++i) CHECK(r.Y[i] == Approx(eps * std::sin(k * r.X[i])).margin(1e-4));
  // Signed area: 0 for the sine; polygon areas differ by O(h²) between meshes.
  CHECK(signed_area(r) == Approx(signed_area(c)).margin(1e-4 * eps * L));
}

TEST_CASE("remeshing a curled chain keeps its area and bounds", "[remesh]") {
  // A curl (overhang, multi-valued Y(X)) on a periodic baseline, sampled finely: remeshing must
  // thin it (drop) and keep the shape.
  auto curl = [](int n) {
    InterfaceCurve c;
    c.L = 4;
    for (int i = 0; i < n; ++i) {
      const double u = 4.0 * i / n;
      const double bump = std::exp(-std::pow((u - 2) / 0.5, 2));
      c.X.push_back(u + 0.8 * bump * std::sin(3 * M_PI * (u - 2)));
      c.Y.push_back(0.3 + 0.5 * bump * (1 - std::cos(3 * M_PI * (u - 2))));
    }
    return c;
  };
  const auto fine = curl(40000);
  const RemeshOptions o{0.02, 0.005, 100000};
  RemeshStats st;
  const auto r = remesh(fine, o, &st);
  CHECK(st.dropped > 30000);
  for (std::size_t i = 0; i < r.size(); ++i) {
    CHECK(segment_length(r, i) <= o.h_max);
    CHECK(segment_length(r, i) >= o.h_min);
  }
  // Chord polygon vs the smooth curve: relative area/length change ~ h²/(12 R²) with h ≤ 0.02
  // and curl radius R ≳ 0.1 cm: ≲ 3e-3.
  CHECK(signed_area(r) == Approx(signed_area(fine)).epsilon(3e-3));
  CHECK(length(r) == Approx(length(fine)).epsilon(3e-3));
}

TEST_CASE("remeshing beyond the marker cap throws MarkerCapError", "[remesh]") {
  const auto c = InterfaceCurve::sine(1.0, 16, 0.1, 2 * M_PI);
  CHECK_THROWS_AS(remesh(c, {1e-3, 1e-4, 100}), MarkerCapError);
  CHECK_THROWS_WITH(remesh(c, {1e-3, 1e-4, 100}), Catch::Matchers::Contains("max_markers"));
  CHECK_THROWS_AS(remesh(c, {1e-2, 0.5e-2, 1000}), std::invalid_argument);  // h_min > h_max/3
}
