// The kinematics of the grains around a measured interface, the DEM's side of the model's
// parameters (paper Eq. 1, v_X = Δv tanh(Y/δ), v_Y = c sin(kX)):
//   - the shear layer: ⟨v_x⟩ against the distance ζ = y − h(x) from the interface, fitted to
//     v̄ + U tanh((ζ − ζ0)/δ) (weighted Levenberg–Marquardt in Eigen, covariance from JᵀWJ).
//     The model's far-field velocities are ±Δv, a jump of 2Δv: the model's Δv is U, half the
//     jump 2U between the layers far from the interface;
//   - the interfacial normal velocity at mode m: the Fourier coefficient of v_y of the grains in
//     a band |ζ| < b, V_m = (2/N) Σ v_y,i exp(−i k_m x_i) (amplitude b for b cos(k_m x + θ)),
//     with its counting-noise floor, and its component in phase with the interface's own mode,
//     the rate at which that mode's amplitude grows.
#pragma once
#include <complex>
#include <string>
#include <vector>

namespace granmix {

struct TanhProfileFit {
  bool ok = false;
  std::string message;              // why it failed, when !ok
  double mean = 0, mean_err = 0;    // cm/s, v̄
  double U = 0, U_err = 0;          // cm/s, half the jump (signed)
  double zeta0 = 0, zeta0_err = 0;  // cm, centre of the layer relative to the interface
  double delta = 0, delta_err = 0;  // cm, width
  double chi2_dof = 0;              // of the binned profile against its standard errors
  int bins = 0;                     // bins used (each with >= 3 grains)
};

// Fits v = v̄ + U tanh((ζ − ζ0)/δ) to the grains (ζ_i, v_i) with |ζ_i| <= half_range: binned in
// ζ (width `bin`), each bin's mean weighted by its standard error; δ is fitted as log δ so it
// stays positive. Errors are sqrt(diag((JᵀWJ)⁻¹)) scaled by sqrt(χ²/dof) when that exceeds 1.
TanhProfileFit fit_tanh_profile(const std::vector<double>& zeta, const std::vector<double>& v,
                                double half_range, double bin);

struct VelocityMode {
  int grains = 0;
  std::complex<double> V;    // cm/s, (2/N) Σ (v_i − v̄) exp(−i k x_i)
  double amplitude = 0;      // cm/s, sqrt(max(0, |V|² − floor²)): |V| less its noise bias
  double floor = 0;          // cm/s, counting noise sqrt(E|V|²) of uncorrelated velocities
  double component_err = 0;  // cm/s, standard error of Re V and of Im V (floor / √2)
};

// V_m of the velocities v at positions x (period L, grains spread evenly in x).
VelocityMode velocity_mode(const std::vector<double>& x, const std::vector<double>& v, double L, int m);

// The rate at which the amplitude |H| of the interface mode H = a exp(iθ) (h = a cos(kx + θ))
// grows under the normal velocity mode V: Re(V conj(H)) / |H| (0 when H = 0).
double in_phase_rate(std::complex<double> V, std::complex<double> H);

// (The interface's own complex mode H_m, h = a cos(k x + θ) ↔ H = a exp(iθ), is velocity_mode's V
// of the heights at their column centres: on a uniform grid it is the spectrum.hpp amplitude.)

}  // namespace granmix
