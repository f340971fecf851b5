// The report folder of a run: choosing it (runs/<case>/, numbered when taken, or -o DIR), guarding
// it (never overwrite another run without --force, resume only the same case), and writing the
// run's summary.json (last: its presence means the run finished) and report.md.
#pragma once
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "particles/hash.hpp"  // fnv1a64

namespace granmix {

struct FolderOptions {
  std::string out_dir;  // -o; empty: runs/<case name>[-N]
  std::string runs_root = "runs";
  bool resume = false;  // continue the run in the folder
  bool force = false;   // replace an earlier granmix run in the folder
};

struct ReportFolder {
  std::string path;
  bool resuming = false;  // an earlier, unfinished run of the same case is continued
};

// Picks and prepares the folder; writes case.toml (the resolved case) and the run marker.
// Throws schema::InputError when the folder cannot be used (unwritable, another run, other case).
ReportFolder prepare_report_folder(const std::string& case_name, const FolderOptions& options,
                                   const std::string& resolved_case_text, std::uint64_t case_hash);

// The case hash a run folder was made with (its run marker, as prepare_report_folder wrote it);
// none where the folder has no readable marker.
std::optional<std::uint64_t> run_marker_hash(const std::string& folder);

// Writes into `to` the case.toml of the run folder `from` (so that a folder of gathered tables
// says what it summarises; not the run marker, so that it is no run to resume). Throws IoError.
void copy_run_case(const std::string& from, const std::string& to);

// Creates <folder>/<name>/ and returns its path.
std::string module_folder(const std::string& folder, const std::string& name);

struct Figure {
  std::string file;     // relative to the report folder, e.g. "dem/snapshot_t10.png"
  std::string caption;  // one line
};

// The report's folder and its figures in the order the modules add them.
struct Report {
  std::string folder;
  std::vector<Figure> figures;
  void add(const std::string& rel, const std::string& caption) { figures.push_back({rel, caption}); }
  std::string path(const std::string& rel) const { return (std::filesystem::path(folder) / rel).string(); }
};

// report.md: title, headline results (from the summary) and every figure with its caption.
void write_report_md(const std::string& folder, const std::string& title, const nlohmann::json& summary,
                     const std::vector<Figure>& figures);

// summary.json, atomically. Non-finite numbers must not reach here (they are written as null).
void write_summary(const std::string& folder, const nlohmann::json& summary);

// A JSON number, or null for NaN/Inf: no result file ever holds NaN.
nlohmann::json finite_or_null(double v);

}  // namespace granmix
