#include "app/report/report.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/schema/schema.hpp"
#include "common/atomic_file.hpp"

namespace granmix {

namespace fs = std::filesystem;

namespace {

const char* kMarker = ".granmix-run";  // holds the case hash of the run in this folder

bool folder_is_empty(const fs::path& p) {
  return fs::is_directory(p) && fs::directory_iterator(p) == fs::directory_iterator();
}

std::string read_marker(const fs::path& dir) {
  std::ifstream in(dir / kMarker);
  std::string s;
  std::getline(in, s);
  return s;
}

std::string hash_text(std::uint64_t h) {
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

void check_writable(const fs::path& dir) {
  const fs::path probe = dir / ".granmix-write-test";
  std::ofstream out(probe);
  if (!out) throw schema::InputError(dir.string() + ": output folder is not writable");
  out.close();
  fs::remove(probe);
}

}  // namespace

namespace {
ReportFolder prepare_report_folder_unchecked(const std::string& case_name, const FolderOptions& options,
                                             const std::string& resolved_case_text, std::uint64_t case_hash);
}

ReportFolder prepare_report_folder(const std::string& case_name, const FolderOptions& options,
                                   const std::string& resolved_case_text, std::uint64_t case_hash) {
  try {
    return prepare_report_folder_unchecked(case_name, options, resolved_case_text, case_hash);
  } catch (const fs::filesystem_error& e) {  // e.g. a name too long: the -o folder is bad input
    throw schema::InputError(std::string("output folder: ") + e.what());
  }
}

namespace {
ReportFolder prepare_report_folder_unchecked(const std::string& case_name, const FolderOptions& options,
                                             const std::string& resolved_case_text, std::uint64_t case_hash) {
  ReportFolder result;
  fs::path dir;
  std::error_code ec;
  if (!options.out_dir.empty()) {
    dir = options.out_dir;
  } else {
    // runs/<name>, runs/<name>-2, ...: a new run never lands in an earlier run's folder; with
    // --resume the newest one is continued.
    const fs::path root = options.runs_root;
    fs::path last;
    for (int n = 1;; ++n) {
      fs::path cand = root / (n == 1 ? case_name : case_name + "-" + std::to_string(n));
      if (!fs::exists(cand) || folder_is_empty(cand)) {
        dir = (options.resume && !last.empty()) ? last : cand;
        break;
      }
      last = cand;
    }
  }
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw schema::InputError(dir.string() + ": output path exists and is not a folder");
  const bool had_content = fs::exists(dir) && !folder_is_empty(dir);
  if (had_content) {
    const std::string marker = read_marker(dir);
    if (options.resume) {
      if (marker.empty())
        throw schema::InputError(dir.string() + ": --resume: the folder holds no granmix run to resume");
      if (marker != hash_text(case_hash))
        throw schema::InputError(dir.string() +
                                 ": --resume: the folder holds a run of another case "
                                 "(or of this case with other parameters); refusing to mix them");
      if (fs::exists(dir / "summary.json"))
        throw schema::InputError(dir.string() +
                                 ": --resume: that run already finished (summary.json exists)");
      result.resuming = true;
    } else if (options.force) {
      if (marker.empty())
        throw schema::InputError(dir.string() +
                                 ": --force: the folder holds files that are not a granmix run; "
                                 "refusing to delete them");
      for (const char* name : {"summary.json", "report.md", "case.toml", "dem", "model", "analysis",
                               "compare", "points", "sweep"})
        fs::remove_all(dir / name, ec);
    } else {
      throw schema::InputError(dir.string() + ": output folder already holds " +
                               (marker.empty() ? std::string("other files") : std::string("another run")) +
                               "; use --resume to continue it, --force to replace it, or another -o");
    }
  }
  fs::create_directories(dir, ec);
  if (ec) throw schema::InputError(dir.string() + ": cannot create the output folder: " + ec.message());
  check_writable(dir);
  if (!result.resuming) {
    write_file_atomic((dir / "case.toml").string(), resolved_case_text);
    write_file_atomic((dir / kMarker).string(), hash_text(case_hash) + "\n");
  }
  result.path = dir.string();
  return result;
}
}  // namespace

std::optional<std::uint64_t> run_marker_hash(const std::string& folder) {
  const std::string text = read_marker(folder);
  if (text.empty() || text.find_first_not_of("0123456789abcdef") != std::string::npos || text.size() > 16)
    return std::nullopt;
  return std::stoull(text, nullptr, 16);
}

void copy_run_case(const std::string& from, const std::string& to) {
  write_file_atomic((fs::path(to) / "case.toml").string(), read_file_text((fs::path(from) / "case.toml").string()));
}

std::string module_folder(const std::string& folder, const std::string& name) {
  const fs::path p = fs::path(folder) / name;
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw IoError("cannot create " + p.string() + ": " + ec.message());
  return p.string();
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

void write_summary(const std::string& folder, const nlohmann::json& summary) {
  write_file_atomic((fs::path(folder) / "summary.json").string(), summary.dump(2) + "\n");
}

namespace {
// The unit of a result, from the last part of its key (cgs, as everywhere in granmix).
std::string unit_of(const std::string& key) {
  const std::string last = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  auto ends = [&](const std::string& suffix) {
    return last.size() >= suffix.size() &&
           last.compare(last.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  auto is = [&](std::initializer_list<const char*> names) {
    for (const char* n : names)
      if (last == n) return true;
    return false;
  };
  if (ends("_cm") || is({"delta", "delta_err", "noise_floor", "dominant_wavelength", "lambda", "lambda_peak",
                         "lambda_mean", "lambda_err", "lambda_frames_err", "lambda_moment", "displacement_rms"}))
    return "cm";
  if (is({"c", "c_err", "c_abs", "c_floor", "c_growth", "c_growth_err", "U_rms"})) return "cm/s";
  if (is({"k", "k_err", "dominant_k"})) return "1/cm";
  if (is({"growth_rate", "growth_rate_err", "sigma", "sigma_err", "dominant_sigma", "dominant_sigma_err"}))
    return "1/s";
  if (is({"window", "t_begin", "t_end", "t0", "t1", "wall_s"})) return "s";
  if (is({"delta_v_max"})) return "cm/s";
  if (is({"final_amplitude", "final_mode_amplitude", "final_length"})) return "cm";
  if (is({"particle_steps_per_s"})) return "1/s";
  if (is({"drift_slope", "drift_slope_err"})) return "1/s";
  if (is({"displacement_in_diameters", "blocked_displacement"})) return "D";
  return "";
}

// A spread over sweep points ({n, mean, std, min, max[, mean_err, seed_std]}) as one row: "mean ±
// std unit (min … max, n = N)" and, where the points quote errors, "; quoted error E (spread over
// seeds S / quoted R)" (without seeds to compare, the quoted error alone);
// a flag's ({n, true}): "true at T of N points".
bool spread_line(std::ostringstream& md, const std::string& key, const nlohmann::json& v) {
  if (v.is_object() && v.size() == 2 && v.contains("n") && v.contains("true") && v["n"].is_number() &&
      v["true"].is_number()) {
    md << "| " << key << " | true at " << v["true"].get<int>() << " of " << v["n"].get<int>()
       << " points |\n";
    return true;
  }
  if (!v.is_object() || !v.contains("n") || !v.contains("mean") || !v.contains("min") || !v.contains("max"))
    return false;
  if (!v["n"].is_number() || !v["mean"].is_number() || !v["min"].is_number() || !v["max"].is_number())
    return false;
  char buf[240];
  const std::string unit = unit_of(key);
  const std::string u = unit.empty() ? "" : " " + unit;
  const double std_dev = v.contains("std") && v["std"].is_number() ? v["std"].get<double>() : -1;
  if (std_dev >= 0)
    std::snprintf(buf, sizeof buf, "%.4g ± %.2g%s (%.4g … %.4g, n = %d)", v["mean"].get<double>(), std_dev,
                  u.c_str(), v["min"].get<double>(), v["max"].get<double>(), v["n"].get<int>());
  else
    std::snprintf(buf, sizeof buf, "%.4g%s (n = %d)", v["mean"].get<double>(), u.c_str(), v["n"].get<int>());
  md << "| " << key << " | " << buf;
  if (v.contains("mean_err") && v["mean_err"].is_number() && v["mean_err"].get<double>() > 0) {
    const double e = v["mean_err"].get<double>();
    // Against the spread between seeds (seed_std), not over points of different parameters.
    const double seed_std = v.contains("seed_std") && v["seed_std"].is_number() ? v["seed_std"].get<double>() : -1;
    if (seed_std >= 0)
      std::snprintf(buf, sizeof buf, "; quoted error %.2g%s (spread over seeds %.2g / quoted %.2f)", e, u.c_str(),
                    seed_std, seed_std / e);
    else
      std::snprintf(buf, sizeof buf, "; quoted error %.2g%s", e, u.c_str());
    md << buf;
  }
  md << " |\n";
  return true;
}

// A value for a person: numbers to 4 significant digits with the key's unit, null as "not
// measured", arrays of numbers element-wise.
std::string value_text(const std::string& key, const nlohmann::json& v) {
  const std::string unit = unit_of(key);
  auto number = [](double x) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.4g", x);
    return std::string(buf);
  };
  if (v.is_null()) return "not measured";
  if (v.is_number_float()) return number(v.get<double>()) + (unit.empty() ? "" : " " + unit);
  if (v.is_number()) return v.dump() + (unit.empty() ? "" : " " + unit);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array() && !v.empty() && v.size() <= 8) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_number()) return v.dump();
      out += (i ? ", " : "") + number(v[i].get<double>());
    }
    return out + "]" + (unit.empty() ? "" : " " + unit);
  }
  return v.dump();
}

void headline_lines(std::ostringstream& md, const nlohmann::json& j, const std::string& prefix, int depth) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (spread_line(md, key, *it)) continue;
    if (it->is_object() && depth < 3) {
      headline_lines(md, *it, key, depth + 1);
    } else if (it->is_primitive() || (it->is_array() && it->size() <= 8)) {
      md << "| " << key << " | " << value_text(key, *it) << " |\n";
    }
  }
}
}  // namespace

