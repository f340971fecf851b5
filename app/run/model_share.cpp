// The model shared by a sweep's seeds (see model_share.hpp).
#include "app/run/model_share.hpp"

#include <unistd.h>

#include <filesystem>
#include <sstream>

#include "app/cli/version.hpp"
#include "common/atomic_file.hpp"

namespace granmix::run_detail {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
const char* kRecord = "shared_model.json";
}  // namespace

std::string shared_model_folder(const CaseSpec& spec, bool sweep_point, const std::string& point_folder) {
  if (!sweep_point || !spec.model || spec.model->shear_from_dem || !spec.model->wp_methods.empty()) return "";
  const fs::path points = fs::path(point_folder).parent_path();
  if (points.filename() != "points") return "";
  toml::table key = spec.doc;
  key.erase("seed");
  std::ostringstream doc;
  doc << key;
  std::string text = doc.str() + "\n" + version_string() + " " + git_commit();
  if (!spec.model->init_file.empty()) text += "\n" + read_file_text(spec.model->init_file);
  std::ostringstream name;
  name << "model-" << std::hex << fnv1a64(text);
  return (points / name.str()).string();
}

bool take_shared_model(const std::string& shared, const std::string& model_dir, SharedModel& out) {
  std::error_code ec;
  const fs::path record = fs::path(shared) / kRecord;
  if (!fs::is_regular_file(record, ec)) return false;
  try {
    const json r = json::parse(read_file_text(record.string()));
    SharedModel got;
    got.results = r.at("results");
    for (const auto& f : r.at("figures")) got.figures.push_back({f.at("file"), f.at("caption")});
    for (const auto& e : fs::directory_iterator(shared))
      if (e.is_regular_file() && e.path().filename() != kRecord)
        fs::copy_file(e.path(), fs::path(model_dir) / e.path().filename(), fs::copy_options::overwrite_existing);
    out = std::move(got);
    return true;
  } catch (const std::exception&) {
    return false;  // a damaged copy: the point runs its own model
  }
}

void offer_shared_model(const std::string& shared, const std::string& model_dir, const SharedModel& record) {
  std::error_code ec;
  if (fs::exists(shared, ec)) return;
  // Built beside, then renamed into place: a point never sees half a copy.
  const fs::path part = shared + ".part-" + std::to_string(::getpid());
  fs::remove_all(part, ec);
  fs::create_directories(part, ec);
  if (ec) return;
  try {
    for (const auto& e : fs::directory_iterator(model_dir))
      if (e.is_regular_file()) fs::copy_file(e.path(), part / e.path().filename());
    json figures = json::array();
    for (const auto& f : record.figures) figures.push_back({{"file", f.file}, {"caption", f.caption}});
    write_file_atomic((part / kRecord).string(), json{{"results", record.results}, {"figures", figures}}.dump(1));
    fs::rename(part, shared, ec);  // fails if another point's copy landed first: keep that one
  } catch (const std::exception&) {
  }
  fs::remove_all(part, ec);
}

}  // namespace granmix::run_detail
