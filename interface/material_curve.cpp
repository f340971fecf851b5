// Labelled markers on the material curve: the initial curve as a function of the label, cubic
// interpolation in the label with an error estimate, and the placer that advects new markers
// from the latest state where interpolation is accurate enough (or from the initial curve).
#include "interface/material_curve.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace granmix {

// ---------------------------------------------------------------------------------------------
// PeriodicSpline

struct PeriodicSpline::Impl {
  double L = 0, S = 0;
  std::vector<double> s, xt, y;
  gsl_interp* ix = nullptr;
  gsl_interp* iy = nullptr;
  ~Impl() {
    if (ix) gsl_interp_free(ix);
    if (iy) gsl_interp_free(iy);
  }
};

PeriodicSpline::PeriodicSpline(const InterfaceCurve& c) {
  auto im = std::make_shared<Impl>();
  const std::size_t n = c.size();
  im->L = c.L;
  im->s.resize(n + 1);
  im->xt.resize(n + 1);
  im->y.resize(n + 1);
  im->s[0] = 0;
  for (std::size_t i = 0; i < n; ++i) im->s[i + 1] = im->s[i] + segment_length(c, i);
  im->S = im->s[n];
  if (!(im->S > 0)) throw std::invalid_argument("remesh: chain has zero length");
  for (std::size_t i = 0; i < n; ++i) {
    im->xt[i] = c.X[i] - c.L * im->s[i] / im->S;
    im->y[i] = c.Y[i];
  }
  im->xt[n] = im->xt[0];  // X_n − L = X_0: periodic exactly
  im->y[n] = im->y[0];
  // Coincident markers make s non-increasing; the caller drops them first (h_min > 0).
  for (std::size_t i = 0; i < n; ++i)
    if (!(im->s[i + 1] > im->s[i])) throw std::invalid_argument("remesh: coincident markers");
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  im->ix = gsl_interp_alloc(gsl_interp_cspline_periodic, n + 1);
  im->iy = gsl_interp_alloc(gsl_interp_cspline_periodic, n + 1);
  int rc = (im->ix && im->iy) ? gsl_interp_init(im->ix, im->s.data(), im->xt.data(), n + 1) : GSL_ENOMEM;
  if (rc == GSL_SUCCESS) rc = gsl_interp_init(im->iy, im->s.data(), im->y.data(), n + 1);
  gsl_set_error_handler(old);
  if (rc != GSL_SUCCESS)
    throw std::runtime_error(std::string("remesh: periodic spline failed: ") + gsl_strerror(rc));
  impl_ = std::move(im);
}

double PeriodicSpline::s(std::size_t i) const { return impl_->s[i]; }
double PeriodicSpline::total() const { return impl_->S; }

void PeriodicSpline::eval(double s, double* x, double* y) const {
  const Impl& im = *impl_;
  s = std::min(std::max(s, 0.0), im.S);
  *x = gsl_interp_eval(im.ix, im.s.data(), im.xt.data(), s, nullptr) + im.L * s / im.S;
  *y = gsl_interp_eval(im.iy, im.s.data(), im.y.data(), s, nullptr);
}

// ---------------------------------------------------------------------------------------------
// MaterialLine

MaterialLine MaterialLine::sine(double L, double amplitude, double wavenumber, double y0) {
  MaterialLine m;
  m.L_ = m.span_ = L;
  m.amplitude_ = amplitude;
  m.wavenumber_ = wavenumber;
  m.y0_ = y0;
  return m;
}

MaterialLine MaterialLine::through(const InterfaceCurve& c, std::vector<double>* labels) {
  MaterialLine m;
  m.L_ = c.L;
  auto sp = std::make_shared<const PeriodicSpline>(c);
  m.span_ = sp->total();
  if (labels) {
    labels->resize(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) (*labels)[i] = sp->s(i);
  }
  m.spline_ = std::move(sp);
  return m;
}

void MaterialLine::at(double a, double* x, double* y) const {
  if (!spline_) {
    *x = a;
    *y = y0_ + amplitude_ * std::sin(wavenumber_ * a);
    return;
  }
  const double m = std::floor(a / span_);
  spline_->eval(a - m * span_, x, y);
  *x += m * L_;
}

// ---------------------------------------------------------------------------------------------
// Interpolation in a chain parameter

