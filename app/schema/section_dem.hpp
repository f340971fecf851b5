// Case-file mapping for the DEM: [tray], [species.<name>], [contact] (+ [contact.restitution_pairs]),
// [dem] and the root `seed` -> DemParams (particles/dem_params.hpp). All validation of DEM input
// happens here; the step loop trusts what it gets. Keys and ranges: docs/cases-dem.md.
#pragma once
#include "app/schema/schema.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

// Reads and validates the DEM sections. Calls finish() on [species.*], [contact] and [dem];
// [tray] (shared with the model) and the root are left to the caller.
DemParams parse_dem(schema::Section& root);

// Reads and validates every [tray] key (Lx, Ly, A, nu, sine_argument, theta, g). Used by the DEM
// and for the model's drive defaults, so both read the same words with the same checks.
// sine_argument: "nu t" (ν in rad/s) sets angular_nu; "2 pi nu t" (ν in Hz) is the default.
TrayParams parse_tray(schema::Section& tray);

}  // namespace granmix
