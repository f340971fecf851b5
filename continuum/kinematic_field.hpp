// The kinematic velocity field of the interface model (paper Eq. 1, after Goldfarb, Glasser &
// Shinbrot 2002): v_X = Δv(t) tanh(Y/δ), v_Y = c sin(kX); cgs (X, Y, δ in cm, k in 1/cm, c and Δv
// in cm/s). Divergence-free; for constant Δv it is Hamiltonian with
// ψ = Δv δ ln cosh(Y/δ) + (c/k) cos(kX) (v_X = ∂ψ/∂Y, v_Y = −∂ψ/∂X).
#pragma once
#include <cmath>

#include "continuum/shear_protocol.hpp"

namespace granmix {

struct Vec2 {
  double x = 0, y = 0;
};

// Row-major 2×2 matrix: [[xx, xy], [yx, yy]], J_ij = ∂v_i/∂x_j.
struct Mat2 {
  double xx = 0, xy = 0, yx = 0, yy = 0;
};

struct KinematicField {
  ShearProtocol shear;  // Δv(t), cm/s
  double c = 0.1;       // cm/s, amplitude of the transverse velocity
  double k = 5;         // 1/cm, wavenumber of the transverse velocity
  double delta = 1;     // cm, width of the shear layer

  Vec2 velocity(double X, double Y, double t) const {
    return {shear(t) * std::tanh(Y / delta), c * std::sin(k * X)};
  }
  // [[0, Δv sech²(Y/δ)/δ], [c k cos kX, 0]]; sech² = 1 − tanh² stays finite for any Y.
  Mat2 jacobian(double X, double Y, double t) const {
    const double th = std::tanh(Y / delta);
    return {0.0, shear(t) * (1.0 - th * th) / delta, c * k * std::cos(k * X), 0.0};
  }
  // Stream function for a constant shear dv (cm²/s): conserved along trajectories.
  double psi(double X, double Y, double dv) const {
    return dv * delta * log_cosh(Y / delta) + (c / k) * std::cos(k * X);
  }
  // ln cosh(u) without overflow for large |u|.
  static double log_cosh(double u) {
    const double a = std::fabs(u);
    return a + std::log1p(std::exp(-2.0 * a)) - 0.69314718055994530942;
  }
};

}  // namespace granmix
