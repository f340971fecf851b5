// Contact-law helpers: the linear spring-dashpot m_red δ'' = −kn δ − γ_n m_red δ' has restitution
// e = exp(−γ_n t_c / 2) and contact time t_c = π/√(ω0² − γ_n²/4); inverted for γ_n below.
#include "particles/dem_params.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace granmix {

double dashpot_rate(double omega0, double e) {
  const double le = std::log(e);
  return 2.0 * omega0 * std::abs(le) / std::sqrt(M_PI * M_PI + le * le);
}

double gamma_n(double kn, double m_red, double e) { return dashpot_rate(std::sqrt(kn / m_red), e); }

double contact_time(double kn, double m_red, double gamma) {
  const double wd2 = kn / m_red - 0.25 * gamma * gamma;
  if (!(wd2 > 0)) throw std::invalid_argument("contact_time: overdamped contact (no rebound)");
  return M_PI / std::sqrt(wd2);
}

double restitution(const DemParams& p, std::size_t a, std::size_t b) {
  const std::size_t n = p.species.size();
  if (p.contact.restitution.empty()) return ContactParams::kDefaultRestitution;
  if (p.contact.restitution.size() == 1) return p.contact.restitution[0];
  if (p.contact.restitution.size() != n * n)
    throw std::invalid_argument("restitution table must have n_species² entries");
  return p.contact.restitution[a * n + b];
}

double mean_grain_area(const SpeciesParams& s) {
  return M_PI / 4 * s.diameter * s.diameter * (1 + s.polydispersity * s.polydispersity);
}

double min_relative_diameter(double poly) { return std::max(0.1, 1.0 - 3.0 * poly); }
double max_relative_diameter(double poly) { return 1.0 + 3.0 * poly; }

double min_grain_mass(const DemParams& p, std::size_t s) {
  const auto& sp = p.species.at(s);
  if (!p.mass_scales_with_area || sp.polydispersity <= 0) return sp.mass;
  const double d = min_relative_diameter(sp.polydispersity);
  return sp.mass * d * d;
}

double min_contact_time(const DemParams& p) {
  double tc = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < p.species.size(); ++a)
    for (std::size_t b = a; b < p.species.size(); ++b) {
      const double ma = min_grain_mass(p, a), mb = min_grain_mass(p, b);
      const double m_red = ma * mb / (ma + mb);
      const double e = restitution(p, a, b);
      try {
        tc = std::min(tc, contact_time(p.contact.kn, m_red, gamma_n(p.contact.kn, m_red, e)));
      } catch (const std::invalid_argument& err) {
        throw NoReboundError(err.what(), a, b, m_red);
      }
    }
  return tc;
}

double auto_dt(const DemParams& p) { return min_contact_time(p) / p.steps_per_collision; }

double resolved_dt(const DemParams& p) { return p.dt_auto ? auto_dt(p) : p.dt; }

int resolved_threads(int requested) { return requested > 0 ? requested : omp_get_max_threads(); }
int resolved_threads(const DemParams& p) { return resolved_threads(p.threads); }

// Measured on the sheared Fig. 1a state (2.1 listed pairs and 0.5 contacts per grain at 0.02):
// at dt = 6 μs skins 0.02–0.16 ran within the VM's noise (the caged bench state prefers 0.02);
// at dt = "auto" (17 μs) 0.02 rebuilt every 9 steps and 0.05–0.1 ran 1.15–1.2× faster, 0.2 slower.

double resolved_skin(const DemParams& p) {
  if (p.skin > 0) return p.skin;
  return std::min(0.1, 0.02 * std::max(1.0, resolved_dt(p) / 6e-6));
}

double resolved_outer_skin(const DemParams& p) {
  const double skin = resolved_skin(p);
  return p.outer_skin > 0 ? std::max(skin, p.outer_skin) : skin + 0.25;
}

}  // namespace granmix
