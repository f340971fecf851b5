// Non-affine displacement of a species from the first frame (see mobility.hpp). One pass over the
// frames; O(N) per frame.
#include "analysis/mobility.hpp"

#include <cmath>
#include <stdexcept>

namespace granmix {

Mobility species_mobility(const std::vector<Configuration>& frames, int species) {
  Mobility m;
  if (frames.empty()) return m;
  const Configuration& first = frames.front();
  std::vector<int> ids;
  for (std::size_t i = 0; i < first.size(); ++i)
    if (species < 0 || first.species[i] == species) ids.push_back(static_cast<int>(i));
  m.grains = static_cast<int>(ids.size());
  for (int i : ids) m.diameter += 2.0 * first.radius[i] / ids.size();
  std::vector<double> ux(ids.size(), 0.0), uy(ids.size(), 0.0);  // unwrapped r_i(t) - r_i(t0)
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const Configuration& c = frames[f];
    if (c.size() != first.size() || c.Lx != first.Lx)
      throw std::invalid_argument("mobility: the frames do not hold the same grains in the same tray");
    if (f > 0) {
      const Configuration& prev = frames[f - 1];
      for (std::size_t a = 0; a < ids.size(); ++a) {
        const int i = ids[a];
        double dx = c.x[i] - prev.x[i];
        dx -= c.Lx * std::round(dx / c.Lx);
        ux[a] += dx;
        uy[a] += c.y[i] - prev.y[i];
      }
    }
    double mx = 0.0, my = 0.0;
    for (std::size_t a = 0; a < ids.size(); ++a) {
      mx += ux[a];
      my += uy[a];
    }
    const double n = ids.empty() ? 1.0 : static_cast<double>(ids.size());
    mx /= n;
    my /= n;
    double sq = 0.0;
    for (std::size_t a = 0; a < ids.size(); ++a)
      sq += (ux[a] - mx) * (ux[a] - mx) + (uy[a] - my) * (uy[a] - my);
    m.times.push_back(c.time);
    m.rms.push_back(std::sqrt(sq / n));
  }
  return m;
}

}  // namespace granmix
