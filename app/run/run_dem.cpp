// The DEM stage and its work-precision ladder (see stages.hpp).
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "app/report/module_report.hpp"
#include "app/report/pictures.hpp"
#include "app/run/dem_work_precision.hpp"
#include "app/run/stages.hpp"
#include "app/run/thread_share.hpp"
#include "common/atomic_file.hpp"
#include "common/csv_line.hpp"
#include "particles/dem_params.hpp"
#include "particles/dem_run.hpp"
#include "particles/frames_io.hpp"

namespace granmix::run_detail {

namespace fs = std::filesystem;

DemOutcome run_dem_module(const CaseSpec& spec, const RunOptions& opt, bool resuming, RunRecord& rec,
                          ModelBeside* model) {
  Report& report = rec.report;
  DemOutcome out;
  out.dir = module_folder(report.folder, "dem");
  DemParams p = *spec.dem;
  if (opt.threads > 0) p.threads = opt.threads;
  SnapshotStyle style;
  style.heavy_species = spec.analysis ? spec.analysis->heavy_species : 0;
  style.strips = p.tray.Lx > 100 ? 4 : (p.tray.Lx > 40 ? 2 : 1);
  DemRunOptions o;
  o.out_dir = out.dir;
  // A run stopped before its first checkpoint (SIGKILL, a lost node) has nothing to continue
  // from and nothing kept (its frames are still .part files): its DEM starts again from t = 0.
  o.resume = resuming && fs::exists(out.dir + "/checkpoint.bin");
  if (resuming && !o.resume && !opt.quiet)
    std::cerr << "granmix: " << out.dir << " has no checkpoint yet; the DEM starts again from t = 0\n";
  o.case_hash = spec.hash;
  Progress progress("dem " + spec.name, opt.quiet);
  o.on_progress = [&](double t, double t_end, double rate) {
    const std::string note =
        model && model->running ? "  (model beside: " + std::to_string(model->percent) + " %)" : "";
    progress.update(t, t_end, rate, "steps/s", note);
  };
  if (model) {
    const int threads = resolved_threads(p);
    o.threads_now = [model, threads] { return model->running ? threads - 1 : 0; };
  } else if (!opt.thread_share.empty()) {  // a sweep point: the share the sweep gives it now
    const int threads = resolved_threads(p);
    o.threads_now = [file = opt.thread_share, threads] {
      const int share = read_thread_share(file, threads);
      return share >= threads ? 0 : share;
    };
    o.choose_team = true;  // the freed cores may be taken by other work meanwhile
  }
  o.on_snapshot = [&](const Configuration& c) {
    const std::string rel = "dem/snapshot_t" + time_label(c.time) + ".png";
    style.title = spec.name + ", DEM, t = " + time_label(c.time) + " s";
    write_configuration_png(c, style, report.path(rel));
  };
  const auto t0 = std::chrono::steady_clock::now();
  const DemRunResult r = run_dem(p, o);
  // Past the DEM nothing needs a checkpoint: Ctrl-C and SIGTERM stop the program at once again
  // (outputs are written atomically, and summary.json is absent until the end).
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
  progress.done();
  rec.wall["dem"] = seconds_since(t0);
  if (r.interrupted) {
    out.interrupted = true;
    return out;
  }
  out.ran = true;
  for (double t : p.snapshots) {
    const std::string rel = "dem/snapshot_t" + time_label(t) + ".png";
    if (fs::exists(report.path(rel)))
      report.add(rel, "DEM snapshot at t = " + time_label(t) +
                          " s (heavy grains red, light blue; the tray cut into " +
                          std::to_string(style.strips) + " strips)");
  }
  // Series plot: the bulk relative velocity that drives the model.
  const auto series = read_csv_columns(out.dir + "/series.csv");
  if (series.count("t") && series.count("delta_v")) dem_velocity_plot(p, series, report);
  // Species in the case's order: the analysis indexes them so (heavy, gr_species).
  out.frames = read_xyz_frames(out.dir + "/frames.xyz", spec.species_names);
  nlohmann::json& d = rec.results["dem"];
  d["grains"] = r.particles;
  d["steps"] = r.total_steps;  // a resumed run's too: the summary reads as an uninterrupted run's
  d["execution"] = {{"pair_kernel", to_string(p.execution.pair_kernel)},
                    {"time_skewed_blocks", to_string(p.execution.skew)},
                    {"skew_shape", to_string(p.execution.skew_shape)},
                    {"extra_refilters", p.execution.extra_refilters},
                    {"kernels", r.kernels}};
  d["wall_s"] = r.wall_s;
  d["particle_steps_per_s"] =
      finite_or_null(r.wall_s > 0 ? static_cast<double>(r.steps) * r.particles / r.wall_s : std::nan(""));
  d["frames"] = out.frames.size();
  if (model) d["model_beside_s"] = r.lent_s;  // wall seconds on one thread fewer, lent to the model
  d["threads_max"] = r.threads_max;            // (a sweep point's share grows when cores free up)
  if (series.count("delta_v")) {
    double m = 0;
    for (double v : series.at("delta_v"))
      if (std::isfinite(v)) m = std::max(m, std::fabs(v));
    d["delta_v_max"] = m;
  }
  return out;
}

DemOutcome stored_dem(const CaseSpec& spec) {
  DemOutcome dem;
  std::string stored = spec.analysis_dem_run;
  if (stored.empty() && spec.compare) stored = spec.compare->dem_run;
  if (!stored.empty()) {
    dem.dir = (fs::path(stored) / "dem").string();
    dem.frames = read_xyz_frames(dem.dir + "/frames.xyz", spec.species_names);
  }
  return dem;
}

void run_dem_work_precision(const CaseSpec& spec, const RunOptions& opt, const AnalysisParams& aparams,
                            const std::string& folder, RunRecord& rec) {
  rec.modules.push_back("dem_work_precision");
  const auto t0 = std::chrono::steady_clock::now();
  if (!opt.quiet) std::cerr << "dem work-precision: " << spec.dem_work_precision->dts.size() + 1 << " runs\n";
  const auto rows = dem_work_precision(*spec.dem, *spec.dem_work_precision, aparams);
  const std::string dir = module_folder(folder, "dem");
  write_file_atomic(dir + "/work_precision.csv", dem_work_precision_csv(rows, *spec.dem));
  rec.summary["dem_work_precision"] = dem_work_precision_report(rows, rec.report);
  rec.results["dem_work_precision"]["rungs"] = rows.size() - 1;
  rec.wall["dem_work_precision"] = seconds_since(t0);
}

}  // namespace granmix::run_detail
