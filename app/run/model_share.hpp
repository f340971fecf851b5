// The [model] run shared by the points of a sweep that differ only in their seed. The model never
// reads the seed (nor, with a prescribed shear, the DEM), so those points would run the same model
// to the same bytes: Fig. 1a's growth-phase ensemble spent 15 of each seed's 26 s in it at
// t_c,min/20. The first point to finish its model leaves a copy in points/model-<key>/ (key: the
// case without its seed, the model's init file and the program's version); later points copy it
// instead of running it. Points finishing together both run it; the first copy to land is kept.
// A sweep clears the copies when it starts (run_sweep), so a resumed one runs its model afresh.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/report/report.hpp"
#include "app/schema/case_spec.hpp"

namespace granmix::run_detail {

// The shared copy's folder for this point (its report folder point_folder, in a sweep's points/),
// or "" when its model cannot be shared (not a sweep point, a shear read from the DEM, a
// work-precision ladder).
std::string shared_model_folder(const CaseSpec& spec, bool sweep_point, const std::string& point_folder);

// What a point takes from the shared copy besides the model folder's files.
struct SharedModel {
  nlohmann::json results;        // summary.json's results.model
  std::vector<Figure> figures;   // the model's figures, relative to the report folder
};

// Copies the shared model's files into model_dir and returns its record; false (nothing copied)
// when there is no finished copy.
bool take_shared_model(const std::string& shared, const std::string& model_dir, SharedModel& out);

// Leaves a copy of model_dir with its record as `shared`, unless one is there already. Errors are
// swallowed: sharing only saves time.
void offer_shared_model(const std::string& shared, const std::string& model_dir, const SharedModel& record);

}  // namespace granmix::run_detail
