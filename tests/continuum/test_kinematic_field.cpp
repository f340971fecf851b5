// KinematicField (paper Eq. 1): the Jacobian against finite differences, the stream function ψ
// against the velocity, and zero divergence.
#include <catch2/catch.hpp>
#include <cmath>

#include "continuum/kinematic_field.hpp"

using granmix::KinematicField;
using granmix::ShearProtocol;

TEST_CASE("Jacobian equals finite differences of the velocity", "[field]") {
  KinematicField f{ShearProtocol::oscillating(3.0, 2.0, 0.4), 0.1, 5, 0.7};
  const double h = 1e-6;  // central differences: error ~h² |v'''| ≈ 1e-11, rounding ~1e-10
  for (double X : {0.0, 0.3, 1.1}) {
    for (double Y : {-0.8, 0.0, 0.25}) {
      const double t = 0.17;
      const auto J = f.jacobian(X, Y, t);
      const auto vxp = f.velocity(X + h, Y, t), vxm = f.velocity(X - h, Y, t);
      const auto vyp = f.velocity(X, Y + h, t), vym = f.velocity(X, Y - h, t);
      CHECK(J.xx == Approx((vxp.x - vxm.x) / (2 * h)).margin(1e-8));
      CHECK(J.xy == Approx((vyp.x - vym.x) / (2 * h)).margin(1e-8));
      CHECK(J.yx == Approx((vxp.y - vxm.y) / (2 * h)).margin(1e-8));
      CHECK(J.yy == Approx((vyp.y - vym.y) / (2 * h)).margin(1e-8));
      CHECK(J.xx + J.yy == 0.0);  // divergence-free, exactly
    }
  }
  // Far from the layer sech² underflows to 0 rather than NaN.
  CHECK(f.jacobian(0.0, 1e6, 0.1).xy == 0.0);
}

TEST_CASE("psi is the stream function of a constant shear", "[field]") {
  const double dv = 1.7;
  KinematicField f{ShearProtocol::constant(dv), 0.1, 5, 1.3};
  const double h = 1e-6;  // as above
  for (double X : {0.1, 0.9}) {
    for (double Y : {-0.5, 0.2, 2.0}) {
      const auto v = f.velocity(X, Y, 0);
      // v_X = ∂ψ/∂Y, v_Y = −∂ψ/∂X
      CHECK(v.x == Approx((f.psi(X, Y + h, dv) - f.psi(X, Y - h, dv)) / (2 * h)).margin(1e-8));
      CHECK(v.y == Approx(-(f.psi(X + h, Y, dv) - f.psi(X - h, Y, dv)) / (2 * h)).margin(1e-8));
    }
  }
  // ln cosh stays finite (and ≈ |u| − ln 2) where cosh itself overflows.
  CHECK(KinematicField::log_cosh(1000.0) == Approx(1000.0 - std::log(2.0)));
  CHECK(KinematicField::log_cosh(0.3) == Approx(std::log(std::cosh(0.3))).epsilon(1e-14));
}
