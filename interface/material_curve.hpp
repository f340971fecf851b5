// The interface as a material curve: every marker carries a Lagrangian label a, the parameter of
// the material point it stands for on the initial curve P0(a). A marker inserted by the remesher
// is placed by advecting P0(a), or its position in an earlier state of the chain where a's
// neighbours were close enough for interpolation in a to be accurate, with the run's integrator
// and tolerances: new markers lie on the material curve to the ODE's accuracy instead of on a
// spline through the present markers (which cuts across the curls by O(h⁴κ³) and lets markers
// escape across the separatrix of a constant shear).
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "continuum/kinematic_field.hpp"
#include "interface/cvode_advector.hpp"
#include "interface/interface_curve.hpp"

namespace granmix {

// GSL's periodic cubic spline through the closed chain P_0 … P_n = P_0 + (L, 0), parametrised by
// cumulative chord length s, of X − L s/S and of Y.
class PeriodicSpline {
 public:
  explicit PeriodicSpline(const InterfaceCurve& c);
  double s(std::size_t i) const;                    // chord length from marker 0 to marker i (i ≤ n)
  double total() const;                             // S, the polygon length
  void eval(double s, double* x, double* y) const;  // s in [0, S]

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

// The initial curve P0(a) as a function of the label, with P0(a + span) = P0(a) + (L, 0).
class MaterialLine {
 public:
  // Y = y0 + amplitude sin(wavenumber X), label a = X (exact: flat and sine initial curves).
  static MaterialLine sine(double L, double amplitude, double wavenumber, double y0 = 0.0);
  // The periodic spline through c (the initial curve from a file or a DEM frame), label = chord
  // length; *labels gets the labels of c's markers.
  static MaterialLine through(const InterfaceCurve& c, std::vector<double>* labels);

  void at(double a, double* x, double* y) const;
  double span() const { return span_; }
  double L() const { return L_; }

 private:
  double L_ = 0, span_ = 0;
  double amplitude_ = 0, wavenumber_ = 0, y0_ = 0;
  std::shared_ptr<const PeriodicSpline> spline_;  // null: the analytic sine
};

// Cubic Lagrange interpolation of the chain in a parameter p (labels, or chord length), sorted
// along the chain with p_0 ≤ a < p_0 + span, continued periodically (p + span ↔ X + L). The
// estimate is the largest distance between the centred cubic and the two cubics shifted by one
// marker: the same order, h⁴ P⁗, as the cubic's own error.
struct Interpolated {
  double x = 0, y = 0, estimate = 0;  // cm
};
Interpolated interpolate_chain(const InterfaceCurve& c, const std::vector<double>& p, double span, double a);

struct PlacementStats {
  long placed = 0;            // markers placed by label
  long integrated = 0;        // of them, advected from an earlier state (the rest interpolated)
  long from_start = 0;        // of those, from the initial curve
  long on_spline = 0;         // kept for the reports: label placement no longer uses the spline
  long rejected = 0;          // placed off their segment (not computable): not inserted
  long unresolved = 0;        // label intervals given up (rejected, or gaps at label round-off)
  double marker_seconds = 0;  // Σ over integrated markers of the time they were advected, s
  double max_estimate = 0;    // cm, largest estimated placement error (0 from the initial curve)
};

// Places markers by label at the chain's present time. Keeps a thinned ladder of earlier states
// (checkpoint after each remesh): a marker is taken from the latest state (the present one
// first) whose interpolation estimate is ≤ tol = atol + rtol·L and whose stretching since then
// keeps the slip along the curve small, else from the initial curve (exact), and advected from
// there with the run's integrator and tolerances; where no start qualifies (near a hyperbolic
// point, where the flow amplifies any error by e^{σt}) it is advected from the initial curve all
// the same, and the remesher checks the result: a marker that does not land between its
// neighbours stands for a material point whose place along the curve the tolerances cannot
// compute, and its segment is marked unresolved (never split again, see resolvable()).
class MarkerPlacer {
 public:
  // t0: the initial curve's time; piece (s): the longest stretch advanced in one call, so that
  // options.max_steps bounds the steps per piece as in the run.
  MarkerPlacer(MaterialLine line, const KinematicField& field, std::string method,
               const IntegratorOptions& options, double t0, double piece);

  // Stores c (labelled, c.time > t0) as a state to start from; keeps at most max_checkpoints.
  void checkpoint(const InterfaceCurve& c);
  // Positions at current.time of the markers with labels `labels` (within current's label
  // range); X, Y, estimate get one value per label. Throws IntegrationError.
  void place(const InterfaceCurve& current, const std::vector<double>& labels, std::vector<double>* X,
             std::vector<double>* Y, std::vector<double>* estimate);

  // False when the label interval [a0, a1] lies in one given up by mark_unresolved, or when its
  // gap is at the labels' round-off (splitting it would repeat a label).
  bool resolvable(double a0, double a1) const;
  void mark_unresolved(double a0, double a1);
  void count_rejected(long n) { stats_.rejected += n; }

  const MaterialLine& line() const { return line_; }
  const PlacementStats& stats() const { return stats_; }
  double tolerance() const { return tol_; }
  static constexpr std::size_t max_checkpoints = 16;

 private:
  // Advances each group of markers (groups[j]: indices into X, Y starting at sx, sy) from its
  // stored state j (the initial curve for j = states) to time t.
  void advance_groups(const std::vector<std::vector<std::size_t>>& groups, const std::vector<double>& sx,
                      const std::vector<double>& sy, double t, std::vector<double>* X,
                      std::vector<double>* Y);

  MaterialLine line_;
  KinematicField field_;
  std::string method_;
  IntegratorOptions options_;
  double t0_, piece_, tol_;
  std::vector<InterfaceCurve> states_;                 // by time, oldest first
  std::vector<std::pair<double, double>> unresolved_;  // disjoint label intervals, sorted
  PlacementStats stats_;
};

}  // namespace granmix
