// Work-precision ladder for the marker integrators (CVODE BDF/Adams, GSL rk8pd/msbdf) on the
// kinematic model of paper Eq. 1: cost (steps, RHS evaluations, wall time) against error.
#include "interface/work_precision.hpp"

#include <algorithm>
#include <cmath>

#include "common/atomic_file.hpp"
#include "continuum/kinematic_field.hpp"
#include "interface/model_run.hpp"

namespace granmix {

namespace {
ModelParams bare(const ModelParams& p, const std::string& method, double rtol) {
  ModelParams q = p;
  q.method = method;
  q.atol = rtol * (p.atol / p.rtol);
  q.rtol = rtol;
  q.remesh = false;  // markers keep their identity, so errors compare marker by marker
  q.snapshots = {q.t_end};
  q.output_every = q.t_end;
  return q;
}
ModelParams remeshed(const ModelParams& p, const std::string& method, double rtol) {
  ModelParams q = bare(p, method, rtol);
  q.remesh = p.remesh;
  q.output_every = p.output_every;  // the same remesh checks as the case
  return q;
}
// Largest distance between markers carrying the same label (labels are sorted along each chain).
double label_distance(const InterfaceCurve& a, const InterfaceCurve& b, std::size_t* common) {
  double d = 0;
  *common = 0;
  std::size_t i = 0, j = 0;
  while (i < a.label.size() && j < b.label.size()) {
    if (a.label[i] < b.label[j]) {
      ++i;
    } else if (b.label[j] < a.label[i]) {
      ++j;
    } else {
      d = std::max(d, std::hypot(a.X[i] - b.X[j], a.Y[i] - b.Y[j]));
      ++*common, ++i, ++j;
    }
  }
  return d;
}
}  // namespace

std::vector<WorkPrecisionRow> work_precision(const ModelParams& params,
                                             const std::vector<std::string>& methods,
                                             const std::vector<double>& rtols) {
  const InterfaceCurve start = initial_curve(params);
  const bool analytic = params.shear.is_constant();
  const double dv = params.shear(0.0);
  KinematicField field{params.shear, params.c, params.k, params.delta};

  InterfaceCurve reference;
  if (!analytic) {
    ModelResult ref = run_model_from_curve(bare(params, "bdf", 1e-12), start);
    if (!ref.completed)
      throw std::runtime_error("work-precision: the reference run (bdf, rtol 1e-12) stopped: " +
                               ref.stop_reason);
    reference = ref.snapshots.back();
  }

  const int mode = std::max(1, static_cast<int>(std::lround(params.k * start.L / 6.283185307179586)));
  ModelResult iref = run_model(remeshed(params, "bdf", 1e-12));
  const bool have_iref = iref.completed && !iref.snapshots.empty();

  std::vector<WorkPrecisionRow> rows;
  for (const std::string& m : methods) {
    for (double rtol : rtols) {
      const ModelResult r = run_model_from_curve(bare(params, m, rtol), start);
      WorkPrecisionRow row;
      row.method = m;
      row.rtol = rtol;
      row.wall_s = r.wall_s;
      row.error_kind = analytic ? "psi" : "reference";
      if (!r.rows.empty()) {
        row.steps = r.rows.back().steps;
        row.rhs_evals = r.rows.back().rhs_evals;
      }
      row.stop_reason = r.stop_reason;
      double err = -1;
      if (r.completed && !r.snapshots.empty()) {
        const InterfaceCurve& end = r.snapshots.back();
        err = 0;
        for (std::size_t i = 0; i < end.size(); ++i) {
          if (analytic) {
            const double d = field.psi(end.X[i], end.Y[i], dv) - field.psi(start.X[i], start.Y[i], dv);
            err = std::max(err, std::fabs(d) / (params.c / params.k));
          } else {
            err = std::max({err, std::fabs(end.X[i] - reference.X[i]), std::fabs(end.Y[i] - reference.Y[i])});
          }
        }
        if (!std::isfinite(err)) err = -1;
      }
      row.error = err;
      if (have_iref) {
        const ModelResult ri = run_model(remeshed(params, m, rtol));
        row.interface_wall_s = ri.wall_s;
        if (ri.completed && !ri.snapshots.empty()) {
          std::size_t common = 0;
          const InterfaceCurve &e = ri.snapshots.back(), &f = iref.snapshots.back();
          const double d = label_distance(e, f, &common);
          if (common >= 3 && std::isfinite(d)) {
            row.interface_error = d;
            row.mode_error = std::fabs(mode_amplitude(e, mode) - mode_amplitude(f, mode));
          }
        }
      }
      rows.push_back(row);
    }
  }
  return rows;
}

void write_work_precision_csv(const std::vector<WorkPrecisionRow>& rows, const std::string& path) {
  AtomicFile f(path);
  f << "method,rtol,steps,rhs_evals,wall_s,error,error_kind,interface_error,mode_error,"
       "interface_wall_s\n";
  for (const auto& r : rows)
    f << r.method << ',' << r.rtol << ',' << r.steps << ',' << r.rhs_evals << ',' << r.wall_s << ','
      << r.error << ',' << r.error_kind << ',' << r.interface_error << ',' << r.mode_error << ','
      << r.interface_wall_s << '\n';
  f.commit();
}

}  // namespace granmix
