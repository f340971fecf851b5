// The parameters of a DEM-against-model comparison, read from a case's [compare] section
// (app/schema/case_spec.cpp).
#pragma once
#include <string>

namespace granmix {

// [compare]: DEM interface growth against the model's.
struct CompareParams {
  std::string dem_run;         // a stored run folder to compare against; "" = this case's DEM
  std::string shear = "both";  // measured | prescribed | both
  double t0 = 0, t1 = 0;       // s, comparison window; t1 = 0 → to the end of the DEM run
  bool fit_c = true, fit_k = false, fit_delta = false;
  double fit_t1 = 0;  // s, end of the fit window (which starts one drive period in); 0 → t1
  int mode = 0;       // mode to compare; 0 → the largest mean |h_m| over the window
};

}  // namespace granmix
