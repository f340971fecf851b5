// Helpers for the DEM tests: small trays, free grains placed by hand, relative/absolute checks.
#pragma once
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "particles/configuration.hpp"
#include "particles/dem_params.hpp"
#include "particles/simulation.hpp"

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

// The paper's dense driven mixture on an Lx × 16 cm strip: φ_b = 0.37, φ_s = 0.41, oscillating
// tray (A = 1.2 cm, ν = 12 Hz), noise Γ = 0.2, one thread.
inline DemParams paper_driven_strip(double Lx) {
  DemParams p = paper_species_params(Lx, 16);
  p.species[0].area_fraction = 0.37;
  p.species[1].area_fraction = 0.41;
  p.tray.A = 1.2;
  p.tray.nu = 12;
  p.noise_gamma = 0.2;
  return p;
}

// Bit-identical states (positions, velocities, time).
inline bool same_state(const Configuration& a, const Configuration& b) {
  return a.x == b.x && a.y == b.y && a.vx == b.vx && a.vy == b.vy && a.time == b.time;
}

// Saves a checkpoint of sim, advances sim `steps` further, and a fresh Simulation of p as far from
// the checkpoint: whether both end in the same state bit for bit.
inline bool resumes_alike(Simulation& sim, const DemParams& p, std::int64_t steps) {
  std::stringstream ck;
  sim.save_checkpoint(ck, 77);
  sim.advance(steps);
  Simulation resumed(p);
  resumed.load_checkpoint(ck, 77);
  resumed.advance(steps);
  return same_state(sim.configuration(), resumed.configuration());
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
