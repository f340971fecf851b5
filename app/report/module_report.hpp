// What each module adds to a report: its entries in summary.json and its figures (PNG files in
// the report folder, listed in report.md in the order they are added). The modules themselves
// write only their CSV/XYZ/checkpoint files; everything drawn is drawn here from their results.
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/analyze_run.hpp"
#include "app/report/report.hpp"
#include "app/run/dem_work_precision.hpp"
#include "compare/dem_vs_model.hpp"
#include "interface/model_run.hpp"
#include "interface/work_precision.hpp"
#include "particles/configuration.hpp"
#include "particles/dem_params.hpp"

namespace granmix {

// A time (or rate) rounded to 1e-3 for file names, titles and captions: "%g".
std::string time_label(double t);

// DEM: the species' mean x-velocities and delta_v(t) from series.csv's columns (dem/velocities.png).
void dem_velocity_plot(const DemParams& p, const std::map<std::string, std::vector<double>>& series,
                       Report& report);
// DEM work-precision: the figure (dem/work_precision.png) and the summary.json rows.
nlohmann::json dem_work_precision_report(const std::vector<DemWorkPrecisionRow>& rows, Report& report);

// Analysis: the headline numbers and the figures (analysis/*.png); `who` starts the titles.
nlohmann::json analysis_summary(const AnalysisResult& a);
void analysis_plots(const AnalysisResult& a, Report& report, const std::string& who);

// Model: the headline numbers, the amplitude plot and the interface panels in dir_rel/.
nlohmann::json model_summary(const ModelResult& r);
void model_pictures(const ModelParams& p, const ModelResult& r, Report& report, const std::string& dir_rel,
                    const std::string& what);
// Model work-precision: the figure (model/work_precision.png) and the summary.json rows.
nlohmann::json model_work_precision_report(const std::vector<WorkPrecisionRow>& rows, Report& report);

// DEM against model: the results entry, the normalised growth curves (compare/amplitudes.png)
// and the last DEM frame with the model interface drawn over it (compare/overlay.png).
nlohmann::json compare_summary(const DemAmplitudes& dem, const DemModelComparison& c, int analysis_modes);
void compare_figures(const std::vector<Configuration>& frames, const DemAmplitudes& dem,
                     const DemModelComparison& c, const AnalysisParams& aparams, Report& report);

}  // namespace granmix
