// Report folder rules and atomic writes.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "app/report/report.hpp"
#include "app/schema/schema.hpp"
#include "common/atomic_file.hpp"
#include "program.hpp"

namespace fs = std::filesystem;
using namespace granmix;

using granmix::test::ScratchDir;
using granmix::test::slurp;

TEST_CASE("an atomic file is invisible until committed and removed if abandoned") {
  const ScratchDir dir("report-atomic");
  const fs::path target = dir / "series.csv";
  {
    AtomicFile f(target.string());
    f << "t,dv\n0,1\n";
    CHECK_FALSE(fs::exists(target));           // not yet committed
    CHECK(fs::exists(dir / "series.csv.part"));
  }  // abandoned: as if the run was interrupted
  CHECK_FALSE(fs::exists(target));
  CHECK_FALSE(fs::exists(dir / "series.csv.part"));
  write_file_atomic(target.string(), "old\n");
  {
    AtomicFile f(target.string());
    f << "new, never committed\n";
  }
  CHECK(slurp(target) == "old\n");  // an interrupted rewrite leaves the complete old file
  write_file_atomic(target.string(), "new\n");
  CHECK(slurp(target) == "new\n");
}

TEST_CASE("runs without -o get numbered folders and never overwrite an earlier run") {
  const ScratchDir root("report-numbering");
  FolderOptions o;
  o.runs_root = root.string();
  const auto a = prepare_report_folder("scene", o, "name = 'scene'\n", 42);
  write_summary(a.path, nlohmann::json{{"done", true}});
  const auto b = prepare_report_folder("scene", o, "name = 'scene'\n", 42);
  CHECK(fs::path(a.path).filename() == "scene");
  CHECK(fs::path(b.path).filename() == "scene-2");
  CHECK(fs::exists(fs::path(a.path) / "summary.json"));
}

TEST_CASE("an -o folder holding another run needs resume or force, and resume checks the case") {
  const ScratchDir root("report-guard");
  FolderOptions o;
  o.out_dir = (root / "run").string();
  prepare_report_folder("scene", o, "a = 1\n", 1);
  write_file_atomic((root / "run" / "keep.csv").string(), "x\n");
  CHECK_THROWS_AS(prepare_report_folder("scene", o, "a = 1\n", 1), schema::InputError);
  CHECK(slurp(root / "run" / "keep.csv") == "x\n");  // nothing touched by the refusal
  o.resume = true;
  CHECK_THROWS_AS(prepare_report_folder("scene", o, "a = 2\n", 2), schema::InputError);  // other case
  const auto r = prepare_report_folder("scene", o, "a = 1\n", 1);
  CHECK(r.resuming);
  o.resume = false;
  o.force = true;
  write_file_atomic((root / "run" / "summary.json").string(), "{}\n");
  const auto f = prepare_report_folder("scene", o, "a = 1\n", 1);
  CHECK_FALSE(f.resuming);
  CHECK_FALSE(fs::exists(root / "run" / "summary.json"));  // the earlier run's results are gone
}

TEST_CASE("force refuses to delete a folder that is not a granmix run") {
  const ScratchDir root("report-foreign");
  write_file_atomic((root / "thesis.tex").string(), "precious\n");
  FolderOptions o;
  o.out_dir = root.string();
  o.force = true;
  CHECK_THROWS_AS(prepare_report_folder("scene", o, "a = 1\n", 1), schema::InputError);
  CHECK(slurp(root / "thesis.tex") == "precious\n");
}

TEST_CASE("summary numbers are never NaN") {
  CHECK(finite_or_null(std::nan("")).is_null());
  CHECK(finite_or_null(1.0 / 0.0).is_null());
  CHECK(finite_or_null(2.5).get<double>() == 2.5);
}

TEST_CASE("report.md shows a spread over sweep points as one row, and other results as they are") {
  const ScratchDir dir("report-spread");
  nlohmann::json summary;
  summary["modules"] = {"sweep"};
  summary["results"]["sweep"]["points"] = 8;
  summary["results"]["sweep"]["spread"]["compare.fit.c"] = {{"n", 8},       {"mean", 0.794}, {"std", 0.143},
                                                            {"min", 0.661}, {"max", 1.09},   {"mean_err", 0.05},
                                                            {"seed_std", 0.143}};
  // A sweep over a parameter: the spread over its points is not the seeds', so no ratio.
  summary["results"]["sweep"]["spread"]["analysis.lambda"] = {{"n", 6}, {"mean", 30.0}, {"std", 9.0}, {"min", 20.0},
                                                              {"max", 40.0}, {"mean_err", 1.5}};
  summary["results"]["sweep"]["spread"]["analysis.growth_rate"] = {{"n", 1}, {"mean", 0.4}, {"std", nullptr},
                                                                   {"min", 0.4}, {"max", 0.4}};
  summary["results"]["sweep"]["spread"]["compare.mode_at_cap"] = {{"n", 8}, {"true", 1}};
  write_report_md(dir.string(), "t", summary, {});
  const std::string md = slurp(dir / "report.md");
  CHECK(md.find("| sweep.points | 8 |") != std::string::npos);
  CHECK(md.find("| sweep.spread.compare.mode_at_cap | true at 1 of 8 points |") != std::string::npos);
  // With the unit of the key, and the errors the points quote set beside the spread.
  CHECK(md.find("| sweep.spread.compare.fit.c | 0.794 ± 0.14 cm/s (0.661 … 1.09, n = 8); quoted error 0.05 cm/s "
                "(spread over seeds 0.14 / quoted 2.86) |") != std::string::npos);
  CHECK(md.find("| sweep.spread.analysis.lambda | 30 ± 9 cm (20 … 40, n = 6); quoted error 1.5 cm |") !=
        std::string::npos);
  CHECK(md.find("| sweep.spread.analysis.growth_rate | 0.4 1/s (n = 1) |") != std::string::npos);  // no spread from one point
  CHECK(md.find(".mean |") == std::string::npos);
  CHECK(md.find(".true |") == std::string::npos);
}
