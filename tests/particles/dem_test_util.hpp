// Helpers for the DEM tests: small trays, free grains placed by hand, relative/absolute checks.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "particles/configuration.hpp"
#include "particles/dem_params.hpp"

namespace granmix::test {

// The paper's two species (b: 1 g, μ 0.28; s: 0.03 g, μ 0.34; D = 1 cm) with no drive or noise.
inline DemParams paper_species_params(double Lx, double Ly) {
  DemParams p;
  p.tray.Lx = Lx;
  p.tray.Ly = Ly;
  p.species = {SpeciesParams{"b", 1.0, 1.0, 0.0, 0.28, 0.0, 0},
               SpeciesParams{"s", 0.03, 1.0, 0.0, 0.34, 0.0, 0}};
  p.contact.restitution = {0.8};
  p.noise_gamma = 0;
  p.threads = 1;
  return p;
}

struct Grain {
  int species;
  double x, y, vx, vy, radius;
};

// The paper's small grains (Fig. 3): D = 0.7 cm with 17 % polydispersity, as species 1.
inline void with_paper_small_grains(DemParams& p) {
  p.species[1].diameter = 0.7;
  p.species[1].polydispersity = 0.17;
}

inline Configuration make_config(const DemParams& p, const std::vector<Grain>& grains) {
  Configuration c;
  c.Lx = p.tray.Lx;
  c.Ly = p.tray.Ly;
  for (const auto& s : p.species) c.species_names.push_back(s.name);
  for (const auto& g : grains) {
    c.species.push_back(g.species);
    c.x.push_back(g.x);
    c.y.push_back(g.y);
    c.vx.push_back(g.vx);
    c.vy.push_back(g.vy);
    c.radius.push_back(g.radius);
  }
  return c;
}

inline double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

}  // namespace granmix::test
