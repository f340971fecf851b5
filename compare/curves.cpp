#include "compare/curves.hpp"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "analysis/serial_correlation.hpp"

namespace granmix {

double interpolate(const Curve& c, double t) {
  if (c.t.empty()) return std::numeric_limits<double>::quiet_NaN();
  // Beyond the ends by more than round-off the curve says nothing (a model run that stopped
  // early must not be scored on a held last value).
  const double slack = 1e-9 * (1.0 + std::fabs(c.t.back()));
  if (t < c.t.front() - slack || t > c.t.back() + slack) return std::numeric_limits<double>::quiet_NaN();
  if (t <= c.t.front()) return c.a.front();
  if (t >= c.t.back()) return c.a.back();
  const auto it = std::upper_bound(c.t.begin(), c.t.end(), t);
  const std::size_t j = static_cast<std::size_t>(it - c.t.begin());
  const double f = (t - c.t[j - 1]) / (c.t[j] - c.t[j - 1]);
  return c.a[j - 1] + f * (c.a[j] - c.a[j - 1]);
}

Curve normalise(const Curve& c, double t0, double t1) {
  double peak = 0;
  for (std::size_t i = 0; i < c.t.size(); ++i)
    if (c.t[i] >= t0 && c.t[i] <= t1 && std::isfinite(c.a[i])) peak = std::max(peak, std::fabs(c.a[i]));
  Curve out = c;
  if (peak > 0)
    for (auto& v : out.a) v /= peak;
  return out;
}

double rms_difference(const Curve& ref, const Curve& other, double t0, double t1) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < ref.t.size(); ++i) {
    if (ref.t[i] < t0 || ref.t[i] > t1) continue;
    const double d = ref.a[i] - interpolate(other, ref.t[i]);
    if (!std::isfinite(d)) continue;
    sum += d * d;
    ++n;
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
}

