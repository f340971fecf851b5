// With e = 1, no drag, no noise and no drive the dynamics is Hamiltonian: a dense gas keeps its
// total energy (kinetic + ½ kn δ²) to < 1e-4 over 1e5 steps, and x-momentum (periodic x, walls
// reflect only v_y) to rounding.
#include <catch2/catch.hpp>
#include <random>

#include "dem_test_util.hpp"
#include "particles/initial_state.hpp"
#include "particles/simulation.hpp"

using namespace granmix;
using namespace granmix::test;

TEST_CASE("elastic dense gas conserves energy and x-momentum", "[conservation]") {
  DemParams p = paper_species_params(16, 8);
  p.species[0].mu = p.species[1].mu = 0;
  p.species[0].area_fraction = 0.3;
  p.species[1].area_fraction = 0.3;
  p.contact.restitution = {1.0};
  p.init = InitialState::mixed;
  Configuration c = make_initial_configuration(p);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double v = c.species[i] == 0 ? 5.0 : 20.0;  // cm/s, roughly equal energies
    c.vx[i] = v * g(rng);
    c.vy[i] = v * g(rng);
  }
  Simulation sim(p, c);
  const double E0 = sim.kinetic_energy() + sim.elastic_energy();
  const double P0 = sim.momentum_x();
  double p_scale = 0;
  for (std::size_t i = 0; i < c.size(); ++i) p_scale += c.mass[i] * std::abs(c.vx[i]);
  double worst = 0;
  for (int k = 0; k < 100; ++k) {
    sim.advance(1000);
    const double E = sim.kinetic_energy() + sim.elastic_energy();
    worst = std::max(worst, std::abs(E - E0) / E0);
  }
  INFO("grains " << c.size() << ", rebuilds " << sim.timings().rebuilds);
  CHECK(sim.step() == 100000);
  CHECK(sim.timings().rebuilds > 10);  // the gas really moves through the lists
  // Velocity Verlet: bounded energy error O((ω0 dt)²) ≈ 1e-5 per contact, no drift.
  CHECK(worst < 1e-4);
  // Pair forces are antisymmetric: only rounding (1e-16 per kick over 1e5 steps) changes P_x.
  CHECK(std::abs(sim.momentum_x() - P0) < 1e-10 * p_scale);
}
