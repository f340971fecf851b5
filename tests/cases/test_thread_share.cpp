// A sweep hands the cores of its finished points to the running ones once no point is left to
// start; the share changes no result. Also the share file's reading and the split of the cores.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/run/thread_share.hpp"
#include "program.hpp"

namespace fs = std::filesystem;
using granmix::test::run;
using granmix::test::ScratchDir;
using granmix::test::slurp;

TEST_CASE("thread shares: whole numbers split evenly, a missing or bad file means one core",
          "[sweep][threads]") {
  CHECK(granmix::split_cores(2, 1) == std::vector<int>{2});
  CHECK(granmix::split_cores(2, 2) == std::vector<int>{1, 1});
  CHECK(granmix::split_cores(8, 3) == std::vector<int>{3, 3, 2});
  CHECK(granmix::split_cores(2, 3) == std::vector<int>{1, 1, 1});  // at least one each
  CHECK(granmix::split_cores(4, 0).empty());
  ScratchDir d("thread-share-file");
  const std::string f = (d / "0000.threads").string();
  CHECK(granmix::read_thread_share(f, 4) == 1);  // not written yet
  granmix::write_thread_share(f, 3);
  CHECK(granmix::read_thread_share(f, 4) == 3);
  CHECK(granmix::read_thread_share(f, 2) == 2);  // never more than the run's threads
  std::ofstream(f) << "many\n";
  CHECK(granmix::read_thread_share(f, 4) == 1);
}

// Three points on two cores, the longest (t_end = 10 s) started first: once both short ones have
// finished it runs alone and gets both cores. Its frames are those of a one-thread run.
TEST_CASE("a sweep's last running point takes over the freed cores, with the same trajectory",
          "[sweep][threads]") {
  ScratchDir d("thread-share");
  const fs::path case_file = d / "sweep.toml";
  std::ofstream(case_file) << "name = \"share\"\nseed = 1\n"
                              "[tray]\nLx = 20.0\nLy = 16.0\nA = 1.2\nnu = 12.0\nsine_argument = \"nu t\"\n"
                              "[species.b]\nmass = 1.0\ndiameter = 1.0\nmu = 0.28\narea_fraction = 0.30\n"
                              "[species.s]\nmass = 0.03\ndiameter = 0.7\nmu = 0.34\narea_fraction = 0.28\n"
                              "[dem]\nt_end = 2.0\ndt = \"auto\"\ninit = \"mixed\"\nnoise = 0.2\n"
                              "dump_every = 1.0\ncheckpoint_every = 0\n"
                              "[sweep]\nparallel = 2\n[sweep.values]\n\"dem.t_end\" = [0.5, 0.6, 10.0]\n";
  const std::string exe = GRANMIX_BINARY;
  const fs::path out = d / "run";
  const auto r = run(exe + " run " + case_file.string() + " --quiet -o " + out.string());
  INFO(r.output);
  REQUIRE(r.code == 0);
  const auto threads_max = [&](const char* point) {
    const auto s = nlohmann::json::parse(slurp(out / "points" / point / "summary.json"));
    return s["results"]["dem"]["threads_max"].get<int>();
  };
  CHECK(threads_max("0000") == 1);  // each ran beside another point
  CHECK(threads_max("0001") == 1);
  CHECK(threads_max("0002") == 2);
  // sweep.csv holds results only: not the threads a point was lent, nor the kernels its CPU ran.
  const std::string csv = slurp(out / "sweep.csv");
  CHECK(csv.find("threads_max") == std::string::npos);
  CHECK(csv.find("kernels") == std::string::npos);
  for (const char* leaf : {"0000.threads", "0001.threads", "0002.threads"})
    CHECK_FALSE(fs::exists(out / "points" / leaf));  // removed as each point ends
  const fs::path alone = d / "alone";
  const auto one = run(exe + " run " + (out / "points" / "0002" / "case.toml").string() +
                       " --quiet --threads 1 -o " + alone.string());
  REQUIRE(one.code == 0);
  CHECK(slurp(alone / "dem" / "frames.xyz") == slurp(out / "points" / "0002" / "dem" / "frames.xyz"));
  CHECK(slurp(alone / "dem" / "series.csv") == slurp(out / "points" / "0002" / "dem" / "series.csv"));
}
