// Fourier analysis of interfaces and stripe profiles on uniform periodic grids (FFTW r2c).
// Normalisation: for samples f_j = f(x_j), x_j = j L / N, the coefficients are
//   F_m = (1/N) sum_j f_j exp(-2 pi i m j / N),
// and the mode amplitude is |f_m| = 2 |F_m| for 0 < m < N/2 (|F_m| at m = N/2), so that
// a cos(2 pi m x / L + phi) has amplitude exactly a. The stripe spectrum is S(k_m) = |f_m|^2 / 2
// (the variance carried by mode m, so sum_m S = the variance of c(x)), with k_m = 2 pi m / L.
#pragma once
#include <complex>
#include <memory>
#include <vector>

namespace granmix {

// One FFTW real-to-complex plan for a fixed length n, made once (FFTW_ESTIMATE, so the input is
// not overwritten while planning) and reused for every transform of that length. Not copyable.
class RealFft {
 public:
  explicit RealFft(int n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;
  int size() const { return n_; }
  // The n/2 + 1 coefficients F_m (normalised by 1/n as above) of `samples` (length n).
  const std::vector<std::complex<double>>& forward(const std::vector<double>& samples);

 private:
  struct Impl;
  int n_;
  std::unique_ptr<Impl> impl_;
  std::vector<std::complex<double>> out_;
};

// |f_m| for m = 1..M of samples on a uniform periodic grid (mean removed, as m = 0 is skipped).
// Uses a per-thread RealFft cached by length. Throws std::invalid_argument if M > N/2.
std::vector<double> mode_amplitudes(const std::vector<double>& samples, int M);
// Same with an explicit, reused transform.
std::vector<double> mode_amplitudes(RealFft& fft, const std::vector<double>& samples, int M);

// Power spectrum of a stripe profile c(x) of period L: k_m = 2 pi m / L and S(k_m) for
// m = 1..N/2, and the wavelengths from it:
//   lambda_peak = 2 pi / k at the maximum of S (parabolic refinement in m is *not* applied:
//                 periodicity makes the wavelength L/m exact for a commensurate pattern);
//   lambda_mean = 2 pi / <k>,  <k> = sum_{k>0} k S(k) / sum_{k>0} S(k).
// ok is false (and the wavelengths 0) when the profile is flat (sum S below 1e-14).
struct StripeSpectrum {
  std::vector<double> k;  // 1/cm
  std::vector<double> S;  // fraction^2
  bool ok = false;
  int peak_mode = 0;
  double lambda_peak = 0.0, lambda_mean = 0.0;  // cm
};
StripeSpectrum stripe_spectrum(const std::vector<double>& c, double L);

// 2D structure factor of the heavy fraction, S(kx, ky) = |C(kx, ky)|^2 with
// C = (1/(nx ny)) sum (c - cbar) exp(-i (kx x + ky y)), kx = 2 pi i / Lx (i = 0..nx/2),
// ky = 2 pi j / Ly (j = -(ny-1)/2 .. ny/2, stored in FFT order). y is treated as periodic, so
// the walls add weight near ky = 0; use it for the orientation and scale of patterns, not for
// wall physics. One FFTW r2c 2D plan per call (a field of fixed size is transformed once).
struct StructureFactor2D {
  int nkx = 0, nky = 0;                 // nkx = nx/2 + 1, nky = ny
  std::vector<double> kx, ky;           // 1/cm
  std::vector<double> S;                // [j * nkx + i]
  double peak_kx = 0.0, peak_ky = 0.0;  // position of the largest S away from k = 0
};
StructureFactor2D structure_factor_2d(const std::vector<double>& c, int nx, int ny, double Lx, double Ly);

// Resamples a periodic curve given at arbitrary abscissae x (any order, any period offset) onto
// n uniform points x_j = j L / n by linear interpolation, for model curves that are not on a grid.
std::vector<double> resample_periodic(const std::vector<double>& x, const std::vector<double>& h, double L,
                                      int n);

}  // namespace granmix
