// The runner's stages, called in order by run_case (runner.cpp): the DEM and its work-precision
// ladder (run_dem.cpp), the model on its own thread or in turn (run_model.cpp), and what each
// stage records for summary.json and report.md.
#pragma once
#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "app/report/report.hpp"
#include "app/run/model_share.hpp"
#include "app/run/progress.hpp"
#include "app/run/runner.hpp"
#include "app/schema/case_spec.hpp"
#include "interface/model_run.hpp"
#include "particles/configuration.hpp"

namespace granmix::run_detail {

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A TOML node as JSON (summary.json's `parameters`); non-finite numbers become null.
nlohmann::json toml_to_json(const toml::node& n);

// What a run records as its modules run: summary.json's parts and report.md's figures.
struct RunRecord {
  nlohmann::json summary;
  nlohmann::json modules = nlohmann::json::array(), wall = nlohmann::json::object(),
                 results = nlohmann::json::object();
  Report report;
};

struct DemOutcome {
  bool ran = false, interrupted = false;
  std::string dir;
  std::vector<Configuration> frames;
};

// A model run on its own thread during the DEM (it does not read the DEM's Δv): the DEM lends it
// one of its threads until it ends (the trajectory does not depend on the team size), and the
// DEM's progress line shows how far it is.
struct ModelBeside {
  std::atomic<bool> running{false};
  std::atomic<bool> stop{false};         // the run is ending (an error, an interrupted DEM)
  std::atomic<int> percent{0};           // of the model's simulated time
  std::atomic<bool> dem_running{false};  // the DEM's progress line shows the model's meanwhile
};

// Runs [dem] into <folder>/dem (its pictures and results into rec); `model` is the model running
// beside it, or null.
DemOutcome run_dem_module(const CaseSpec& spec, const RunOptions& opt, bool resuming, RunRecord& rec,
                          ModelBeside* model);
// The frames of the stored run that [analysis] or [compare] read when the case has no [dem].
DemOutcome stored_dem(const CaseSpec& spec);
// Runs [dem_work_precision]: its CSV in <folder>/dem, its figure and summary rows into rec.
void run_dem_work_precision(const CaseSpec& spec, const RunOptions& opt, const AnalysisParams& aparams,
                            const std::string& folder, RunRecord& rec);

// The model module: start() runs it on its own thread (beside) or defers it to finish(), which
// collects the result, its pictures and its work-precision runs. Leaving early (an exception, an
// interrupted DEM's return) stops a model running beside, so that the destructor does not wait
// for a whole model run.
class ModelStage {
 public:
  ModelStage(const CaseSpec& spec, const RunOptions& opt, std::string folder, bool beside);
  ModelStage(const ModelStage&) = delete;
  ModelStage& operator=(const ModelStage&) = delete;
  ~ModelStage() { state_.stop = true; }
  // dem_running: the DEM runs meanwhile and its progress line shows the model's.
  void start(const ModelParams& params, bool dem_running);
  void finish(RunRecord& rec);
  ModelBeside& state() { return state_; }
  // The model's parameters as started (defaults when the case has no [model]).
  const ModelParams& params() const { return params_; }

 private:
  const CaseSpec& spec_;
  const RunOptions& opt_;
  std::string folder_;
  bool beside_;
  ModelParams params_;
  std::string dir_;
  ModelRunOptions mo_;
  std::unique_ptr<Progress> progress_;
  ModelBeside state_;
  std::string shared_;  // the sweep's shared copy of this model (model_share.hpp), or ""
  SharedModel taken_;   // what was copied from it, when copied_s_ >= 0 (the copy's seconds)
  double copied_s_ = -1;
  // The result and its wall seconds. Declared after what the model's thread reads, so that
  // leaving by an exception waits for that thread (the future's destructor) before those go.
  std::future<std::pair<ModelResult, double>> run_;
};

}  // namespace granmix::run_detail
