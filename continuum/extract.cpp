// Interface extraction (see extract.hpp). A crossing is a change of sign of s = c - 1/2 between
// neighbouring cell centres along y; cells with s = 0 exactly (empty, or perfectly mixed) carry
// the sign of the cell before them, so a run of undecided cells is not counted twice.
#include "continuum/extract.hpp"

#include <stdexcept>

namespace granmix {

MeasuredInterface extract_interface(const ConcentrationField& field, bool heavy_below) {
  if (field.nx < 1 || field.ny < 1 ||
      field.heavy_fraction.size() != static_cast<std::size_t>(field.nx) * field.ny)
    throw std::invalid_argument("extract_interface: field has an inconsistent grid");
  MeasuredInterface m;
  m.L = field.Lx;
  m.time = field.time;
  m.x.resize(field.nx);
  m.h.resize(field.nx);
  m.mixing_width.assign(field.nx, 0.0);
  m.crossings.assign(field.nx, 0);
  const double dy = field.dy();
  std::vector<double> crossing_y;
  for (int ix = 0; ix < field.nx; ++ix) {
    m.x[ix] = field.x_at(ix);
    crossing_y.clear();
    // Walk from the heavy side: step k = 0, 1, ... maps to row iy(k).
    auto row = [&](int k) { return heavy_below ? k : field.ny - 1 - k; };
    auto y_of = [&](double k) { return heavy_below ? (k + 0.5) * dy : field.Ly - (k + 0.5) * dy; };
    double prev_s = field.c(ix, row(0)) - 0.5;
    int prev_k = 0;
    int sign = prev_s > 0 ? 1 : (prev_s < 0 ? -1 : 0);
    bool all_heavy = sign >= 0, any_heavy = sign > 0;
    for (int k = 1; k < field.ny; ++k) {
      const double s = field.c(ix, row(k)) - 0.5;
      if (s > 0) any_heavy = true;
      if (s < 0) all_heavy = false;
      const int sk = s > 0 ? 1 : (s < 0 ? -1 : 0);
      if (sk == 0) continue;
      if (sign != 0 && sk != sign) {
        // Interpolate between the last decided cell prev_k and this one.
        const double frac = prev_s / (prev_s - s);
        crossing_y.push_back(y_of(prev_k + frac * (k - prev_k)));
      }
      sign = sk;
      prev_s = s;
      prev_k = k;
    }
    m.crossings[ix] = static_cast<int>(crossing_y.size());
    if (!crossing_y.empty()) {
      m.h[ix] = crossing_y.front();
      m.mixing_width[ix] = std::abs(crossing_y.back() - crossing_y.front());
    } else {
      const bool heavy_column = all_heavy && any_heavy;
      // Entirely heavy: the interface is at the far wall; otherwise at the heavy-side wall.
      m.h[ix] = (heavy_column == heavy_below) ? field.Ly : 0.0;
    }
  }
  return m;
}

}  // namespace granmix
