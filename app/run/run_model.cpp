// The model stage (see stages.hpp): the model on its own thread beside the DEM or the comparison,
// or deferred and run in turn.
#include <omp.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "app/report/module_report.hpp"
#include "app/run/stages.hpp"
#include "interface/work_precision.hpp"

namespace granmix::run_detail {

namespace {

// With OMP_PROC_BIND set, OpenMP pins the main thread to its first place, and a thread it starts
// inherits that pin: a model thread beside the DEM or the comparison would share their core (the
// Fig. 1a model took 36 s beside the DEM instead of 18, and the DEM ran at half its one-thread
// rate). It moves to the last place, which a team lent one thread fewer leaves free.
void leave_first_place() {
  if (omp_get_proc_bind() == omp_proc_bind_false) return;
  const int places = omp_get_num_places();
  if (places < 2) return;
  std::vector<int> ids(static_cast<std::size_t>(omp_get_place_num_procs(places - 1)));
  omp_get_place_proc_ids(places - 1, ids.data());
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int id : ids)
    if (id >= 0 && id < CPU_SETSIZE) CPU_SET(id, &set);
  if (CPU_COUNT(&set) > 0)
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);  // a hint: errors ignored
}

// Clears `running` when the model's run ends, also by an exception: the DEM takes its thread back.
struct ModelEnded {
  ModelBeside& state;
  ~ModelEnded() { state.running = false; }
};

}  // namespace

ModelStage::ModelStage(const CaseSpec& spec, const RunOptions& opt, std::string folder, bool beside)
    : spec_(spec), opt_(opt), folder_(std::move(folder)), beside_(beside) {}

void ModelStage::start(const ModelParams& params, bool dem_running) {
  params_ = params;
  state_.dem_running = dem_running;
  dir_ = module_folder(folder_, "model");
  mo_.out_dir = dir_;
  progress_ = std::make_unique<Progress>("model " + spec_.name, opt_.quiet);
  mo_.on_progress = [p = progress_.get(), st = &state_](double t, double t_end) {
    st->percent = t_end > 0 ? static_cast<int>(100 * std::min(1.0, t / t_end)) : 100;
    // During the DEM its progress line shows the model's (two lines in place would fight).
    if (!st->dem_running) p->update(t, t_end, 0.0, "");
  };
  mo_.should_stop = [st = &state_] { return st->stop.load(); };
  // A seed of a sweep whose model another seed has run already: copied, not run.
  shared_ = shared_model_folder(spec_, opt_.sweep_point, folder_);
  const auto t0 = std::chrono::steady_clock::now();
  if (!shared_.empty() && take_shared_model(shared_, dir_, taken_)) {
    copied_s_ = seconds_since(t0);
    return;
  }
  state_.running = beside_;
  const auto body = [this, own_thread = beside_] {
    const ModelEnded ended{state_};
    if (own_thread) leave_first_place();  // (deferred, it runs on the main thread)
    const auto t0 = std::chrono::steady_clock::now();
    ModelResult r = run_model(params_, mo_);
    return std::make_pair(std::move(r), seconds_since(t0));
  };
  run_ = std::async(beside_ ? std::launch::async : std::launch::deferred, body);
}

void ModelStage::finish(RunRecord& rec) {
  if (copied_s_ >= 0) {  // another seed's run, copied
    progress_->done();
    rec.wall["model"] = copied_s_;
    rec.results["model"] = taken_.results;
    if (rec.results["model"].contains("wall_s")) rec.results["model"]["wall_s"] = copied_s_;  // this copy's
    rec.report.figures.insert(rec.report.figures.end(), taken_.figures.begin(), taken_.figures.end());
    rec.summary["model_shared_from"] = std::filesystem::path(shared_).filename().string();
    return;
  }
  auto [r, seconds] = run_.get();  // runs it here when not beside; rethrows its error
  progress_->done();
  rec.wall["model"] = seconds;
  rec.results["model"] = model_summary(r);
  const std::size_t first_figure = rec.report.figures.size();
  model_pictures(params_, r, rec.report, "model", "model");
  if (!shared_.empty() && r.completed)
    offer_shared_model(shared_, dir_,
                       {rec.results["model"], {rec.report.figures.begin() + first_figure, rec.report.figures.end()}});
  if (!r.completed) std::cerr << "granmix: model stopped early: " << r.stop_reason << "\n";
  if (!params_.wp_methods.empty()) {
    const auto tw = std::chrono::steady_clock::now();
    const auto rows = work_precision(params_, params_.wp_methods, params_.wp_rtols);
    write_work_precision_csv(rows, dir_ + "/work_precision.csv");
    const nlohmann::json wp = model_work_precision_report(rows, rec.report);
    rec.wall["model_work_precision"] = seconds_since(tw);
    rec.results["model_work_precision"]["runs"] = rows.size();
    rec.summary["work_precision"] = wp;
  }
}

}  // namespace granmix::run_detail
