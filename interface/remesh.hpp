// Remeshing of the periodic marker chain: the flow of paper Eq. 1 stretches the interface
// exponentially (rate σ = √(Δv c k/δ) at the hyperbolic points), so markers are inserted where a
// segment exceeds h_max — by Lagrangian label on the material curve (material_curve.hpp), or on a
// periodic cubic spline through the chain, parametrised by cumulative arc length s, with
// X(s) − L s/S periodic — and dropped where a segment falls below h_min.
#pragma once
#include <stdexcept>

#include "interface/interface_curve.hpp"

namespace granmix {

// The chain would need more markers than allowed; the run stops with this message.
struct MarkerCapError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RemeshOptions {
  double h_max = 0;  // cm, longest segment allowed
  double h_min = 0;  // cm, shortest segment allowed; must be ≤ h_max/3
  int max_markers = 200000;
};

struct RemeshStats {
  std::size_t inserted = 0, dropped = 0;
  double max_estimate = 0;  // cm, largest estimated position error of an inserted marker
};

class MarkerPlacer;

// True if any segment is longer than h_max or shorter than h_min; with a placer, segments it
// has given up (MarkerPlacer::resolvable) may stay longer.
bool needs_remesh(const InterfaceCurve& c, const RemeshOptions& o, const MarkerPlacer* placer = nullptr);

// A new chain whose segments lie in [h_min, h_max] (the first marker is kept, so the chain stays
// closed with the same period L). With a placer (c labelled) new markers get labels evenly spaced
// between their neighbours' and are placed on the material curve; without, on the spline (labels,
// if any, interpolated in chord length; the estimate compares cubic stencils in chord length).
// A segment whose new markers by label do not land between its ends is left unsplit and
// recorded with the placer as unresolved.
// Throws MarkerCapError above max_markers, std::invalid_argument for inconsistent options,
// IntegrationError from the placer.
InterfaceCurve remesh(const InterfaceCurve& c, const RemeshOptions& o, RemeshStats* stats = nullptr,
                      MarkerPlacer* placer = nullptr);

}  // namespace granmix
