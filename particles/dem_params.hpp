// Parameters of the DEM model of Pica Ciamarra, Coniglio & Nicodemi (PRL 2005): disks on a tray
// periodic in x with hard walls at y = 0, Ly; contacts f = kn δ n − γ_n m_red v_n; tray drag
// −μ_α (v − v_tray), v_tray = 2πAν sin(2πνt) x̂, tilt force m g sinθ x̂, noise ⟨ξξ⟩ = 2Γδ. Units cgs.
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/word_table.hpp"
#include "particles/execution_options.hpp"

namespace granmix {

// The initial state (case key dem.init): species in horizontal bands (bottom to top in
// band_order), all species mixed at random, or read from init_file.
enum class InitialState { segregated, mixed, file };
// The noise kicks (dem.noise_distribution): uniform with the Gaussian's variance, or exact normals.
enum class NoiseDistribution { uniform, gaussian };
// The step (dem.integrator): a symmetric split with an exact Ornstein–Uhlenbeck step for drag,
// drive, tilt and noise, or plain leapfrog with explicit drag (unstable for dt > 2τ).
enum class Integrator { ou_split, verlet };

// The case words of these choices, one row each.
inline constexpr WordTable<InitialState, 3> kInitialStateWords{
    {{"segregated", InitialState::segregated}, {"mixed", InitialState::mixed}, {"file", InitialState::file}}};
inline constexpr WordTable<NoiseDistribution, 2> kNoiseDistributionWords{
    {{"uniform", NoiseDistribution::uniform}, {"gaussian", NoiseDistribution::gaussian}}};
inline constexpr WordTable<Integrator, 2> kIntegratorWords{
    {{"ou_split", Integrator::ou_split}, {"verlet", Integrator::verlet}}};

inline std::string to_string(InitialState v) { return word_of(kInitialStateWords, v); }
inline std::string to_string(NoiseDistribution v) { return word_of(kNoiseDistributionWords, v); }
inline std::string to_string(Integrator v) { return word_of(kIntegratorWords, v); }

struct SpeciesParams {
  std::string name;
  double mass = 1;            // g (per grain of the mean diameter)
  double diameter = 1;        // cm, mean
  double polydispersity = 0;  // relative standard deviation of the diameter
  double mu = 0.28;           // g/s, drag coefficient against the tray
  double area_fraction = 0;   // of the whole tray Lx·Ly
  std::int64_t count = 0;     // if > 0 overrides area_fraction
};

// The paper prints v_tray = 2πAν sin(νt) once and Δv = 2πAν sin(2πνt) twice. Default: ν in Hz,
// v_tray = 2πAν sin(2πνt) (peak speed 2πAν, displacement amplitude A). angular_nu = true reads the
// v_tray formula literally: ω = ν (ν in rad/s), same peak speed 2πAν, displacement amplitude 2πA.
struct TrayParams {
  double Lx = 320, Ly = 16;  // cm
  double A = 0;              // cm, oscillation amplitude (default reading)
  double nu = 0;             // Hz (rad/s when angular_nu)
  bool angular_nu = false;   // case key tray.sine_argument = "nu t"
  double theta_deg = 0;      // degrees, tilt about the y axis (force m g sinθ x̂)
  double g = 981;            // cm/s²