namespace {

struct FitData {
  const std::function<bool(const std::vector<double>&, std::vector<double>&)>* residuals = nullptr;
  std::vector<double> p, r;
  // Every point GSL evaluated (in log p) and whether the model ran there: the fit's final
  // position is one of them, so the end can tell whether it is an evaluable point.
  std::vector<std::vector<double>> tried;
  std::vector<bool> tried_good;
  // The evaluable point with the smallest residuals so far (in log p), and their sum of squares.
  std::vector<double> best;
  double best_chisq = std::numeric_limits<double>::infinity();
  bool evaluable(const gsl_vector* x) const {
    for (std::size_t k = tried.size(); k-- > 0;) {
      bool same = true;
      for (std::size_t i = 0; same && i < tried[k].size(); ++i) same = tried[k][i] == gsl_vector_get(x, i);
      if (same) return tried_good[k];
    }
    return false;
  }
};

constexpr double kFailedResidual = 1e6;
// A trial point more than 10× away from the best point so far in any parameter is answered as a
// failed run without running the model. Levenberg-Marquardt's first steps are nearly Gauss-Newton
// and overshoot by orders of magnitude (Fig. 1a: c from 0.1 to 117-182, four rejected trials that
// ran the interface model to its marker cap, 5.2 s of an 11 s fit); a refused step costs nothing
// and shrinks the next one the same way. The fit still reaches any value, 10× per step at most.
const double kMaxLogStep = std::log(10.0);

int fit_f(const gsl_vector* x, void* data, gsl_vector* f) {
  auto* d = static_cast<FitData*>(data);
  bool near = true;
  for (std::size_t i = 0; i < d->best.size(); ++i)
    near = near && std::fabs(gsl_vector_get(x, i) - d->best[i]) <= kMaxLogStep;
  for (std::size_t i = 0; i < d->p.size(); ++i) d->p[i] = std::exp(gsl_vector_get(x, i));
  bool good = near && (*d->residuals)(d->p, d->r);
  for (std::size_t i = 0; good && i < d->r.size(); ++i) good = std::isfinite(d->r[i]);
  if (good) {
    double chisq = 0;
    for (double v : d->r) chisq += v * v;
    if (chisq < d->best_chisq) {
      d->best_chisq = chisq;
      d->best.resize(d->p.size());
      for (std::size_t i = 0; i < d->best.size(); ++i) d->best[i] = gsl_vector_get(x, i);
    }
  }
  // A failed model run (e.g. the interface folds and runs out of markers at a huge c) gets a huge
  // but finite residual, so the trust region rejects the step and shrinks. Returning an error
  // instead made GSL retry the very same step until the iteration limit (measured: 38 runs at
  // c = 835, 4 s each).
  for (std::size_t i = 0; i < d->r.size(); ++i) gsl_vector_set(f, i, good ? d->r[i] : kFailedResidual);
  std::vector<double> at(d->p.size());
  for (std::size_t i = 0; i < at.size(); ++i) at[i] = gsl_vector_get(x, i);
  d->tried.push_back(std::move(at));
  d->tried_good.push_back(good);
  return GSL_SUCCESS;
}

// Step of the Jacobian's central differences, in log p (±3 % in p). The residuals are not a
// smooth function of p on small scales: the interface model remeshes (inserts markers where a
// threshold is crossed), and a rough measured interface under a strong shear remeshes often, so
// two runs 1e-5 apart in c differ by ~1 % of the amplitude (measured on a noisy 80 cm interface
// under a tabulated 27 cm/s drive: chi² 1.14, 1.10, 1.13, 1.09 at c = 0.150000, 0.150285,
// 0.150229, 0.150230). GSL's forward difference of step 1e-3·|log p| differenced that noise, got
// the slope's sign wrong, and its trust region shrank until a step of 1e-5 passed the step test:
// the fit "converged" at its start. ±3 % sees the model's dependence on p (a change of ~3 % of
// the growth) far above that noise.
constexpr double kJacobianStep = 0.03;

int fit_df(const gsl_vector* x, void* data, gsl_matrix* J) {
  auto* d = static_cast<FitData*>(data);
  const std::size_t n = d->r.size(), np = x->size;
  std::unique_ptr<gsl_vector, void (*)(gsl_vector*)> xp(gsl_vector_alloc(np), gsl_vector_free);
  std::unique_ptr<gsl_vector, void (*)(gsl_vector*)> fp(gsl_vector_alloc(n), gsl_vector_free);
  std::unique_ptr<gsl_vector, void (*)(gsl_vector*)> fm(gsl_vector_alloc(n), gsl_vector_free);
  std::unique_ptr<gsl_vector, void (*)(gsl_vector*)> f0(gsl_vector_alloc(n), gsl_vector_free);
  bool have_f0 = false;
  for (std::size_t j = 0; j < np; ++j) {
    gsl_vector_memcpy(xp.get(), x);
    gsl_vector_set(xp.get(), j, gsl_vector_get(x, j) + kJacobianStep);
    fit_f(xp.get(), data, fp.get());
    const bool up = d->tried_good.back();
    gsl_vector_set(xp.get(), j, gsl_vector_get(x, j) - kJacobianStep);
    fit_f(xp.get(), data, fm.get());
    const bool down = d->tried_good.back();
    if (up != down && !have_f0) {  // one side failed: a one-sided difference from x itself
      fit_f(x, data, f0.get());
      have_f0 = d->tried_good.back();
    }
    for (std::size_t i = 0; i < n; ++i) {
      double g = 0;
      if (up && down)
        g = (gsl_vector_get(fp.get(), i) - gsl_vector_get(fm.get(), i)) / (2 * kJacobianStep);
      else if (up && have_f0)
        g = (gsl_vector_get(fp.get(), i) - gsl_vector_get(f0.get(), i)) / kJacobianStep;
      else if (down && have_f0)
        g = (gsl_vector_get(f0.get(), i) - gsl_vector_get(fm.get(), i)) / kJacobianStep;
      gsl_matrix_set(J, i, j, g);  // 0 where the model ran on neither side: p is unconstrained
    }
  }
  return GSL_SUCCESS;
}

struct WorkspaceDeleter {
  void operator()(gsl_multifit_nlinear_workspace* w) const { gsl_multifit_nlinear_free(w); }
};
struct MatrixDeleter {
  void operator()(gsl_matrix* m) const { gsl_matrix_free(m); }
};

}  // namespace

