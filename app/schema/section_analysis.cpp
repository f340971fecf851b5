// Case-file mapping for the analysis: [analysis] keys -> AnalysisParams (analysis/analyze_run.hpp),
// with the fit window given as "auto" or [t0, t1] in s, species by name, and the phase thresholds
// of analysis/phases.hpp under the same names as in PhaseParams.
#include "app/schema/section_analysis.hpp"

#include <algorithm>
#include <cmath>

namespace granmix {
namespace {
using schema::InputError;
using schema::Range;
using schema::Section;

int species_index(Section& s, const std::string& key, const std::string& fallback,
                  const std::vector<std::string>& names) {
  const std::string name = s.choice(key, fallback, names);
  return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}
// window = "auto" | [t0, t1] (s).
void parse_window(Section& a, AnalysisParams& p) {
  if (!a.has("window")) return;
  bool is_word = true;
  std::string word;
  try {
    word = a.string("window", "auto");
  } catch (const InputError&) {
    is_word = false;
  }
  if (is_word) {
    if (word != "auto") a.fail("window", "\"auto\" or [t0, t1] (s)", "\"" + word + "\"");
    p.window = "auto";
  } else {
    std::vector<double> w;
    try {
      w = a.numbers("window", {}, Range::nonnegative());
    } catch (const InputError&) {
      a.fail("window", "\"auto\" or [t0, t1] with 0 <= t0 < t1 (s)", "another value");
    }
    if (w.size() != 2)
      a.fail("window", "\"auto\" or [t0, t1] (two times in s)", std::to_string(w.size()) + " numbers");
    if (!(w[1] > w[0])) a.fail("window", "[t0, t1] with t0 < t1", "t1 <= t0");
    p.window = "given";
    p.t0 = w[0];
    p.t1 = w[1];
  }
}

// The phase classification's thresholds.
PhaseParams parse_phase(Section& a, const PhaseParams& defaults) {
  PhaseParams ph = defaults;
  ph.neighbour_factor = a.number("neighbour_factor", ph.neighbour_factor, Range::closed(1.0, 3.0));
  ph.final_fraction = a.number("final_fraction", ph.final_fraction, Range::open_closed(0.0, 1.0));
  ph.contrast_min = a.number("contrast_min", ph.contrast_min, Range::open_closed(0.0, 1.0));
  ph.segregation_min = a.number("segregation_min", ph.segregation_min, Range::open_closed(0.0, 1.0));
  ph.band_cell = a.number("band_cell", ph.band_cell, Range::positive());
  ph.gr_min_prominence = a.number("gr_min_prominence", ph.gr_min_prominence, Range::nonnegative());
  ph.gr_local_radius = a.number("gr_local_radius", ph.gr_local_radius, Range::nonnegative());
  ph.blocked_displacement = a.number("blocked_displacement", ph.blocked_displacement, Range::nonnegative());
  ph.lambda_window = a.number("lambda_window", ph.lambda_window, Range::open_closed(0.0, 1.0));
  ph.lambda_shuffles = static_cast<int>(a.integer("lambda_shuffles", ph.lambda_shuffles, 1, 1000));
  ph.lambda_false_alarm = a.number("lambda_false_alarm", ph.lambda_false_alarm, Range::open(0.0, 1.0));
  ph.psi6_cutoff = a.number("psi6_cutoff", ph.psi6_cutoff, Range::open(1.0, 1.7));
  ph.drift_window = a.number("drift_window", ph.drift_window, Range::open_closed(0.0, 1.0));
  ph.drift_sigmas = a.number("drift_sigmas", ph.drift_sigmas, Range::positive());
  ph.drift_noise_factor = a.number("drift_noise_factor", ph.drift_noise_factor, Range::nonnegative());
  ph.drift_min_frames = static_cast<int>(a.integer("drift_min_frames", ph.drift_min_frames, 3, 100000));
  return ph;
}
}  // namespace

AnalysisParams parse_analysis(Section& root, const std::vector<std::string>& species_names,
                              bool heavy_below_default, double tray_Lx) {
  AnalysisParams p;
  Section a = root.table("analysis");
  if (species_names.empty())
    throw InputError(a.file() + ": analysis: the case defines no species to analyse");
  p.heavy_species = species_index(a, "heavy", species_names.front(), species_names);
  p.heavy_below = a.boolean("heavy_below", heavy_below_default);
  p.gr_species = species_index(a, "gr_species", species_names[p.heavy_species], species_names);
  p.species_names = species_names;

  p.modes = static_cast<int>(a.integer("modes", p.modes, 1, 4096));
  p.kernel_width = a.number("kernel_width", p.kernel_width, Range::positive());
  p.cell = a.number("cell", p.cell, Range::positive());
  if (p.cell > 4.0 * p.kernel_width)
    a.fail("cell", "must not exceed 4 kernel widths (4 * kernel_width = " +
                       std::to_string(4.0 * p.kernel_width) + " cm): the grid would undersample the kernel");

  parse_window(a, p);
  p.fit_tolerance = a.number("fit_tolerance", p.fit_tolerance, Range::open_closed(0.0, 5.0));
  p.fit_min_points = static_cast<int>(a.integer("fit_min_points", p.fit_min_points, 3, 100000));
  p.fit_min_rise = a.number("fit_min_rise", p.fit_min_rise, Range::nonnegative());

  p.gr_r_max = a.number("gr_r_max", p.gr_r_max, Range::positive());
  p.gr_bin = a.number("gr_bin", p.gr_bin, Range::positive());
  if (!(p.gr_bin < p.gr_r_max)) a.fail("gr_bin", "a bin smaller than gr_r_max", "gr_bin >= gr_r_max");
  if (tray_Lx > 0.0) {
    if (p.gr_r_max > 0.5 * tray_Lx)
      a.fail("gr_r_max", "at most half the tray length (Lx/2 = " + std::to_string(0.5 * tray_Lx) + " cm)",
             std::to_string(p.gr_r_max));
    const long columns = std::max(1L, std::lround(tray_Lx / p.cell));
    if (p.modes > columns / 2)
      a.fail(
          "modes",
          "at most half the number of grid columns (round(Lx/cell)/2 = " + std::to_string(columns / 2) + ")",
          std::to_string(p.modes));
  }
  p.curve_points = static_cast<int>(a.integer("curve_points", p.curve_points, 4, 1 << 20));
  if (p.modes > p.curve_points / 2)
    a.fail("modes", "at most curve_points / 2 = " + std::to_string(p.curve_points / 2),
           std::to_string(p.modes));

  p.phase = parse_phase(a, p.phase);
  a.finish();
  return p;
}

}  // namespace granmix