  double peak_speed() const { return 2 * M_PI * A * nu; }           // cm/s, U = 2πAν
  double omega() const { return angular_nu ? nu : 2 * M_PI * nu; }  // rad/s
  double frequency_hz() const { return omega() / (2 * M_PI); }      // Hz, 1/period
};

struct ContactParams {
  static constexpr double kDefaultRestitution = 0.8;
  double kn = 2e5;                  // g/s², normal spring constant
  std::vector<double> restitution;  // n_species × n_species, row-major; empty = kDefaultRestitution
  bool clip_attractive = false;     // clip the normal force at zero (not in the paper)
};

struct DemParams {
  TrayParams tray;
  ContactParams contact;
  std::vector<SpeciesParams> species;
  bool mass_scales_with_area = false;  // m ∝ D² relative to the species' mean D
  double t_end = 1;                    // s
  double dt = 6e-6;                    // s
  bool dt_auto = false;                // dt = t_c,min / steps_per_collision
  double steps_per_collision = 50;     // steps in the shortest contact when dt_auto
  InitialState init = InitialState::segregated;
  std::string init_file;
  std::vector<std::string> band_order;  // bottom → top; empty = species order
  double init_max_overlap = 0.01;       // largest initial overlap accepted, δ / D_min of the pair
  double noise_gamma = 0.2;             // Γ, g² cm² s⁻³
  NoiseDistribution noise = NoiseDistribution::uniform;
  Integrator integrator = Integrator::ou_split;
  double dump_every = 1;          // s, frames.xyz
  double dump_early_every = 0;    // s, extra frames up to dump_early_until (0 = none)
  double dump_early_until = 0;    // s
  double series_every = 0.01;     // s, series.csv
  std::vector<double> snapshots;  // s
  double checkpoint_every = 0;    // s, 0 = only at the end or on a signal
  double skin = 0;                // Verlet skin in units of the largest diameter; 0 = auto
  double outer_skin = 0;          // the outer list's skin, same units; 0 = auto
  std::uint64_t seed = 1;
  int threads = 0;             // 0 = OpenMP default
  ExecutionOptions execution;  // how the step loop runs (no trajectory depends on it)
};

// Damping rate γ_n (1/s) giving restitution e for reduced mass m_red (g):
// γ_n = 2 ω0 |ln e| / √(π² + ln² e), ω0² = kn / m_red.
double gamma_n(double kn, double m_red, double e);
// The same formula for a given ω0: 2 ω0 |ln e| / √(π² + ln² e). With ω0 = √kn it is γ_n √m_red
// (the step loop's per-species-pair damping table; the same operations as gamma_n, bit for bit).
double dashpot_rate(double omega0, double e);
// Duration (s) of a binary contact: t_c = π / √(ω0² − γ_n²/4).
double contact_time(double kn, double m_red, double gamma);
// Restitution of the pair of species (a, b) (kDefaultRestitution when the table is empty).
double restitution(const DemParams& p, std::size_t a, std::size_t b);
// Lightest grain (g) of a species, accounting for mass_scales_with_area and the diameter cut-off.
double min_grain_mass(const DemParams& p, std::size_t species);
// A pair of species whose contact does not rebound (overdamped, or a reduced mass that
// overflows or underflows, e.g. a mass of 1e300 g): which pair, for the error message.
struct NoReboundError : std::invalid_argument {
  NoReboundError(const std::string& what, std::size_t a, std::size_t b, double reduced_mass)
      : std::invalid_argument(what), species_a(a), species_b(b), m_red(reduced_mass) {}
  std::size_t species_a, species_b;
  double m_red;  // g
};
// Shortest contact time over all species pairs (the stiffest pair, lightest grains); throws
// NoReboundError for the first pair without one.
double min_contact_time(const DemParams& p);
// The step dt = "auto" gives: t_c,min / steps_per_collision.
double auto_dt(const DemParams& p);
// The time step the run uses: dt, or auto_dt when dt_auto.
double resolved_dt(const DemParams& p);
// The Verlet skin the run uses (units of the largest diameter): skin, or when 0 ("auto")
// 0.02 × max(1, dt / 6 μs), at most 0.1: grains move ∝ dt per step, so the skin grows with dt
// to keep rebuilds as rare (in steps) as at the paper's dt.
double resolved_skin(const DemParams& p);
// The outer list's skin (units of the largest diameter, ≥ the skin): outer_skin, or when 0
// ("auto") the skin + 0.25. The cells are sized by it (fewer cell rebuilds; the list the forces
// read is filtered from it, see NeighbourList). Simulation lowers it where the tray would hold
// fewer than three cells.
double resolved_outer_skin(const DemParams& p);
// The threads the step loop asks for: the requested count (p.threads), or when 0 the OpenMP
// default (OMP_NUM_THREADS, else every core).
int resolved_threads(int requested);
int resolved_threads(const DemParams& p);
// cm²: a species' mean disk area, π/4 D² (1 + polydispersity²) (the mean of π d²/4 over Gaussian
// diameters of mean D and relative spread `polydispersity`; for estimates, the truncation left out).
double mean_grain_area(const SpeciesParams& s);
// Diameter cut-offs (relative to the mean) of the truncated Gaussian polydispersity:
// [max(0.1, 1 − 3p), 1 + 3p].
double min_relative_diameter(double polydispersity);
double max_relative_diameter(double polydispersity);

}  // namespace granmix
