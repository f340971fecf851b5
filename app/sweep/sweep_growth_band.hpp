// The growth of the compared interface mode over a seed ensemble, DEM against the model's
// prediction: each point's compare/amplitudes.csv holds |h_m|(t) in cm of the DEM and of the
// model predicted from that seed's measured parameters, for that seed's compared mode m. At
// every frame time the ensemble gives the DEM's mean with its seed band (± one standard
// deviation: where one realisation lies) and standard error (where the mean lies), and the mean
// of the predictions; the headline is the RMS difference of the two means in cm and relative to
// the DEM's mean amplitude.
#pragma once
#include <string>
#include <vector>

namespace granmix {

// One seed's curves (cm); a frame where the model has no value holds NaN in `model`.
struct SeedAmplitudes {
  std::vector<double> t, dem, model;
};

// Reads compare/amplitudes.csv (columns t, dem_mode_amplitude, model_predicted_mode_amplitude;
// the last may be empty, or absent when no prediction was made). Throws std::runtime_error when
// the file cannot be read or lacks t or dem_mode_amplitude.
SeedAmplitudes read_compare_amplitudes(const std::string& path);

struct GrowthBandRow {
  double t = 0;                       // s
  int n = 0;                          // seeds with a DEM amplitude at t
  double dem_mean = 0, dem_std = 0, dem_sem = 0;  // cm (std, sem 0 below two seeds)
  int n_model = 0;                    // seeds with a prediction at t
  double model_mean = 0, model_std = 0;           // cm (0 where n_model = 0)
  double dem_mean_predicted = 0;      // cm: the DEM's mean over those n_model seeds, the model's match
};

struct GrowthBand {
  std::vector<GrowthBandRow> rows;
  int seeds = 0;             // curves used (those on the common frame times)
  int skipped = 0;           // curves left out: other frame times than the first seed's
  bool compared = false;     // at least 3 frames with both means
  // dem_mean here is over the seeds that have a prediction at the frame (the CSV's is over all).
  double rms_cm = 0;         // RMS of model_mean - dem_mean over those frames
  double rms_rel = 0;        // rms_cm / the DEM's mean amplitude over them
  double within_2sem = 0;    // share of the frames with ≥ 2 such seeds where |model_mean - dem_mean| < 2 dem_sem; NaN if none
};

// Curves whose frame times differ from the first's (beyond 1e-6 s) are skipped, not interpolated.
GrowthBand growth_band(const std::vector<SeedAmplitudes>& seeds);

// ensemble_growth.csv: t,n_seeds,dem_mean_cm,dem_std_cm,dem_sem_cm,n_model,model_mean_cm,model_std_cm.
std::string growth_band_csv(const GrowthBand& band);

// The DEM's mean with its seed band (shaded, ± std) and the mean prediction, in cm against t.
// Throws PlotError or IoError (app/report/plot.hpp).
void write_growth_band_plot(const GrowthBand& band, const std::string& png_path);

}  // namespace granmix