namespace {
// Cubic Lagrange through nodes (p_j, x_j, y_j), j = 0..3, at a.
void cubic(const double* p, const double* x, const double* y, double a, double* xo, double* yo) {
  double sx = 0, sy = 0;
  for (int j = 0; j < 4; ++j) {
    double w = 1;
    for (int m = 0; m < 4; ++m)
      if (m != j) w *= (a - p[m]) / (p[j] - p[m]);
    sx += w * x[j];
    sy += w * y[j];
  }
  *xo = sx;
  *yo = sy;
}
}  // namespace

Interpolated interpolate_chain(const InterfaceCurve& c, const std::vector<double>& p, double span, double a) {
  const long n = static_cast<long>(c.size());
  if (n < 3 || static_cast<long>(p.size()) != n || !(span > 0))
    throw std::invalid_argument("interpolate_chain: need ≥ 3 markers with parameters");
  const double m = std::floor((a - p[0]) / span);
  const double ar = a - m * span;
  const long i = static_cast<long>(std::upper_bound(p.begin(), p.end(), ar) - p.begin()) - 1;
  double pp[6], xx[6], yy[6];
  for (long j = 0; j < 6; ++j) {
    const long g = i - 2 + j;
    const long q = g >= 0 ? g / n : -((-g + n - 1) / n);  // floor(g / n)
    const long r = g - q * n;
    pp[j] = p[static_cast<std::size_t>(r)] + q * span;
    xx[j] = c.X[static_cast<std::size_t>(r)] + q * c.L;
    yy[j] = c.Y[static_cast<std::size_t>(r)];
  }
  Interpolated out;
  if (n < 6) {  // too few for the stencils: the chord, with its own length as the estimate
    const double f = (ar - pp[2]) / (pp[3] - pp[2]);
    out.x = xx[2] + f * (xx[3] - xx[2]) + m * c.L;
    out.y = yy[2] + f * (yy[3] - yy[2]);
    out.estimate = std::hypot(xx[3] - xx[2], yy[3] - yy[2]);
    return out;
  }
  double xc, yc, xl, yl, xr, yr;
  cubic(pp + 1, xx + 1, yy + 1, ar, &xc, &yc);
  cubic(pp, xx, yy, ar, &xl, &yl);
  cubic(pp + 2, xx + 2, yy + 2, ar, &xr, &yr);
  out.x = xc + m * c.L;
  out.y = yc;
  out.estimate = std::max(std::hypot(xl - xc, yl - yc), std::hypot(xr - xc, yr - yc));
  if (!std::isfinite(out.estimate)) out.estimate = std::numeric_limits<double>::max();
  return out;
}

// ---------------------------------------------------------------------------------------------
// MarkerPlacer

MarkerPlacer::MarkerPlacer(MaterialLine line, const KinematicField& field, std::string method,
                           const IntegratorOptions& options, double t0, double piece)
    : line_(std::move(line)),
      field_(field),
      method_(std::move(method)),
      options_(options),
      t0_(t0),
      piece_(piece),
      tol_(options.atol + options.rtol * line_.L()) {}

void MarkerPlacer::checkpoint(const InterfaceCurve& c) {
  if (!(c.time > t0_) || c.label.size() != c.size()) return;
  if (!states_.empty() && states_.back().time >= c.time) states_.pop_back();  // same time: newer
  states_.push_back(c);
  // Thin to roughly geometric ages: drop the state whose removal opens the smallest gap for its
  // age (the newest is always kept).
  while (states_.size() > max_checkpoints) {
    const double now = states_.back().time;
    std::size_t drop = 0;
    double best = std::numeric_limits<double>::max();
    for (std::size_t i = 0; i + 1 < states_.size(); ++i) {
      const double before = i == 0 ? t0_ : states_[i - 1].time;
      const double score = (states_[i + 1].time - before) / (now - states_[i].time);
      if (score < best) best = score, drop = i;
    }
    states_.erase(states_.begin() + static_cast<long>(drop));
  }
}

