// Simulation's construction: the parameters checked and resolved, the grains loaded, the
// per-grain integration coefficients and per-species-pair contact tables, the first list build
// and the initial forces.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "particles/initial_state.hpp"
#include "particles/simulation_state.hpp"

namespace granmix {

Simulation::Simulation(const DemParams& p) : impl_(std::make_unique<Impl>()) {
  impl_->init(p, make_initial_configuration(p));
}

Simulation::Simulation(const DemParams& p, const Configuration& initial) : impl_(std::make_unique<Impl>()) {
  impl_->init(p, initial);
}

Simulation::~Simulation() = default;

std::string Simulation::Impl::describe(std::int32_t k, const std::string& what) const {
  std::ostringstream os;
  os.precision(6);
  os << "step " << step << " (t = " << time_at(step) << " s): particle " << (k >= 0 ? id[k] : -1)
     << " (species " << (k >= 0 ? names[sp[k]] : "?") << "): " << what << "; likely cause: dt = " << dt
     << " s too large for the contact time t_c,min = " << min_contact_time(p) << " s, or kn = " << kn
     << " g/s² too stiff for the impact speeds";
  return os.str();
}

void Simulation::Impl::init(const DemParams& params, const Configuration& cfg) {
  p = params;
  for (const auto& s0 : p.species) names.push_back(s0.name);
  ns = static_cast<int>(names.size());
  if (ns == 0) throw std::invalid_argument("DEM: at least one species is needed");
  n = cfg.size();
  if (n == 0) throw std::invalid_argument("DEM: the initial state has no grains");
  dt = resolved_dt(p);
  const double tc = min_contact_time(p);
  if (!(dt > 0) || dt > tc / 10)
    throw std::invalid_argument("DEM: dt = " + std::to_string(dt) +
                                " s is above t_c,min/10 = " + std::to_string(tc / 10) +
                                " s (stiffest pair); use a smaller dt or dt = \"auto\"");
  half_dt = 0.5 * dt;
  Lx = p.tray.Lx;
  Ly = p.tray.Ly;
  kn = p.contact.kn;
  t0 = cfg.time;
  tray_speed = p.tray.peak_speed();
  omega = p.tray.omega();
  tilt_accel = p.tray.g * std::sin(p.tray.theta_deg * M_PI / 180.0);
  noise = p.noise_gamma <= 0 ? kNoNoise : (p.noise == NoiseDistribution::gaussian ? kGaussian : kUniform);
  verlet = p.integrator == Integrator::verlet;
  nthreads = resolved_threads(p);
  active_threads = nthreads;
  validate(p.execution);
  pair_kernel = resolve_pair_kernel(p.execution.pair_kernel);
  extra_refilters = p.execution.extra_refilters;
  skew.mode = p.execution.skew;
  skew.columns = p.execution.skew_shape.columns;
  skew.width = p.execution.skew_shape.width;
  skew.steps = p.execution.skew_shape.steps;

  beta.assign(ns * ns, 0.0);
  for (int a = 0; a < ns; ++a)
    for (int c2 = 0; c2 < ns; ++c2) {
      beta[a * ns + c2] = dashpot_rate(std::sqrt(kn), restitution(p, a, c2));
    }

  const double dmax = load_grains(cfg);
  configure_list(dmax);
  setup_coefficients();
  kick.assign(2 * n, 0.0);
  drift.assign(static_cast<std::size_t>(nthreads), Drift{});
  touch.resize(nthreads);
  not_finite.assign(static_cast<std::size_t>(nthreads), -1);
  busy.assign(static_cast<std::size_t>(nthreads), Busy{});
  nl.pairs.reserve(4 * n);
  rebuild();
  if (!error.empty()) throw NumericalError(error);
  initial_forces();
}

void Simulation::Impl::setup_coefficients() {
  inv_m.resize(n);
  decay.resize(n);
  tilt_kick.resize(n);
  noise_kick.resize(n);
  std::vector<double> species_mass(ns, -1.0);
  species_masses = true;
  for (std::size_t i = 0; i < n; ++i) {
    double& ms = species_mass[sp[i]];
    if (ms < 0) ms = m[i];
    if (m[i] != ms) species_masses = false;
  }
  // Padded to 16 entries: contact_forces_avx512 loads each table as two registers.
  const std::size_t tables = std::max<std::size_t>(16, static_cast<std::size_t>(ns) * ns);
  damping.assign(tables, 0.0);
  for (int a = 0; a < ns; ++a)
    for (int q = 0; q < ns; ++q) {  // the contact loop's own expression, so results are bit-identical
      const double ma = species_mass[a], mq = species_mass[q];
      damping[a * ns + q] = ma > 0 && mq > 0 ? beta[a * ns + q] * std::sqrt(ma * mq / (ma + mq)) : 0.0;
    }
  const double G = p.noise_gamma;
  // Uniform kicks come every fourth step (see integrate) and carry the variance of four steps:
  // Σ_{k<4} c^{2k} var, exact for the OU sub-step (= G/(μm)(1 − c⁸)) and for 4 explicit steps.
  const int kick_every = noise == kUniform ? 4 : 1;
  const double kick = noise == kUniform ? std::sqrt(12.0) : 1.0;  // centred uniform: variance 1/12
  for (std::size_t i = 0; i < n; ++i) {
    const double mu = p.species[sp[i]].mu, mi = m[i];
    inv_m[i] = 1.0 / mi;
    double var;
    if (verlet) {  // explicit: v += dt(−(v − v_tray) μ/m + g sinθ) + √(2Γdt)/m ξ
      decay[i] = 1.0 - dt * mu / mi;
      tilt_kick[i] = tilt_accel * dt;
      var = 2 * G * dt / (mi * mi);
    } else if (mu > 0) {  // exact OU over dt with τ = m/μ
      const double tau = mi / mu;
      decay[i] = std::exp(-dt / tau);
      tilt_kick[i] = tilt_accel * tau * (1.0 - decay[i]);
      var = G / (mu * mi) * (1.0 - decay[i] * decay[i]);
    } else {  // no drag: free acceleration and velocity diffusion D_v = Γ/m²
      decay[i] = 1.0;
      tilt_kick[i] = tilt_accel * dt;
      var = 2 * G * dt / (mi * mi);
    }
    double sum = 0, ck = 1;
    for (int k = 0; k < kick_every; ++k, ck *= decay[i] * decay[i]) sum += ck;
    noise_kick[i] = std::sqrt(var * sum) * kick;
  }
  per_species.assign(static_cast<std::size_t>(ns), SpeciesConstants{});
  std::vector<bool> seen(static_cast<std::size_t>(ns), false);
  species_radii = true;
  for (std::size_t i = 0; i < n; ++i) {
    SpeciesConstants& k = per_species[static_cast<std::size_t>(sp[i])];
    if (!seen[static_cast<std::size_t>(sp[i])]) {
      seen[static_cast<std::size_t>(sp[i])] = true;
      k = SpeciesConstants{m[i], inv_m[i], decay[i], tilt_kick[i], noise_kick[i], r[i]};
    }
    species_radii = species_radii && r[i] == k.radius;
  }
  pair_rsum.assign(tables, 0.0);
  pair_rmin.assign(tables, 0.0);
  for (int a = 0; a < ns; ++a)
    for (int q = 0; q < ns; ++q) {  // R[i] + R[j] and std::min(R[i], R[j]) of the contact loop
      const double ra = per_species[static_cast<std::size_t>(a)].radius,
                   rq = per_species[static_cast<std::size_t>(q)].radius;
      pair_rsum[a * ns + q] = ra + rq;
      pair_rmin[a * ns + q] = std::min(ra, rq);
    }
}

double Simulation::Impl::load_grains(const Configuration& cfg) {
  x.resize(n);
  y.resize(n);
  vx.resize(n);
  vy.resize(n);
  r.resize(n);
  m.resize(n);
  id.resize(n);
  sp.resize(n);
  double dmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& nm = cfg.species_names.at(cfg.species[i]);
    int s0 = -1;
    for (int q = 0; q < ns; ++q)
      if (names[q] == nm) s0 = q;
    if (s0 < 0) throw std::invalid_argument("DEM: initial state has unknown species '" + nm + "'");
    sp[i] = s0;
    id[i] = static_cast<std::int32_t>(i);
    x[i] = cfg.x[i];
    y[i] = cfg.y[i];
    vx[i] = cfg.vx[i];
    vy[i] = cfg.vy[i];
    r[i] = cfg.radius[i];
    const auto& spp = p.species[s0];
    const double rel = 2 * r[i] / spp.diameter;
    m[i] = !cfg.mass.empty() && cfg.mass[i] > 0 ? cfg.mass[i]
                                                : (p.mass_scales_with_area ? spp.mass * rel * rel : spp.mass);
    if (!(r[i] > 0) || 2 * r[i] > Ly) throw std::invalid_argument("DEM: grain radius out of range");
    if (!within_walls(y[i], r[i], Ly))
      throw std::invalid_argument("DEM: grain " + std::to_string(i) + " lies outside the walls");
    y[i] = std::min(std::max(y[i], r[i]), Ly - r[i]);
    dmax = std::max(dmax, 2 * r[i]);
  }
  return dmax;
}

void Simulation::Impl::initial_forces() {
  for (int t = 0; t < nthreads; ++t) forces(t, nthreads);
  scatter(0, n, -half_dt, nthreads, false);
}

}  // namespace granmix
