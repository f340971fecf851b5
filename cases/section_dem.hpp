// Case-file mapping for the DEM: [tray], [species.<name>], [contact] (+ [contact.restitution_pairs]),
// [dem] and the root `seed` -> DemParams (particles/dem_params.hpp). All validation of DEM input
// happens here; the step loop trusts what it gets. Keys and ranges: docs/cases-dem.md.
#pragma once
#include "cases/schema.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

// Reads and validates the DEM sections. Calls finish() on [species.*], [contact] and [dem];
// [tray] (shared with the model) and the root are left to the caller.
DemParams parse_dem(schema::Section& root);

// tray.sine_argument: true for "nu t" (ν in rad/s), false for "2 pi nu t" (ν in Hz, the default).
// Read by the DEM and by the model's tray defaults, so both accept the same words.
bool read_angular_nu(schema::Section& tray);

}  // namespace granmix