namespace {
// The present segment that label a splits: markers i0, i0 + 1 (periodically), labels
// a_lo ≤ a < a_hi, chord h_now; `periods` is how many label spans a lies beyond the first marker.
struct SplitSegment {
  std::size_t i0;
  double periods, a_lo, a_hi, h_now;
};

SplitSegment split_segment(const InterfaceCurve& current, double a) {
  const long nc = static_cast<long>(current.size());
  const double m = std::floor((a - current.label[0]) / current.label_span);
  const double ar = a - m * current.label_span;
  const long i = static_cast<long>(std::upper_bound(current.label.begin(), current.label.end(), ar) -
                                   current.label.begin()) -
                 1;
  const std::size_t i0 = static_cast<std::size_t>(i), i1 = static_cast<std::size_t>((i + 1) % nc);
  const double wrap = i + 1 < nc ? 0.0 : 1.0;
  const double a_lo = current.label[i0] + m * current.label_span;
  const double a_hi = current.label[i1] + (m + wrap) * current.label_span;
  const double h_now =
      std::hypot(current.X[i1] + wrap * current.L - current.X[i0], current.Y[i1] - current.Y[i0]);
  return {i0, m, a_lo, a_hi, h_now};
}
}  // namespace

// A start is usable while the slip along the curve, (e + tol)·S, is ≤ kSlip·h_now.
constexpr double kSlip = 1e-3;
void MarkerPlacer::place(const InterfaceCurve& current, const std::vector<double>& labels,
                         std::vector<double>* X, std::vector<double>* Y, std::vector<double>* estimate) {
  const std::size_t n = labels.size();
  X->assign(n, 0.0);
  Y->assign(n, 0.0);
  estimate->assign(n, 0.0);
  const double t = current.time;
  // source[q]: −1 the present chain, 0..states−1 a stored state, states = the initial curve.
  const long initial = static_cast<long>(states_.size());
  std::vector<long> source(n, initial);
  std::vector<std::vector<std::size_t>> groups(states_.size() + 1);
  std::vector<double> sx(n), sy(n);
  for (std::size_t q = 0; q < n; ++q) {
    const double a = labels[q];
    const SplitSegment seg = split_segment(current, a);
    const double a_lo = seg.a_lo, a_hi = seg.a_hi, h_now = seg.h_now;
    const Interpolated now = interpolate_chain(current, current.label, current.label_span, a);
    // Candidates, latest first: the present chain (j = −1), the stored states, the initial
    // curve; the first whose interpolation estimate e is ≤ tol is taken. Advected from time T,
    // a position error grows along the curve with the stretching S = h_now/h_T of the segment
    // (and shrinks across it: the flow keeps areas), so a start also needs the slip along the
    // curve, (e + tol)·S, to be ≤ kSlip·h_now (near a hyperbolic point S ~ e^{σt}).
    long best = -1;
    double best_est = now.estimate, bx = now.x, by = now.y;
    bool found = now.estimate <= tol_ && now.estimate <= kSlip * h_now;
    auto consider = [&](long j, double est, double h_then, double x, double y) {
      if (found) return;
      const double S = h_then > 0 ? h_now / h_then : std::numeric_limits<double>::max();
      if (est <= tol_ && (est + tol_) * S <= kSlip * h_now)
        found = true, best = j, best_est = est, bx = x, by = y;
    };
    for (long j = initial - 1; j >= 0 && !found; --j) {
      const InterfaceCurve& s = states_[static_cast<std::size_t>(j)];
      if (!(s.time < t)) continue;
      const Interpolated it = interpolate_chain(s, s.label, s.label_span, a);
      if (it.estimate > tol_) continue;
      const Interpolated lo = interpolate_chain(s, s.label, s.label_span, a_lo);
      const Interpolated hi = interpolate_chain(s, s.label, s.label_span, a_hi);
      consider(j, it.estimate, std::hypot(hi.x - lo.x, hi.y - lo.y), it.x, it.y);
    }
    if (!found) {
      double x, y, xl, yl, xh, yh;
      line_.at(a, &x, &y);
      line_.at(a_lo, &xl, &yl);
      line_.at(a_hi, &xh, &yh);
      consider(initial, 0.0, std::hypot(xh - xl, yh - yl), x, y);
    }
    if (!found) {
      // No start qualifies: from the initial curve anyway, its estimate the slip tol·S (capped
      // at the segment); the remesher rejects the marker if it lands off its segment.
      double x, y, xl, yl, xh, yh;
      line_.at(a, &x, &y);
      line_.at(a_lo, &xl, &yl);
      line_.at(a_hi, &xh, &yh);
      const double h0 = std::hypot(xh - xl, yh - yl);
      best = initial, bx = x, by = y;
      best_est = h0 > 0 ? std::min(h_now, tol_ * h_now / h0) : h_now;
    }
    (*estimate)[q] = best_est;
    if (best == -1) {
      source[q] = -1;
      (*X)[q] = bx;
      (*Y)[q] = by;
      continue;
    }
    source[q] = best;
    sx[q] = bx;
    sy[q] = by;
    groups[static_cast<std::size_t>(best)].push_back(q);
  }
  advance_groups(groups, sx, sy, t, X, Y);
  stats_.placed += static_cast<long>(n);
  for (double e : *estimate) stats_.max_estimate = std::max(stats_.max_estimate, e);
}

