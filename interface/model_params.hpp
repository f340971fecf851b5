// Parameters of one run of the kinematic interface model (paper Eq. 1):
// v_X = Δv(t) tanh(Y/δ), v_Y = c sin(kX), markers on X ∈ [0, L), L = 2π·periods/k by default.
// cgs units; validated in app/schema/section_model.cpp, trusted here.
#pragma once
#include <string>
#include <vector>

#include "continuum/shear_protocol.hpp"

namespace granmix {

struct ModelParams {
  ShearProtocol shear;          // Δv(t), cm/s
  bool shear_from_dem = false;  // Δv(t) is to be measured from this case's DEM run (runner fills it)
  std::string shear_column = "delta_v";  // column of the DEM series for shear_from_dem
  double c = 0.1;                        // cm/s
  double k = 5;                          // 1/cm
  double delta = 1;                      // cm
  double L = 0;                          // cm; 0 → 2π·periods/k
  int periods = 1;                       // wavelengths 2π/k in the box when L = 0
  int markers = 256;                     // initial markers
  std::string init = "flat";             // "flat" | "sine" | "file"
  double init_amplitude = 0;             // cm (sine)
  double init_wavenumber = 0;            // 1/cm (sine); 0 → k
  std::string init_file;                 // CSV X,Y (file)
  double t_end = 10;                     // s, duration of the run (from the initial curve's time)
  double output_every = 0.1;             // s, rows of amplitude.csv
  std::vector<double> snapshots;         // s (from the start); empty → 0, t_end/4, t_end/2, 3t_end/4, t_end
  double rtol = 1e-8;
  double atol = 1e-10;         // cm
  std::string method = "bdf";  // "bdf" | "adams" (CVODE) | "rk8pd" | "msbdf" (GSL)
  double h_max = 0;            // cm; 0 → 2 L/markers
  double h_min = 0;            // cm; 0 → h_max/8
  int max_markers = 200000;
  bool remesh = true;             // false: markers are only advected
  std::string insert = "spline";  // new markers: "spline" | "label" (on the material curve)
  double remesh_every = 0;        // s between remesh checks; 0 → min(output_every, 0.5/rate)
  long max_steps = 1000000;       // integrator steps allowed per remesh/output interval
  // [model.work_precision]: when wp_methods is non-empty the runner also runs work_precision().
  std::vector<std::string> wp_methods;
  std::vector<double> wp_rtols;

  double box_length() const;  // L or 2π·periods/k
  double resolved_h_max() const;
  double resolved_h_min() const;
};

}  // namespace granmix
