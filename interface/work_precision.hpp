// Work-precision of the marker integrators on one model case (paper Eq. 1 flow): each method and
// rtol is run without remeshing and timed; its error is the ψ drift for constant Δv (markers
// conserve ψ = Δv δ ln cosh(Y/δ) + (c/k) cos kX exactly) or else the distance to a BDF run at 1e-12.
// Each is also run with the case's remeshing against a remeshed reference: the interface error
// (insertion included), which is what a run delivers.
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
  double error = 0;         // "psi": max_i |ψ_i(T) − ψ_i(0)| / (c/k) (dimensionless); "reference": cm
  std::string error_kind;   // "psi" | "reference"
  std::string stop_reason;  // "" when the run completed
  // The interface a user gets: the same run with the case's remeshing against a BDF run at
  // rtol 1e-12 with the same remeshing; −1 when either stopped or they share < 3 labels.
  double interface_error = -1;  // cm, max distance between markers of the same label
  double mode_error = -1;       // cm, |mode amplitude − the reference's| at the forcing mode
  double interface_wall_s = 0;
};

// atol follows rtol with the ratio params.atol/params.rtol. Runs that stop early keep their row
// with the stop reason and error = -1 (never NaN).
std::vector<WorkPrecisionRow> work_precision(const ModelParams& params,
                                             const std::vector<std::string>& methods,
                                             const std::vector<double>& rtols);
// Header: method,rtol,steps,rhs_evals,wall_s,error,error_kind,interface_error,mode_error,
// interface_wall_s
void write_work_precision_csv(const std::vector<WorkPrecisionRow>& rows, const std::string& path);

}  // namespace granmix
