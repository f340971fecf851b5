// DEM against model: amplitude curves on a common time axis, normalised, their RMS difference
// over a window, and a least-squares fit (GSL multifit_nlinear) of model parameters to the DEM.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace granmix {

struct Curve {
  std::vector<double> t;  // s, increasing
  std::vector<double> a;  // cm (or normalised)
};

// Linear interpolation of c at time t; NaN outside [t.front(), t.back()] (beyond round-off) or
// for an empty curve.
double interpolate(const Curve& c, double t);

// The curve divided by its largest |a| over [t0, t1] (so both curves peak at 1 in the window);
// returned unchanged when that maximum is 0.
Curve normalise(const Curve& c, double t0, double t1);

// sqrt(mean over ref's samples in [t0, t1] of (ref − other(t))²), other interpolated linearly.
// Returns NaN when no sample lies in the window (callers report "no overlap", never print NaN).
double rms_difference(const Curve& ref, const Curve& other, double t0, double t1);

struct ParameterFit {
  bool ok = false;
  std::vector<double> values, errors;  // best fit and one-sigma errors (from the covariance)
  double rho = 0;                      // lag-1 autocorrelation of the residuals; errors include it
  double rms = 0;                      // residual RMS at the optimum
  int iterations = 0;
  std::string message;  // why it failed, when !ok
};

// Fits strictly positive parameters p (fitted as log p, so they stay positive) minimising
// sum residual_i(p)². `residuals` fills n_residuals values and returns false if the model could
// not be evaluated there (the step is then rejected and the trust region shrinks). Errors are
// sqrt(diag(cov))·p with the covariance scaled by the residual variance (chi²/dof), widened for
// the serial correlation of the residuals, which are taken in time order
// (analysis/serial_correlation.hpp).
ParameterFit fit_positive_parameters(
    const std::function<bool(const std::vector<double>& p, std::vector<double>& residuals)>& residuals,
    const std::vector<double>& initial, std::size_t n_residuals, int max_iterations = 100);

}  // namespace granmix
