// The dispersion relation of a seed ensemble: the growth rate σ_m of every interface mode over
// the ensemble's seeds (each point's analysis/growth.csv), with a seed-based confidence interval,
// mean ± t_0.975(n − 1) × standard error over the seeds that measured a rate for the mode.
#pragma once
#include <string>
#include <vector>

namespace granmix {

// One mode of one seed's analysis/growth.csv: its k and its fitted σ when the fit is ok.
struct SeedGrowth {
  int mode = 0;
  double k = 0;      // 1/cm
  bool ok = false;   // a rate was measured (the mode left the noise floor)
  double sigma = 0;  // 1/s
};

struct DispersionRow {
  int mode = 0;
  double k = 0;                    // 1/cm
  int n = 0;                       // seeds that measured a rate for the mode
  double mean = 0, sem = 0;        // 1/s; sem = std / sqrt(n), 0 below two seeds
  double ci_low = 0, ci_high = 0;  // 1/s, the 95 % interval (equal to the mean below two seeds)
};

// Reads analysis/growth.csv (mode, k, sigma, sigma_err, r2, ..., ok); throws std::runtime_error
// when the file cannot be read or lacks those columns.
std::vector<SeedGrowth> read_growth_csv(const std::string& path);

// One row per mode that any seed lists, in mode order; a mode no seed measured has n = 0.
std::vector<DispersionRow> seed_dispersion(const std::vector<std::vector<SeedGrowth>>& seeds);

// dispersion.csv: mode,k,n_seeds,sigma_mean,sigma_sem,ci_low,ci_high (empty cells where n = 0;
// with one seed its rate alone: no error, no interval).
std::string dispersion_csv(const std::vector<DispersionRow>& rows);

// σ(k) with the 95 % interval as error bars; a mode no seed measured is left out. Throws PlotError
// or IoError (app/report/plot.hpp).
void write_dispersion_plot(const std::vector<DispersionRow>& rows, const std::string& png_path);

}  // namespace granmix
