// Periodic-spline remeshing of the marker chain (insert above h_max, drop below h_min). The spline
// is GSL's periodic cubic spline in s (cumulative chord length) of X − L s/S and of Y.
#include "interface/remesh.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

namespace granmix {

namespace {
struct InterpDeleter {
  void operator()(gsl_interp* p) const { gsl_interp_free(p); }
};
using InterpPtr = std::unique_ptr<gsl_interp, InterpDeleter>;

// The chain as a closed parametric periodic spline through P_0 … P_n = P_0 + (L, 0).
class PeriodicSpline {
 public:
  explicit PeriodicSpline(const InterfaceCurve& c) : L_(c.L) {
    const std::size_t n = c.size();
    s_.resize(n + 1);
    xt_.resize(n + 1);
    y_.resize(n + 1);
    s_[0] = 0;
    for (std::size_t i = 0; i < n; ++i) s_[i + 1] = s_[i] + segment_length(c, i);
    S_ = s_[n];
    if (!(S_ > 0)) throw std::invalid_argument("remesh: chain has zero length");
    for (std::size_t i = 0; i < n; ++i) {
      xt_[i] = c.X[i] - L_ * s_[i] / S_;
      y_[i] = c.Y[i];
    }
    xt_[n] = xt_[0];  // X_n − L = X_0: periodic exactly
    y_[n] = y_[0];
    // Coincident markers make s non-increasing; the caller drops them first (h_min > 0).
    for (std::size_t i = 0; i < n; ++i)
      if (!(s_[i + 1] > s_[i])) throw std::invalid_argument("remesh: coincident markers");
    gsl_error_handler_t* old = gsl_set_error_handler_off();
    ix_.reset(gsl_interp_alloc(gsl_interp_cspline_periodic, n + 1));
    iy_.reset(gsl_interp_alloc(gsl_interp_cspline_periodic, n + 1));
    int rc = (ix_ && iy_) ? gsl_interp_init(ix_.get(), s_.data(), xt_.data(), n + 1) : GSL_ENOMEM;
    if (rc == GSL_SUCCESS) rc = gsl_interp_init(iy_.get(), s_.data(), y_.data(), n + 1);
    gsl_set_error_handler(old);
    if (rc != GSL_SUCCESS)
      throw std::runtime_error(std::string("remesh: periodic spline failed: ") + gsl_strerror(rc));
  }
  double s(std::size_t i) const { return s_[i]; }
  double total() const { return S_; }
  void eval(double s, double* x, double* y) const {
    s = std::min(std::max(s, 0.0), S_);
    *x = gsl_interp_eval(ix_.get(), s_.data(), xt_.data(), s, nullptr) + L_ * s / S_;
    *y = gsl_interp_eval(iy_.get(), s_.data(), y_.data(), s, nullptr);
  }

 private:
  double L_, S_ = 0;
  std::vector<double> s_, xt_, y_;
  InterpPtr ix_, iy_;
};

double dist(double x0, double y0, double x1, double y1) { return std::hypot(x1 - x0, y1 - y0); }

// Greedy pass: keep a marker only if it is ≥ h_min from the last kept one (and from the closure).
InterfaceCurve drop_short(const InterfaceCurve& c, double h_min, std::size_t* dropped) {
  const std::size_t n = c.size();
  std::vector<std::size_t> keep{0};
  for (std::size_t j = 1; j < n; ++j)
    if (dist(c.X[keep.back()], c.Y[keep.back()], c.X[j], c.Y[j]) >= h_min) keep.push_back(j);
  while (keep.size() > 3 &&
         dist(c.X[keep.back()], c.Y[keep.back()], c.X[0] + c.L, c.Y[0]) < h_min)
    keep.pop_back();
  InterfaceCurve out;
  out.L = c.L;
  out.time = c.time;
  for (std::size_t j : keep) {
    out.X.push_back(c.X[j]);
    out.Y.push_back(c.Y[j]);
  }
  *dropped += n - keep.size();
  return out;
}

// Subdivide every segment longer than h_max on the spline through `c`.
InterfaceCurve insert_long(const InterfaceCurve& c, double h_max, int max_markers,
                           std::size_t* inserted) {
  const std::size_t n = c.size();
  std::vector<std::size_t> pieces(n, 1);
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double h = segment_length(c, i);
    if (h > h_max) pieces[i] = static_cast<std::size_t>(std::ceil(h / h_max));
    total += pieces[i];
    if (total > static_cast<std::size_t>(max_markers))
      throw MarkerCapError("remeshing needs more than max_markers = " +
                           std::to_string(max_markers) + " markers at t = " +
                           std::to_string(c.time) + " s (raise [model] max_markers or h_max)");
  }
  if (total == n) return c;
  const PeriodicSpline sp(c);
  InterfaceCurve out;
  out.L = c.L;
  out.time = c.time;
  out.X.reserve(total);
  out.Y.reserve(total);
  for (std::size_t i = 0; i < n; ++i) {
    out.X.push_back(c.X[i]);
    out.Y.push_back(c.Y[i]);
    const double s0 = sp.s(i), s1 = sp.s(i + 1);
    for (std::size_t m = 1; m < pieces[i]; ++m) {
      double x, y;
      sp.eval(s0 + (s1 - s0) * static_cast<double>(m) / pieces[i], &x, &y);
      out.X.push_back(x);
      out.Y.push_back(y);
    }
    *inserted += pieces[i] - 1;
  }
  return out;
}
}  // namespace

bool needs_remesh(const InterfaceCurve& c, const RemeshOptions& o) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double h = segment_length(c, i);
    if (h > o.h_max || h < o.h_min) return true;
  }
  return false;
}

InterfaceCurve remesh(const InterfaceCurve& c, const RemeshOptions& o, RemeshStats* stats) {
  if (!(o.h_max > 0) || !(o.h_min > 0) || o.h_min > o.h_max / 3)
    throw std::invalid_argument("remesh: need 0 < h_min <= h_max/3 (h_min = " +
                                std::to_string(o.h_min) + ", h_max = " + std::to_string(o.h_max) +
                                ")");
  if (c.size() < 3) throw std::invalid_argument("remesh: need at least 3 markers");
  RemeshStats st;
  InterfaceCurve cur = c;
  // Dropping can open long segments and spline insertion can (rarely, in tight curls) leave a
  // chord above h_max, so alternate until the chain is within bounds; 8 rounds is ample.
  for (int round = 0; round < 8 && needs_remesh(cur, o); ++round) {
    cur = drop_short(cur, o.h_min, &st.dropped);
    cur = insert_long(cur, o.h_max, o.max_markers, &st.inserted);
  }
  if (stats) *stats = st;
  return cur;
}

}  // namespace granmix
