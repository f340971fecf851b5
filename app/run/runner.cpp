// The case runner (see runner.hpp): it only orders the modules' stages (stages.hpp) and hands
// their results to the report (app/report/module_report.hpp).
#include "app/run/runner.hpp"

#include <gsl/gsl_errno.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "analysis/analyze_run.hpp"
#include "app/cli/version.hpp"
#include "app/report/module_report.hpp"
#include "app/report/report.hpp"
#include "app/run/stages.hpp"
#include "app/sweep/sweep.hpp"
#include "compare/dem_vs_model.hpp"
#include "particles/dem_params.hpp"
#include "particles/dem_run.hpp"

namespace granmix {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace run_detail;

namespace run_detail {
json toml_to_json(const toml::node& n) {
  if (auto t = n.as_table()) {
    json j = json::object();
    for (auto&& [k, v] : *t) j[std::string(k.str())] = toml_to_json(v);
    return j;
  }
  if (auto a = n.as_array()) {
    json j = json::array();
    for (auto&& v : *a) j.push_back(toml_to_json(v));
    return j;
  }
  if (auto s = n.as_string()) return s->get();
  if (auto i = n.as_integer()) return i->get();
  if (auto f = n.as_floating_point()) return finite_or_null(f->get());
  if (auto b = n.as_boolean()) return b->get();
  return "?";  // dates and times do not occur in case files
}
}  // namespace run_detail

namespace {

extern "C" void stop_signal_handler(int) { request_stop(); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = stop_signal_handler;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

RunRecord start_record(const CaseSpec& spec, const std::string& folder) {
  RunRecord rec;
  rec.summary["case"] = spec.name;
  rec.summary["case_file"] = spec.file;
  rec.summary["granmix_version"] = version_string();
  rec.summary["git_commit"] = git_commit();
  rec.summary["seed"] = spec.seed;
  rec.summary["parameters"] = toml_to_json(spec.doc);
  rec.report = Report{folder, {}};
  return rec;
}

int run_sweep_stage(const CaseSpec& spec, const RunOptions& opt, const std::string& folder, RunRecord& rec) {
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = run_sweep(spec, opt, folder);
  rec.wall["sweep"] = seconds_since(t0);
  rec.modules.push_back("sweep");
  if (rc != 0) return rc;  // no summary.json: the sweep is not finished
  rec.results["sweep"]["points"] = sweep_points(*spec.sweep).size();
  add_sweep_report(folder, rec.report, rec.results["sweep"]);
  return 0;
}

// The analysis of the DEM frames, for [analysis] and for [compare]; false when there are none.
bool run_analysis_stage(const CaseSpec& spec, const DemOutcome& dem, const AnalysisParams& aparams,
                        const std::string& folder, RunRecord& rec, AnalysisResult& dem_analysis) {
  if (!(spec.analysis || spec.compare) || dem.frames.empty()) return false;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string dir = spec.analysis ? module_folder(folder, "analysis") : std::string();
  dem_analysis = analyze_frames(dem.frames, aparams, dir);
  if (spec.analysis) {
    rec.modules.push_back("analysis");
    rec.wall["analysis"] = seconds_since(t0);
    rec.results["analysis"] = analysis_summary(dem_analysis);
    analysis_plots(dem_analysis, rec.report, "DEM");
  }
  return true;
}

// The model's parameters when it starts after the DEM: a [model.shear] protocol "dem" reads the
// DEM's series.csv.
ModelParams model_params_after_dem(const CaseSpec& spec, const DemOutcome& dem) {
  ModelParams mp = *spec.model;
  if (mp.shear_from_dem) {
    if (dem.dir.empty())
      throw schema::InputError(spec.file +
                               ": model.shear.protocol = \"dem\" needs a [dem] section (or compare.dem_run)");
    mp.shear = ShearProtocol::from_csv(dem.dir + "/series.csv", mp.shear_column);
  }
  return mp;
}

// [compare]: its results go into rec, its figures into the returned list (the runner places them
// after the model's).
Report run_compare_stage(const CaseSpec& spec, const DemOutcome& dem, const AnalysisResult& dem_analysis,
                         const AnalysisParams& aparams, const ModelParams& base_model, RunRecord& rec) {
  const CompareParams& cp = *spec.compare;
  const auto t0 = std::chrono::steady_clock::now();
  Report figures{rec.report.folder, {}};
  // The DEM's parameters: this case's, or those of the stored run (its resolved case.toml).
  const DemParams dp =
      spec.dem ? *spec.dem : *load_case((fs::path(cp.dem_run) / "case.toml").string(), {}, true).dem;
  const double period = dp.tray.A > 0 && dp.tray.nu > 0 ? 1.0 / dp.tray.frequency_hz() : 0.0;
  DemAmplitudes amplitudes;
  try {
    amplitudes = measure_dem_amplitudes(dem.frames, dem_analysis, aparams, cp, period);
  } catch (const CompareWindowError& e) {
    throw schema::InputError(spec.file + ": " + e.what());
  }
  const ShearProtocol prescribed = (spec.model && !base_model.shear_from_dem && !base_model.shear.empty())
                                       ? base_model.shear
                                       : prescribed_shear(dp);
  // The model's Δv is half the DEM's jump delta_v (compare/model_parameters.hpp).
  const ShearProtocol measured = measured_half_jump(dem.dir + "/series.csv");
  const MeasuredParameters params = measure_dem_parameters(dem.frames, amplitudes, aparams);
  const std::string dir = module_folder(rec.report.folder, "compare");
  const DemModelComparison c =
      compare_dem_model(amplitudes, params, base_model, prescribed, measured, cp, aparams, dir);
  compare_figures(dem.frames, amplitudes, c, aparams, figures);
  const json& out = rec.results["compare"] = compare_summary(amplitudes, c, dem_analysis.modes);
  if (out.value("mode_at_cap", false))
    std::cerr << "granmix: compare: " << out["note"].get<std::string>() << "\n";
  rec.wall["compare"] = seconds_since(t0);
  return figures;
}

// The modules of one case (not a sweep), in order DEM → analysis → model → compare. With two
// threads or more the model runs on its own thread: during the DEM when it does not read the
// DEM's Δv (Fig. 1a: its 15–18 s of model cost the DEM ≈ 5–6 s on one thread instead of two),
// else beside the comparison (which starts models from the DEM's interface). (Not beside a DEM
// work-precision ladder, whose runs after the DEM take every thread.) The figures are listed in
// the same order whether the model ran beside the DEM, beside the comparison, or after.
int run_modules(const CaseSpec& spec, const RunOptions& opt, const ReportFolder& folder, RunRecord& rec) {
  if (spec.dem) install_stop_handlers();  // only the DEM checkpoints on a signal
  // The run's threads, resolved as the DEM resolves them (--threads, [dem] threads, OpenMP).
  // A sweep point's share of the cores may be one (thread_share): its model runs after the DEM.
  const int threads = !opt.thread_share.empty()
                          ? 1
                          : resolved_threads(opt.threads > 0 ? opt.threads : spec.dem ? spec.dem->threads : 0);
  const bool model_during_dem =
      spec.model && spec.dem && !spec.model->shear_from_dem && threads >= 2 && !spec.dem_work_precision;
  const bool beside = spec.model && threads >= 2 && (model_during_dem || spec.compare);
  // GSL's handler is one global: with it off before the threads start, the modules' local
  // off/restore pairs cannot restore GSL's aborting default while the other thread needs it off.
  if (beside) gsl_set_error_handler_off();
  ModelStage model(spec, opt, folder.path, beside);
  if (model_during_dem) model.start(*spec.model, true);
  DemOutcome dem;
  if (spec.dem) {
    rec.modules.push_back("dem");
    dem = run_dem_module(spec, opt, folder.resuming, rec, model_during_dem ? &model.state() : nullptr);
    model.state().dem_running = false;
    if (dem.interrupted) {
      std::cerr << "granmix: interrupted; checkpoint written. Continue with: granmix run " << spec.file
                << " -o " << folder.path << " --resume\n";
      return 1;
    }
  } else {
    dem = stored_dem(spec);
  }
  const AnalysisParams aparams = spec.analysis ? *spec.analysis : AnalysisParams{};
  if (spec.dem_work_precision) run_dem_work_precision(spec, opt, aparams, folder.path, rec);
  AnalysisResult dem_analysis;
  const bool have_dem_analysis = run_analysis_stage(spec, dem, aparams, folder.path, rec, dem_analysis);
  if (spec.compare && (!have_dem_analysis || dem.frames.size() < 3))  // before the model starts
    throw schema::InputError(spec.file +
                             ": [compare] needs a DEM run with at least 3 frames (set dem.dump_every)");
  if (spec.model) {
    rec.modules.push_back("model");
    if (!model_during_dem) model.start(model_params_after_dem(spec, dem), false);
  }
  if (spec.model && !(beside && spec.compare)) model.finish(rec);
  if (spec.compare) {
    rec.modules.push_back("compare");
    const Report more = run_compare_stage(spec, dem, dem_analysis, aparams, model.params(), rec);
    if (beside) model.finish(rec);  // its figures first, as in a run one after the other
    rec.report.figures.insert(rec.report.figures.end(), more.figures.begin(), more.figures.end());
  }
  return 0;
}

}  // namespace

int run_case(const CaseSpec& spec, const RunOptions& opt) {
  // Everything that can be refused is refused before the report folder is touched.
  if (!opt.shard.empty()) {
    parse_shard(opt.shard);
    if (!spec.sweep)
      throw schema::InputError(spec.file + ": --shard " + opt.shard + " splits a sweep, and the case has no [sweep]");
  }
  if (spec.sweep && !opt.sweep_point) validate_sweep_points(spec, opt.overrides);
  FolderOptions fo;
  fo.out_dir = opt.out_dir;
  fo.resume = opt.resume;
  fo.force = opt.force;
  const ReportFolder folder = prepare_report_folder(spec.name, fo, spec.resolved_text, spec.hash);
  const auto start = std::chrono::steady_clock::now();
  RunRecord rec = start_record(spec, folder.path);
  const int rc = spec.sweep && !opt.sweep_point ? run_sweep_stage(spec, opt, folder.path, rec)
                                                : run_modules(spec, opt, folder, rec);
  if (rc != 0) return rc;
  rec.wall["total"] = seconds_since(start);
  rec.summary["modules"] = rec.modules;
  rec.summary["wall_s"] = rec.wall;
  rec.summary["results"] = rec.results;
  json figures = json::array();  // kept for a re-analysis, which replaces the analysis figures
  for (const auto& f : rec.report.figures) figures.push_back({{"file", f.file}, {"caption", f.caption}});
  rec.summary["figures"] = figures;
  write_report_md(folder.path, "granmix report: " + spec.name, rec.summary, rec.report.figures);
  write_summary(folder.path, rec.summary);  // last: its presence means the run finished
  std::cout << "report: " << folder.path << "/report.md\n";
  return 0;
}

int gather_sweeps(const std::vector<std::string>& dirs, const std::string& out_dir, bool quiet) {
  // The merge goes to a folder of its own: written into a shard it would replace that shard's
  // tables, and a shard named twice would count as two.
  std::vector<fs::path> inputs;
  for (const auto& d : dirs) {
    const fs::path p = fs::weakly_canonical(d);
    if (std::find(inputs.begin(), inputs.end(), p) != inputs.end())
      throw schema::InputError("gather: " + d + " is named twice");
    inputs.push_back(p);
  }
  // (One folder summarised in place, `gather DIR -o DIR`, rewrites its tables from its own points.)
  const bool in_place = std::find(inputs.begin(), inputs.end(), fs::weakly_canonical(out_dir)) != inputs.end();
  if (inputs.size() > 1 && in_place)
    throw schema::InputError("gather: -o " + out_dir + " is one of the folders gathered; merge into a folder of its own");
  if (fs::exists(out_dir) && !fs::is_directory(out_dir))
    throw schema::InputError("gather: -o " + out_dir + " is a file, not a folder");
  if (!in_place && (run_marker_hash(out_dir) || fs::exists(fs::path(out_dir) / "points")))
    throw schema::InputError("gather: -o " + out_dir + " holds a run of its own; merge into a folder of its own");
  // A folder of gathered tables holds no points: gathered again (say into itself) it would
  // replace its tables with empty ones.
  if (std::none_of(inputs.begin(), inputs.end(), [](const fs::path& d) { return has_finished_point(d.string()); }))
    throw schema::InputError("gather: no finished sweep point in these folders (points/NNNN/summary.json); "
                             "nothing written");
  const SweepCount count = summarise_sweep(dirs, out_dir);
  if (!in_place) copy_run_case(dirs.front(), out_dir);  // the merge says what it summarises
  // A missing shard is not an error (a merge of what has finished), but it is said.
  if (count.finished < count.total)
    std::cerr << "gather: " << count.total - count.finished << " of the sweep's " << count.total
              << " points are not finished in these folders\n";
  if (!quiet) std::cerr << "gathered " << count.finished << " of " << count.total << " points into " << out_dir << "\n";
  std::cout << "sweep summary: " << out_dir << "/sweep.csv\n";
  return 0;
}

}  // namespace granmix
