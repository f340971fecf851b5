// [analysis] of a case file -> AnalysisParams for the analysis of DEM frames and model curves
// (coarse-graining, interface modes, growth-rate fits, stripes, g(r), phase thresholds). All
// validation of these keys lives here; errors are schema::InputError with file, line and key.
// Keys, units, defaults and ranges: docs/cases-analysis.md.
#pragma once
#include <string>
#include <vector>

#include "analysis/analyze_run.hpp"
#include "app/schema/schema.hpp"

namespace granmix {

// Reads root.table("analysis") (absent -> defaults). species_names are the case's species in
// index order (heavy and gr_species are given by name). heavy_below_default is the value of
// heavy_below when the key is absent (the runner passes what the initial state implies, e.g.
// dem.band_order). tray_Lx (cm), when > 0, lets the limits that depend on the tray be checked
// here rather than at run time: gr_r_max <= Lx/2 and modes <= round(Lx/cell)/2.
AnalysisParams parse_analysis(schema::Section& root, const std::vector<std::string>& species_names,
                              bool heavy_below_default = true, double tray_Lx = 0.0);

}  // namespace granmix
