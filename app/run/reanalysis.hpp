// Re-analysis of stored runs (`granmix analyze DIR [--set analysis.key=value]...`): the analysis
// of a finished run, or of every finished point of a sweep, is computed again from its stored
// frames, without running the DEM, with the case's [analysis] keys or new ones. It rewrites the
// analysis/ files and plots, the analysis entry and figures of summary.json and report.md (each
// file atomically), and for a sweep sweep.csv, ensembles.csv and the sweep plot. case.toml is
// left as the run wrote it (it says what the DEM ran); summary.json's `reanalysis` records the
// overrides, and its `parameters.analysis` the keys now in force. A [compare] section is not
// run again: its results stay those of the original analysis.
#pragma once
#include <string>
#include <vector>

namespace granmix {

// Returns 0. Throws schema::InputError (exit code 2) when dir is not a finished run or sweep, or
// an override names a key outside [analysis] (it would change what the DEM ran).
int analyze_stored(const std::string& dir, const std::vector<std::string>& overrides, bool quiet);

}  // namespace granmix
