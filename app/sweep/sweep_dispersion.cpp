// The dispersion relation over seeds (see sweep_dispersion.hpp).
#include "app/sweep/sweep_dispersion.hpp"

#include <gsl/gsl_cdf.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "app/report/plot.hpp"
#include "app/sweep/sweep_ensemble.hpp"
#include "common/csv_line.hpp"

namespace granmix {

std::vector<SeedGrowth> read_growth_csv(const std::string& path) {
  std::ifstream in;
  auto col = open_csv(in, path, {"mode", "k", "sigma", "ok"});
  std::string line;
  std::vector<SeedGrowth> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> c = split_csv_line(line);
    if (c.size() < col.size()) continue;
    SeedGrowth g;
    g.mode = std::stoi(c[col["mode"]]);
    g.k = std::stod(c[col["k"]]);
    g.ok = c[col["ok"]] == "1" && !c[col["sigma"]].empty();
    if (g.ok) g.sigma = std::stod(c[col["sigma"]]);
    g.ok = g.ok && std::isfinite(g.sigma);
    out.push_back(g);
  }
  return out;
}

std::vector<DispersionRow> seed_dispersion(const std::vector<std::vector<SeedGrowth>>& seeds) {
  std::map<int, DispersionRow> rows;
  std::map<int, std::vector<double>> values;
  for (const auto& seed : seeds)
    for (const auto& g : seed) {
      DispersionRow& r = rows[g.mode];
      r.mode = g.mode;
      r.k = g.k;
      if (g.ok) values[g.mode].push_back(g.sigma);
    }
  std::vector<DispersionRow> out;
  for (auto& [m, r] : rows) {
    const EnsembleNumber st = seed_statistics(values[m]);
    r.n = st.n;
    r.mean = st.mean;
    r.ci_low = r.ci_high = r.mean;
    if (st.has_spread) {
      r.sem = st.sem;
      // The seeds are independent realisations: Student's t with n − 1 degrees of freedom.
      const double t = gsl_cdf_tdist_Pinv(0.975, r.n - 1);
      r.ci_low = r.mean - t * r.sem;
      r.ci_high = r.mean + t * r.sem;
    }
    out.push_back(r);
  }
  return out;
}

std::string dispersion_csv(const std::vector<DispersionRow>& rows) {
  std::ostringstream s;
  s.precision(6);
  s << "mode,k,n_seeds,sigma_mean,sigma_sem,ci_low,ci_high\n";
  for (const auto& r : rows) {
    s << r.mode << "," << r.k << "," << r.n << ",";
    if (r.n > 1)
      s << r.mean << "," << r.sem << "," << r.ci_low << "," << r.ci_high;
    else if (r.n == 1)  // one seed: no spread, so no error and no interval (not a zero one)
      s << r.mean << ",,,";
    else
      s << ",,,";
    s << "\n";
  }
  return s.str();
}

void write_dispersion_plot(const std::vector<DispersionRow>& rows, const std::string& png_path) {
  PlotSpec plot;
  plot.title = "growth rate of the interface modes over seeds";
  plot.xlabel = "k (cm^{-1})";
  plot.ylabel = "\u03c3 (s^{-1})";
  Series s{"mean over seeds, 95 % interval", {}, {}, Series::Points, 0};
  Series single{"one seed only (no interval)", {}, {}, Series::Points, 3};
  for (const auto& r : rows) {
    if (r.n == 0) continue;
    if (r.n == 1) {  // no zero-width interval: marked as one seed's rate
      single.x.push_back(r.k);
      single.y.push_back(r.mean);
      continue;
    }
    s.x.push_back(r.k);
    s.y.push_back(r.mean);
    s.y_err.push_back(0.5 * (r.ci_high - r.ci_low));
  }
  if (!s.x.empty() || single.x.empty()) plot.series.push_back(std::move(s));
  if (!single.x.empty()) plot.series.push_back(std::move(single));
  write_line_plot(plot, png_path);
}

}  // namespace granmix