void write_report_md(const std::string& folder, const std::string& title, const nlohmann::json& summary,
                     const std::vector<Figure>& figures) {
  std::ostringstream md;
  md << "# " << title << "\n\n";
  if (summary.contains("modules")) {
    md << "Modules run: ";
    bool first = true;
    for (const auto& m : summary["modules"]) {
      md << (first ? "" : ", ") << m.get<std::string>();
      first = false;
    }
    md << ".\n\n";
  }
  if (summary.contains("results") && summary["results"].is_object()) {
    md << "## Results\n\n";
    // One table per module, numbers to 4 significant digits with their units.
    for (auto it = summary["results"].begin(); it != summary["results"].end(); ++it) {
      md << "### " << it.key() << "\n\n| quantity | value |\n|---|---|\n";
      if (it->is_object())
        headline_lines(md, *it, it.key(), 1);
      else
        md << "| " << it.key() << " | " << value_text(it.key(), *it) << " |\n";
      md << "\n";
    }
  }
  if (!figures.empty()) {
    md << "## Figures\n\n";
    for (const auto& f : figures)
      md << "![" << f.caption << "](" << f.file << ")\n\n*" << f.caption << "*\n\n";
  }
  md << "Parameters: `case.toml` (resolved). Data: the CSV files in each module folder; "
        "`summary.json` for machine reading.\n";
  write_file_atomic((fs::path(folder) / "report.md").string(), md.str());
}

}  // namespace granmix
