// The model's starting interface for a mode m: the measured one translated in X so that its
// mode m, a cos(kX + θ), becomes a sin(kX), the phase that v_Y = c sin(kX) raises at the rate c.
// A translation of the periodic box changes no amplitude, so each mode m gets its own start.
#pragma once
#include "interface/interface_curve.hpp"

namespace granmix {

InterfaceCurve aligned_initial(const InterfaceCurve& in, int m);

}  // namespace granmix
