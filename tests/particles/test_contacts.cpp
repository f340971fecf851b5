// Binary head-on collisions with the linear spring-dashpot at the paper's dt = 6 μs: the measured
// restitution is the e the damping was built from, and the contact lasts t_c = π/√(ω0² − γ_n²/4).
#include <catch2/catch.hpp>

#include "dem_test_util.hpp"
#include "particles/simulation.hpp"

using namespace granmix;
using namespace granmix::test;

namespace {

struct Collision {
  double restitution, contact_time;
};

// Grains i (left) and j (right) approach at relative speed 10 cm/s along x.
Collision collide(int si, int sj, double e) {
  DemParams p = paper_species_params(20, 4);
  p.species[0].mu = p.species[1].mu = 0;  // no drag
  p.contact.restitution = {e};
  Simulation sim(p, make_config(p, {{si, 9.4, 2, 5, 0, 0.5}, {sj, 10.6, 2, -5, 0, 0.5}}));
  auto gap = [&](const Configuration& c) { return c.x[1] - c.x[0] - 1.0; };  // −δ
  Configuration c = sim.configuration();
  const double v_in = c.vx[0] - c.vx[1];
  double t_start = -1, t_end = -1, prev_gap = gap(c), prev_t = c.time;
  for (int k = 0; k < 200000 && t_end < 0; ++k) {
    sim.advance(1);
    c = sim.configuration();
    const double g = gap(c);
    // Linear interpolation of the gap between steps gives the crossing times to O(dt²).
    if (prev_gap > 0 && g <= 0) t_start = prev_t + (c.time - prev_t) * prev_gap / (prev_gap - g);
    if (prev_gap < 0 && g >= 0 && t_start > 0)
      t_end = prev_t + (c.time - prev_t) * (-prev_gap) / (g - prev_gap);
    prev_gap = g;
    prev_t = c.time;
  }
  REQUIRE(t_end > 0);
  sim.advance(100);  // well separated, no force acting
  c = sim.configuration();
  const double v_out = c.vx[0] - c.vx[1];
  return {-v_out / v_in, t_end - t_start};
}

double expected_tc(const DemParams& p, int si, int sj, double e) {
  const double mi = p.species[si].mass, mj = p.species[sj].mass;
  const double m_red = mi * mj / (mi + mj);
  return contact_time(p.contact.kn, m_red, gamma_n(p.contact.kn, m_red, e));
}

}  // namespace

TEST_CASE("gamma_n reproduces e through the damped-oscillator solution", "[contacts]") {
  const double kn = 2e5, m_red = 0.5;
  for (double e : {0.3, 0.8, 0.99}) {
    const double g = gamma_n(kn, m_red, e);
    const double tc = contact_time(kn, m_red, g);
    // e = exp(−γ t_c / 2) exactly for the linear dashpot; 1e-12 is rounding.
    CHECK(std::exp(-0.5 * g * tc) == Approx(e).epsilon(1e-12));
  }
  CHECK(gamma_n(kn, m_red, 1.0) == 0.0);
}

TEST_CASE("head-on collisions: restitution 0.8 and contact time for b-b, s-s, b-s", "[contacts]") {
  const DemParams p = paper_species_params(20, 4);
  const int pairs[3][2] = {{0, 0}, {1, 1}, {0, 1}};
  for (const auto& pr : pairs) {
    INFO("species " << pr[0] << "-" << pr[1]);
    const Collision c = collide(pr[0], pr[1], 0.8);
    // The bound: the half-step velocity in the dashpot shifts e by O(γ_n dt) ≈ 1e-3.
    CHECK(std::abs(c.restitution - 0.8) < 0.005);
    // Contact time within 1 % (interpolated crossings; s-s contacts last ≈ 140 steps).
    CHECK(rel_err(c.contact_time, expected_tc(p, pr[0], pr[1], 0.8)) < 0.01);
  }
}

TEST_CASE("elastic collision (e = 1) returns the approach speed", "[contacts]") {
  const Collision c = collide(0, 1, 1.0);
  // Velocity Verlet is time-reversible for the pure spring: only O((ω dt)²) ≈ 1e-4 remains.
  CHECK(std::abs(c.restitution - 1.0) < 1e-3);
}