ParameterFit fit_positive_parameters(
    const std::function<bool(const std::vector<double>&, std::vector<double>&)>& residuals,
    const std::vector<double>& initial, std::size_t n_residuals, int max_iterations) {
  ParameterFit fit;
  const std::size_t np = initial.size();
  if (np == 0 || n_residuals < np) {
    fit.message = "fewer data points than parameters";
    return fit;
  }
  for (double v : initial)
    if (!(v > 0) || !std::isfinite(v)) {
      fit.message = "initial parameters must be positive";
      return fit;
    }
  FitData data;
  data.residuals = &residuals;
  data.p.resize(np);
  data.r.resize(n_residuals);
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = fit_f;
  fdf.df = fit_df;  // central differences of step kJacobianStep: each evaluation is a model run
  fdf.n = n_residuals;
  fdf.p = np;
  fdf.params = &data;
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  std::unique_ptr<gsl_multifit_nlinear_workspace, WorkspaceDeleter> w(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n_residuals, np));
  gsl_vector* x0 = gsl_vector_alloc(np);
  for (std::size_t i = 0; i < np; ++i) gsl_vector_set(x0, i, std::log(initial[i]));
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  int status = gsl_multifit_nlinear_init(x0, &fdf, w.get());
  gsl_vector_free(x0);
  int info = 0;
  // Stop when a step changes log p by < 1e-5 (p by 0.001 %) or the gradient is ~1e-6 of the
  // residuals: the residuals carry the ODE runs' noise (rtol ≥ 1e-4), so tighter tolerances
  // (1e-10) are never met and the fit runs to the iteration limit although p has long settled
  // (measured: fig1a shortened, 40 iterations, 184 s).
  //
  // The step test also passes when the trust region has shrunk after rejected steps (a noisy
  // residual rejects steps that a smooth one would take), which is no optimum. So a converged fit
  // is started again from where it stopped, with a fresh trust region: at an optimum the restart
  // stays (its first steps move log p by less than kRestartMove), elsewhere it goes on. At most
  // kRestarts times; the iterations of every start count against max_iterations.
  constexpr int kRestarts = 4;
  constexpr double kRestartMove = 1e-3;  // in log p: 0.1 %, far below any quoted error
  int used = 0;
  for (int start = 0; status == GSL_SUCCESS && start <= kRestarts; ++start) {
    const int left = max_iterations - used;
    if (left <= 0) {
      status = GSL_EMAXITER;
      break;
    }
    std::vector<double> from(np);
    for (std::size_t i = 0; i < np; ++i) from[i] = gsl_vector_get(gsl_multifit_nlinear_position(w.get()), i);
    if (start > 0) {
      gsl_vector* xs = gsl_vector_alloc(np);
      for (std::size_t i = 0; i < np; ++i) gsl_vector_set(xs, i, from[i]);
      status = gsl_multifit_nlinear_init(xs, &fdf, w.get());
      gsl_vector_free(xs);
      if (status != GSL_SUCCESS) break;
    }
    status = gsl_multifit_nlinear_driver(static_cast<std::size_t>(left), 1e-5, 1e-6, 0.0, nullptr, nullptr,
                                         &info, w.get());
    used += static_cast<int>(gsl_multifit_nlinear_niter(w.get()));
    if (start > 0 && info == GSL_ENOPROG && status == GSL_EMAXITER) {
      status = GSL_SUCCESS;  // a restart found no better step: the previous start's end stands
      break;
    }
    if (status != GSL_SUCCESS) break;
    double moved = 0;
    for (std::size_t i = 0; i < np; ++i)
      moved = std::max(moved, std::fabs(gsl_vector_get(gsl_multifit_nlinear_position(w.get()), i) - from[i]));
    if (start > 0 && moved < kRestartMove) break;
  }
  if (status != GSL_SUCCESS && status != GSL_EMAXITER) {
    gsl_set_error_handler(old);
    fit.message = std::string("GSL nonlinear fit failed: ") + gsl_strerror(status);
    return fit;
  }
  const gsl_vector* x = gsl_multifit_nlinear_position(w.get());
  const gsl_vector* f = gsl_multifit_nlinear_residual(w.get());
  const gsl_matrix* J = gsl_multifit_nlinear_jac(w.get());
  std::unique_ptr<gsl_matrix, MatrixDeleter> cov(gsl_matrix_alloc(np, np));
  gsl_multifit_nlinear_covar(J, 0.0, cov.get());
  gsl_set_error_handler(old);
  double chisq = 0;
  gsl_blas_ddot(f, f, &chisq);
  const double dof = static_cast<double>(n_residuals - np);
  const double scale = dof > 0 ? std::sqrt(chisq / dof) : 0.0;
  fit.iterations = used;
  fit.rms = std::sqrt(chisq / static_cast<double>(n_residuals));
  // The residuals are a time series (frame after frame): widen the errors for their correlation.
  std::vector<double> res(n_residuals), design(n_residuals * np);
  for (std::size_t j = 0; j < n_residuals; ++j) {
    res[j] = gsl_vector_get(f, j);
    for (std::size_t i = 0; i < np; ++i) design[j * np + i] = gsl_matrix_get(J, j, i);
  }
  const SerialCorrection sc = serial_correction(res, design, np);
  fit.rho = sc.rho;
  for (std::size_t i = 0; i < np; ++i) {
    const double p = std::exp(gsl_vector_get(x, i));
    const double err_log = scale * sc.factor[i] * std::sqrt(std::max(0.0, gsl_matrix_get(cov.get(), i, i)));
    fit.values.push_back(p);
    fit.errors.push_back(p * err_log);  // d p = p d(log p)
  }
  fit.ok = std::all_of(fit.values.begin(), fit.values.end(), [](double v) { return std::isfinite(v); }) &&
           std::all_of(fit.errors.begin(), fit.errors.end(), [](double v) { return std::isfinite(v); });
  if (!fit.ok) fit.message = "fit produced non-finite values";
  const bool finite_values = fit.ok;
  if (status == GSL_EMAXITER) {  // not converged: the values are wherever the last step left them
    fit.ok = false;
    fit.message = "stopped at the iteration limit without converging";
  }
  if (!data.evaluable(x)) {  // the fit never left the failed start: no evaluable point was found
    fit.ok = false;
    fit.message = "the model could not be evaluated at the initial parameters (nor near them)";
    return fit;
  }
  // A parameter the residuals do not depend on at the optimum (e.g. c driven towards 0 because the
  // model cannot grow like the data in the window) has no error bar: GSL's covariance drops its
  // column and reports 0. Say so instead of returning a value with a zero error.
  const double rnorm = std::sqrt(chisq);
  for (std::size_t i = 0; finite_values && i < np; ++i) {
    double cn = 0;
    for (std::size_t j = 0; j < n_residuals; ++j) cn += std::pow(gsl_matrix_get(J, j, i), 2);
    if (!(std::sqrt(cn) > 1e-8 * std::max(rnorm, 1e-300)) || !(fit.errors[i] > 0)) {
      fit.ok = false;
      fit.message = "parameter " + std::to_string(i) + " is not constrained by the data (it ran to " +
                    std::to_string(fit.values[i]) + " where the residuals no longer depend on it)";
    }
  }
  return fit;
}

}  // namespace granmix
