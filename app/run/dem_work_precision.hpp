// DEM error against run time: the same short DEM case at a ladder of time steps (the paper's
// 6 us, larger ones, "auto" = t_c,min/dem.steps_per_collision), each timed and compared with a
// small-dt reference on observables the paper's results rest on: the restitution of each species
// pair (a binary collision), the kinetic energy per grain of each species and the amplitude of
// Delta v(t) over the second half of the run, and the interface amplitude at the end.
#pragma once
#include <string>
#include <vector>

#include "analysis/analyze_run.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

struct DemWorkPrecisionParams {
  std::vector<double> dts;       // s; 0 stands for "auto"
  double reference_dt = 0;       // s; 0 → the smallest rung / 4
  double t_end = 0;              // s; 0 → dem.t_end
};

struct DemWorkPrecisionRow {
  std::string label;             // "6e-06", "auto", "reference"
  double dt = 0;                 // s
  double wall_s = 0;
  double particle_steps_per_s = 0;
  std::vector<double> restitution;       // per species pair (a <= b), row order
  std::vector<double> kinetic_energy;    // erg per grain, per species, second half mean
  double delta_v_amplitude = 0;          // cm/s, sqrt(2) x RMS of Delta v over the second half
  double interface_amplitude = 0;        // cm, (max h - min h)/2 at t_end
  // Relative errors against the reference row (0 for the reference itself).
  double restitution_error = 0, kinetic_energy_error = 0, delta_v_error = 0, interface_error = 0;
  double max_error = 0;
};

// Measured restitution of a head-on collision of species a and b at time step dt (no drag,
// noise or drive), at an approach speed of 10 cm/s.
double measured_restitution(const DemParams& p, std::size_t a, std::size_t b, double dt);

std::vector<DemWorkPrecisionRow> dem_work_precision(const DemParams& dem, const DemWorkPrecisionParams& wp,
                                                    const AnalysisParams& analysis);

// Header: label,dt,wall_s,particle_steps_per_s,restitution_error,kinetic_energy_error,
// delta_v_error,interface_error,max_error, then the raw observables.
std::string dem_work_precision_csv(const std::vector<DemWorkPrecisionRow>& rows, const DemParams& dem);

}  // namespace granmix
