// The compared mode's growth over a seed ensemble (see sweep_growth_band.hpp).
#include "app/sweep/sweep_growth_band.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "app/report/plot.hpp"
#include "app/sweep/sweep_ensemble.hpp"
#include "common/csv_line.hpp"

namespace granmix {

namespace {

double cell_value(const std::vector<std::string>& c, std::size_t i) {
  if (i >= c.size() || c[i].empty()) return NAN;
  try {
    return std::stod(c[i]);
  } catch (const std::exception&) {
    return NAN;
  }
}

}  // namespace

SeedAmplitudes read_compare_amplitudes(const std::string& path) {
  std::ifstream in;
  auto col = open_csv(in, path, {"t", "dem_mode_amplitude"});
  std::string line;
  const bool has_model = col.count("model_predicted_mode_amplitude") > 0;
  SeedAmplitudes out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> c = split_csv_line(line);
    const double t = cell_value(c, col["t"]);
    if (!std::isfinite(t)) continue;
    out.t.push_back(t);
    out.dem.push_back(cell_value(c, col["dem_mode_amplitude"]));
    out.model.push_back(has_model ? cell_value(c, col["model_predicted_mode_amplitude"]) : NAN);
  }
  return out;
}

GrowthBand growth_band(const std::vector<SeedAmplitudes>& seeds) {
  GrowthBand band;
  if (seeds.empty()) return band;
  const std::vector<double>& t = seeds.front().t;
  std::vector<const SeedAmplitudes*> used;
  for (const auto& s : seeds) {
    bool same = s.t.size() == t.size();
    for (std::size_t i = 0; same && i < t.size(); ++i) same = std::fabs(s.t[i] - t[i]) <= 1e-6;
    if (same)
      used.push_back(&s);
    else
      ++band.skipped;
  }
  band.seeds = static_cast<int>(used.size());
  double s2 = 0, sdem = 0;
  int compared = 0, within = 0, within_of = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    std::vector<double> d, m, d_paired;
    for (const auto* s : used) {
      d.push_back(s->dem[i]);
      m.push_back(s->model[i]);
      if (std::isfinite(s->model[i])) d_paired.push_back(s->dem[i]);
    }
    const EnsembleNumber md = seed_statistics(d), mm = seed_statistics(m);
    // The model's mean is against the DEM's over the same seeds (a seed whose prediction
    // failed is left out of both), not over all of them.
    const EnsembleNumber mp = seed_statistics(d_paired);
    GrowthBandRow r;
    r.t = t[i];
    r.n = md.n;
    r.dem_mean = md.mean;
    r.dem_std = md.std;
    r.dem_sem = md.sem;
    r.n_model = mm.n;
    r.model_mean = mm.mean;
    r.model_std = mm.std;
    r.dem_mean_predicted = mp.mean;
    band.rows.push_back(r);
    if (mp.n > 0 && mm.n > 0) {
      ++compared;
      s2 += (r.model_mean - mp.mean) * (r.model_mean - mp.mean);
      sdem += mp.mean;
      if (mp.n > 1) {
        ++within_of;
        if (std::fabs(r.model_mean - mp.mean) < 2 * mp.sem) ++within;
      }
    }
  }
  if (compared >= 3 && sdem > 0) {
    band.compared = true;
    band.rms_cm = std::sqrt(s2 / compared);
    band.rms_rel = band.rms_cm / (sdem / compared);
    // Undefined (null) where no frame has two seeds to give a standard error.
    band.within_2sem = within_of > 0 ? static_cast<double>(within) / within_of : std::nan("");
  }
  return band;
}

std::string growth_band_csv(const GrowthBand& band) {
  std::ostringstream s;
  s.precision(6);
  s << "t,n_seeds,dem_mean_cm,dem_std_cm,dem_sem_cm,n_model,model_mean_cm,model_std_cm,dem_mean_predicted_cm\n";
  for (const auto& r : band.rows) {
    s << r.t << "," << r.n << ",";
    // Below two seeds a spread does not exist: empty, not 0.
    if (r.n > 1)
      s << r.dem_mean << "," << r.dem_std << "," << r.dem_sem;
    else if (r.n == 1)
      s << r.dem_mean << ",,";
    else
      s << ",,";
    s << "," << r.n_model << ",";
    if (r.n_model > 1)
      s << r.model_mean << "," << r.model_std;
    else if (r.n_model == 1)
      s << r.model_mean << ",";
    else
      s << ",";
    s << ",";
    if (r.n_model > 0) s << r.dem_mean_predicted;
    s << "\n";
  }
  return s.str();
}

void write_growth_band_plot(const GrowthBand& band, const std::string& png_path) {
  PlotSpec plot;
  plot.title = "compared mode over " + std::to_string(band.seeds) + " seeds: DEM and the model's prediction";
  plot.xlabel = "t (s)";
  plot.ylabel = "|h_m| (cm)";
  Series dem{"DEM, mean over seeds (band: \u00b1 1 sd of the seeds)", {}, {}, Series::Line, 0};
  dem.band = true;
  Series model{"model predicted from each seed's measured \u0394v, \u03b4, c: mean", {}, {}, Series::Line, 1};
  model.dashed = true;
  for (const auto& r : band.rows) {
    if (r.n > 0) {
      dem.x.push_back(r.t);
      dem.y.push_back(r.dem_mean);
      dem.y_err.push_back(r.dem_std);
    }
    if (r.n_model > 0) {
      model.x.push_back(r.t);
      model.y.push_back(r.model_mean);
    }
  }
  // Where a seed has no prediction the model's mean is over fewer seeds: the DEM's over those too.
  Series paired{"DEM, mean over the predicted seeds only", {}, {}, Series::Line, 2};
  bool fewer = false;
  for (const auto& r : band.rows)
    if (r.n_model > 0) {
      paired.x.push_back(r.t);
      paired.y.push_back(r.dem_mean_predicted);
      fewer = fewer || r.n_model < r.n;
    }
  plot.series.push_back(std::move(dem));
  if (fewer) plot.series.push_back(std::move(paired));
  if (!model.x.empty()) plot.series.push_back(std::move(model));
  plot.ymin = 0.0;
  write_line_plot(plot, png_path);
}

}  // namespace granmix
