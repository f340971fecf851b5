// [model] and [model.shear] of a case file → ModelParams for the kinematic interface model
// v_X = Δv(t) tanh(Y/δ), v_Y = c sin(kX) (paper Eq. 1). All validation of these keys lives here;
// every error is a schema::InputError with file, line and key. Keys: docs/cases-model.md.
#pragma once
#include "app/schema/schema.hpp"
#include "interface/model_params.hpp"

namespace granmix {

// Defaults the model takes from the case's [tray]: amplitude A (cm) and frequency ν (Hz), so that
// the oscillating protocol defaults to U = 2πAν, ν = tray ν (the paper's Δv(t) = 2πAν sin 2πνt).
struct TrayDefaults {
  double A = 0;             // cm
  double nu = 0;            // Hz, or rad/s when angular_nu (tray.sine_argument = "nu t")
  bool angular_nu = false;  // then the model's default frequency is ν/2π Hz, U = 2πAν still
};

// Reads root.table("model") (absent → default ModelParams). Paths (table, init_file) are relative
// to the folder of the case file. protocol = "dem" sets shear_from_dem; the runner fills the table.
ModelParams parse_model(schema::Section& root, const TrayDefaults& tray);

}  // namespace granmix
