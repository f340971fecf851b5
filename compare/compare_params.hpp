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
  double fit_t1 = 0;  // s, end of the "early growth" window for the fit; 0 → t1 / 3
  int mode = 0;       // mode to compare; 0 → the DEM's dominant mode
};

}  // namespace granmix