bool MarkerPlacer::resolvable(double a0, double a1) const {
  // Fewer than 64 representable labels between the ends: the labels cannot be refined further.
  const double ulp = std::numeric_limits<double>::epsilon() * std::max(std::fabs(a0), std::fabs(a1));
  if (!(a1 - a0 > 64 * ulp)) return false;
  auto it = std::upper_bound(unresolved_.begin(), unresolved_.end(),
                             std::make_pair(a0, std::numeric_limits<double>::max()));
  if (it == unresolved_.begin()) return true;
  --it;
  return !(it->first <= a0 && a1 <= it->second);
}

void MarkerPlacer::mark_unresolved(double a0, double a1) {
  if (!resolvable(a0, a1) && a1 - a0 > 0) {
    auto it = std::upper_bound(unresolved_.begin(), unresolved_.end(),
                               std::make_pair(a0, std::numeric_limits<double>::max()));
    if (it != unresolved_.begin() && (it - 1)->first <= a0 && a1 <= (it - 1)->second) return;  // known
  }
  ++stats_.unresolved;
  // Insert and merge overlapping intervals.
  std::vector<std::pair<double, double>> out;
  out.reserve(unresolved_.size() + 1);
  bool placed = false;
  for (const auto& iv : unresolved_) {
    if (!placed && a0 < iv.first) out.emplace_back(a0, a1), placed = true;
    out.push_back(iv);
  }
  if (!placed) out.emplace_back(a0, a1);
  unresolved_.clear();
  for (const auto& iv : out) {
    if (!unresolved_.empty() && iv.first <= unresolved_.back().second)
      unresolved_.back().second = std::max(unresolved_.back().second, iv.second);
    else
      unresolved_.push_back(iv);
  }
}

void MarkerPlacer::advance_groups(const std::vector<std::vector<std::size_t>>& groups,
                                  const std::vector<double>& sx, const std::vector<double>& sy, double t,
                                  std::vector<double>* X, std::vector<double>* Y) {
  const std::size_t n = X->size();
  // GSL msbdf builds a dense Jacobian: small batches for it; the others take a group at once.
  const std::size_t batch = method_ == "msbdf" ? 32 : n + 1;
  for (std::size_t j = 0; j < groups.size(); ++j) {
    const std::vector<std::size_t>& g = groups[j];
    const double from = j == states_.size() ? t0_ : states_[j].time;
    for (std::size_t b0 = 0; b0 < g.size(); b0 += batch) {
      const std::size_t b1 = std::min(g.size(), b0 + batch);
      std::vector<double> y(2 * (b1 - b0));
      for (std::size_t q = b0; q < b1; ++q) {
        y[2 * (q - b0)] = sx[g[q]];
        y[2 * (q - b0) + 1] = sy[g[q]];
      }
      if (t - from > 1e-12 * std::max(1.0, std::fabs(t))) {
        auto in = make_integrator(method_, field_, options_);
        in->reset(from, y);
        // Pieces no longer than the run's own check interval, so max_steps means the same.
        const long pieces = std::max(1L, static_cast<long>(std::ceil((t - from) / piece_)));
        for (long m = 1; m <= pieces; ++m) in->advance(m == pieces ? t : from + (t - from) * m / pieces, y);
      }
      for (std::size_t q = b0; q < b1; ++q) {
        (*X)[g[q]] = y[2 * (q - b0)];
        (*Y)[g[q]] = y[2 * (q - b0) + 1];
      }
    }
    stats_.integrated += static_cast<long>(g.size());
    if (j == states_.size()) stats_.from_start += static_cast<long>(g.size());
    stats_.marker_seconds += static_cast<double>(g.size()) * (t - from);
  }
}

}  // namespace granmix
