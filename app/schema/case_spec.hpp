// A case: the parsed, validated TOML scene. The sections present decide what runs:
//   [dem] the particle simulation, [model] the interface model, [analysis] spectra/fits/phases of
//   DEM frames, [compare] DEM against model, [sweep] many points of this case.
// Each module's section is read by that module's app/schema/section_<module>.cpp.
#pragma once
#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "app/run/dem_work_precision.hpp"
#include "app/schema/schema.hpp"
#include "app/schema/section_analysis.hpp"
#include "app/schema/section_dem.hpp"
#include "app/schema/section_model.hpp"
#include "compare/compare_params.hpp"

namespace granmix {

// [sweep]: a list of points, each a set of overrides of this case's keys.
struct SweepAxis {
  std::string key;                  // dotted case key, e.g. "species.b.area_fraction"
  std::vector<toml::table> values;  // each: { v = <value> }
  std::vector<std::string> labels;  // printable values
};
struct SweepSpec {
  std::string combine = "grid";  // grid (product) | zip (parallel lists)
  std::vector<SweepAxis> axes;
  int parallel = 0;           // concurrent points; 0 → number of cores
  std::string plot = "none";  // none | phase_diagram | lambda
  std::string plot_x;         // key on the plot's x axis (lambda plot)

  bool swept(const std::string& key) const {
    for (const auto& a : axes)
      if (a.key == key) return true;
    return false;
  }
};

struct CaseSpec {
  std::string file;  // the case file as given
  std::string dir;   // its folder (relative paths in the case are relative to it)
  std::string name;
  std::uint64_t seed = 1;
  toml::table doc;            // after --set overrides
  std::string resolved_text;  // doc as TOML text (case.toml in the report)
  std::uint64_t hash = 0;     // identifies the case and its parameters, all but sweep.parallel
  std::vector<std::string> species_names;
  std::optional<DemParams> dem;
  std::optional<ModelParams> model;
  bool model_shear_from_dem = false;
  std::optional<AnalysisParams> analysis;
  std::string analysis_dem_run;  // stored run folder the analysis reads; "" = this case's DEM
  std::optional<CompareParams> compare;
  std::optional<DemWorkPrecisionParams> dem_work_precision;  // [dem_work_precision]
  std::optional<SweepSpec> sweep;
};

// Reads, overrides, validates. Throws schema::InputError (exit code 2) for any bad input.
// ignore_sweep: parse a sweep point (the [sweep] section is skipped, not validated again).
CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides,
                   bool ignore_sweep = false);

// The same from TOML text (`name` stands for the file in messages; relative paths resolve against
// `dir`). Used by the fuzzer and by tests.
CaseSpec load_case_text(const std::string& text, const std::string& name, const std::string& dir,
                        const std::vector<std::string>& overrides, bool ignore_sweep = false);

// Expands a sweep into its points: each point is a list of "key=value" overrides.
std::vector<std::vector<std::string>> sweep_points(const SweepSpec& sweep);

// "i/n" → (i, n) with 0 <= i < n; throws InputError otherwise.
std::pair<int, int> parse_shard(const std::string& spec);

// The plan `granmix check` prints: modules, resolved parameters with units, expected outputs.
std::string describe_plan(const CaseSpec& spec);

}  // namespace granmix
