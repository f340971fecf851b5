// Configuration: a plain snapshot of the DEM state that other modules read (analysis, interface
// extraction, reports). Structure of arrays; units cgs: positions and radii in cm, velocities in
// cm/s, masses in g, time in s. The tray is [0, Lx) x [0, Ly], periodic in x, walls at y = 0, Ly.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace granmix {

// A grain of radius r at height y (cm) fits between the walls at 0 and Ly, to round-off (1e-9 Ly):
// the bound the engine holds a given configuration to.
inline bool within_walls(double y, double r, double Ly) {
  const double tolerance = 1e-9 * Ly;
  return y >= r - tolerance && y <= Ly - r + tolerance;
}

struct Configuration {
  double time = 0.0;                       // s
  double Lx = 0.0;                         // cm, periodic direction
  double Ly = 0.0;                         // cm, between the walls
  std::vector<std::string> species_names;  // index = species id
  std::vector<int> species;                // per grain, index into species_names
  std::vector<double> x, y;                // cm
  std::vector<double> vx, vy;              // cm/s
  std::vector<double> radius;              // cm
  std::vector<double> mass;                // g

  std::size_t size() const { return x.size(); }
  // Appends one grain (cm, cm/s, g).
  void add_grain(int s, double gx, double gy, double grain_radius, double grain_mass, double gvx = 0,
                 double gvy = 0) {
    species.push_back(s);
    x.push_back(gx);
    y.push_back(gy);
    vx.push_back(gvx);
    vy.push_back(gvy);
    radius.push_back(grain_radius);
    mass.push_back(grain_mass);
  }
  int species_id(const std::string& name) const {
    for (std::size_t s = 0; s < species_names.size(); ++s)
      if (species_names[s] == name) return static_cast<int>(s);
    return -1;
  }
};

}  // namespace granmix
