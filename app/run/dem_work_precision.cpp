#include "app/run/dem_work_precision.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "continuum/coarse_grain.hpp"
#include "continuum/extract.hpp"
#include "particles/simulation.hpp"

namespace granmix {

double measured_restitution(const DemParams& base, std::size_t a, std::size_t b, double dt) {
  DemParams p = base;
  p.tray = TrayParams{};
  p.tray.Lx = 20.0;
  p.tray.Ly = 4.0 * std::max(p.species[a].diameter, p.species[b].diameter);
  for (auto& s : p.species) {
    s.mu = 0.0;
    s.polydispersity = 0.0;
  }
  p.noise_gamma = 0.0;
  p.dt = dt;
  p.dt_auto = false;
  const double ra = 0.5 * p.species[a].diameter, rb = 0.5 * p.species[b].diameter;
  Configuration c;
  c.Lx = p.tray.Lx;
  c.Ly = p.tray.Ly;
  for (const auto& s : p.species) c.species_names.push_back(s.name);
  auto add = [&](std::size_t s, double x, double vx, double r) {
    c.add_grain(static_cast<int>(s), x, 0.5 * c.Ly, r, p.species[s].mass, vx, 0.0);
  };
  const double gap = 0.1;  // cm between surfaces at t = 0
  add(a, 10.0 - ra - 0.5 * gap, 5.0, ra);
  add(b, 10.0 + rb + 0.5 * gap, -5.0, rb);
  Simulation sim(p, c);
  const double ma = p.species[a].mass, mb = p.species[b].mass, m_red = ma * mb / (ma + mb);
  const double tc = contact_time(p.contact.kn, m_red, gamma_n(p.contact.kn, m_red, restitution(p, a, b)));
  // Approach (gap / 10 cm/s), the contact, and a margin of one contact time.
  const auto steps = static_cast<std::int64_t>(std::ceil((gap / 10.0 + 3.0 * tc) / dt));
  sim.advance(steps);
  const Configuration end = sim.configuration();
  return -(end.vx[1] - end.vx[0]) / (-10.0);
}

namespace {

DemWorkPrecisionRow run_rung(const DemParams& dem, double dt, bool automatic, const std::string& label,
                             const AnalysisParams& analysis) {
  DemParams p = dem;
  p.dt_auto = automatic;
  if (!automatic) p.dt = dt;
  DemWorkPrecisionRow row;
  row.label = label;
  row.dt = resolved_dt(p);
  for (std::size_t a = 0; a < p.species.size(); ++a)
    for (std::size_t b = a; b < p.species.size(); ++b) row.restitution.push_back(measured_restitution(p, a, b, row.dt));

  Simulation sim(p);
  const auto total = static_cast<std::int64_t>(std::llround(p.t_end / row.dt));
  const std::int64_t samples = 200;  // Delta v and energies sampled 200 times over the run
  const std::int64_t chunk = std::max<std::int64_t>(1, total / samples);
  std::vector<double> dv;
  std::vector<double> ke(p.species.size(), 0.0);
  int ke_n = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t done = 0; done < total;) {
    const std::int64_t n = std::min(chunk, total - done);
    sim.advance(n);
    done += n;
    if (done * 2 >= total) {  // second half: the periodic steady state
      const auto st = sim.stats();
      dv.push_back(st.delta_v);
      for (std::size_t s = 0; s < ke.size(); ++s) ke[s] += st.kinetic_energy_per_grain[s];
      ++ke_n;
    }
  }
  row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  row.particle_steps_per_s = row.wall_s > 0 ? static_cast<double>(total) * static_cast<double>(sim.size()) / row.wall_s : 0;
  for (auto& k : ke) k /= std::max(1, ke_n);
  row.kinetic_energy = ke;
  double mean = 0;
  for (double v : dv) mean += v;
  mean /= std::max<std::size_t>(1, dv.size());
  double var = 0;
  for (double v : dv) var += (v - mean) * (v - mean);
  row.delta_v_amplitude = std::sqrt(2.0 * var / std::max<std::size_t>(1, dv.size()));
  const Configuration c = sim.configuration();
  const MeasuredInterface mi = extract_interface(coarse_grain(c, analysis.heavy_species, analysis.kernel_width, analysis.cell),
                                                 analysis.heavy_below);
  double lo = INFINITY, hi = -INFINITY;
  for (double h : mi.h)
    if (std::isfinite(h)) {
      lo = std::min(lo, h);
      hi = std::max(hi, h);
    }
  row.interface_amplitude = hi >= lo ? 0.5 * (hi - lo) : 0.0;
  return row;
}

double rel(double x, double ref) { return std::fabs(ref) > 0 ? std::fabs(x - ref) / std::fabs(ref) : std::fabs(x); }

}  // namespace

