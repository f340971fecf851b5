// The interface between the species measured from a coarse-grained concentration field: per column
// x_j the height h(x_j) where the heavy fraction first crosses 1/2 coming from the heavy side
// (linear interpolation between cell centres), and the width of the mixing zone (first to last
// crossing) where the column crosses 1/2 several times.
#pragma once
#include <vector>

#include "continuum/coarse_grain.hpp"

namespace granmix {

struct MeasuredInterface {
  double L = 0.0;                    // cm, period in x (the tray length)
  double time = 0.0;                 // s
  std::vector<double> x;             // cm, column centres (uniform grid)
  std::vector<double> h;             // cm, y of the interface
  std::vector<double> mixing_width;  // cm, last crossing - first crossing (0 for one crossing)
  std::vector<int> crossings;        // number of 1/2 crossings in the column
};

// heavy_below: the heavy species starts at the wall y = 0 (scan columns upwards); otherwise it
// starts at y = Ly (scan downwards). A column with no crossing gets h at the far wall if it is
// entirely heavy, at the heavy-side wall if entirely light.
MeasuredInterface extract_interface(const ConcentrationField& field, bool heavy_below);

}  // namespace granmix
