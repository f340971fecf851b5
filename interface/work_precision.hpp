// Work-precision of the marker integrators on one model case (paper Eq. 1 flow): each method and
// rtol is run without remeshing and timed; its error is the ψ drift for constant Δv (markers
// conserve ψ = Δv δ ln cosh(Y/δ) + (c/k) cos kX exactly) or else the distance to a BDF run at 1e-12.
#pragma once
#include <string>
#include <vector>

#include "interface/model_params.hpp"

namespace granmix {

struct WorkPrecisionRow {
  std::string method;
  double rtol = 0;
  long steps = 0;
  long rhs_evals = 0;
  double wall_s = 0;
  double error = 0;  // "psi": max_i |ψ_i(T) − ψ_i(0)| / (c/k) (dimensionless); "reference": cm
  std::string error_kind;  // "psi" | "reference"
  std::string stop_reason; // "" when the run completed
};

// atol follows rtol with the ratio params.atol/params.rtol. Runs that stop early keep their row
// with the stop reason and error = -1 (never NaN).
std::vector<WorkPrecisionRow> work_precision(const ModelParams& params,
                                             const std::vector<std::string>& methods,
                                             const std::vector<double>& rtols);
// Header: method,rtol,steps,rhs_evals,wall_s,error,error_kind
void write_work_precision_csv(const std::vector<WorkPrecisionRow>& rows, const std::string& path);

}  // namespace granmix