std::vector<DemWorkPrecisionRow> dem_work_precision(const DemParams& dem, const DemWorkPrecisionParams& wp,
                                                    const AnalysisParams& analysis) {
  DemParams base = dem;
  if (wp.t_end > 0) base.t_end = wp.t_end;
  double smallest = INFINITY;
  for (double dt : wp.dts) smallest = std::min(smallest, dt > 0 ? dt : auto_dt(base));
  const double ref_dt = wp.reference_dt > 0 ? wp.reference_dt : smallest / 4.0;
  std::vector<DemWorkPrecisionRow> rows;
  rows.push_back(run_rung(base, ref_dt, false, "reference", analysis));
  for (double dt : wp.dts) {
    std::ostringstream label;
    if (dt > 0) label << dt;
    else label << "auto";
    rows.push_back(run_rung(base, dt, dt <= 0, label.str(), analysis));
  }
  const DemWorkPrecisionRow& ref = rows.front();
  for (auto& r : rows) {
    r.restitution_error = r.kinetic_energy_error = 0;
    for (std::size_t i = 0; i < r.restitution.size(); ++i)
      r.restitution_error = std::max(r.restitution_error, rel(r.restitution[i], ref.restitution[i]));
    for (std::size_t s = 0; s < r.kinetic_energy.size(); ++s)
      r.kinetic_energy_error = std::max(r.kinetic_energy_error, rel(r.kinetic_energy[s], ref.kinetic_energy[s]));
    r.delta_v_error = rel(r.delta_v_amplitude, ref.delta_v_amplitude);
    r.interface_error = rel(r.interface_amplitude, ref.interface_amplitude);
    r.max_error = std::max({r.restitution_error, r.kinetic_energy_error, r.delta_v_error, r.interface_error});
  }
  return rows;
}

std::string dem_work_precision_csv(const std::vector<DemWorkPrecisionRow>& rows, const DemParams& dem) {
  std::ostringstream s;
  s.precision(10);
  s << "label,dt,wall_s,particle_steps_per_s,restitution_error,kinetic_energy_error,delta_v_error,interface_error,"
       "max_error";
  for (std::size_t a = 0; a < dem.species.size(); ++a)
    for (std::size_t b = a; b < dem.species.size(); ++b)
      s << ",restitution_" << dem.species[a].name << "_" << dem.species[b].name;
  for (const auto& sp : dem.species) s << ",ke_" << sp.name;
  s << ",delta_v_amplitude,interface_amplitude\n";
  for (const auto& r : rows) {
    s << r.label << "," << r.dt << "," << r.wall_s << "," << r.particle_steps_per_s << "," << r.restitution_error << ","
      << r.kinetic_energy_error << "," << r.delta_v_error << "," << r.interface_error << "," << r.max_error;
    for (double e : r.restitution) s << "," << e;
    for (double k : r.kinetic_energy) s << "," << k;
    s << "," << r.delta_v_amplitude << "," << r.interface_amplitude << "\n";
  }
  return s.str();
}

}  // namespace granmix
