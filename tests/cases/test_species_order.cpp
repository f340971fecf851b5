// The analysis of a mixed start takes the case's heavy species whatever grain the frames list
// first: frames are read in the case's species order (in the run and in `granmix analyze`).
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "program.hpp"

namespace fs = std::filesystem;
using granmix::test::run;
using granmix::test::ScratchDir;
using granmix::test::slurp;

namespace {
// The big grains' diameter the mobility divides by: displacement_rms / displacement_in_diameters.
double mobility_diameter(const fs::path& run_dir) {
  const auto s = nlohmann::json::parse(slurp(run_dir / "summary.json"));
  const auto& pn = s["results"]["analysis"]["phase_numbers"];
  return pn["displacement_rms"].get<double>() / pn["displacement_in_diameters"].get<double>();
}
}  // namespace

TEST_CASE("a mixed start whose frames begin with a light grain is analysed on the heavy species",
          "[scene][species]") {
  ScratchDir d("species-order");
  const fs::path case_file = d.path / "mixed.toml";
  {
    std::ofstream f(case_file);
    f << "name = \"mixed\"\nseed = 1\n"
         "[tray]\nLx = 20.0\nLy = 16.0\nA = 1.2\nnu = 12.0\nsine_argument = \"nu t\"\n"
         "[species.b]\nmass = 1.0\ndiameter = 1.0\nmu = 0.28\narea_fraction = 0.30\n"
         "[species.s]\nmass = 0.03\ndiameter = 0.7\nmu = 0.34\narea_fraction = 0.28\n"
         "[dem]\nt_end = 1.0\ndt = \"auto\"\ninit = \"mixed\"\nnoise = 0.2\ndump_every = 0.25\n"
         "checkpoint_every = 0\n"
         "[analysis]\nheavy = \"b\"\n";
  }
  const fs::path out = d.path / "run";
  const auto r = run(std::string(GRANMIX_BINARY) + " run " + case_file.string() + " --quiet --threads 1 -o " +
                     out.string());
  INFO(r.output);
  REQUIRE(r.code == 0);
  // The case this test is about: the first grain written is a light one.
  std::ifstream frames(out / "dem" / "frames.xyz");
  std::string line;
  std::getline(frames, line);
  std::getline(frames, line);
  std::getline(frames, line);
  REQUIRE(line.rfind("s ", 0) == 0);
  CHECK(mobility_diameter(out) == Approx(1.0).epsilon(1e-9));  // b's D, not s's 0.7
  // The summary also names the kernels that ran: distance test / contact law, from the CPU.
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const std::string kernels = summary["results"]["dem"]["execution"]["kernels"].get<std::string>();
  CHECK((kernels == "avx512/avx512" || kernels == "avx2/generic" || kernels == "portable/generic"));
  const auto again = run(std::string(GRANMIX_BINARY) + " analyze " + out.string() + " --quiet");
  REQUIRE(again.code == 0);
  CHECK(mobility_diameter(out) == Approx(1.0).epsilon(1e-9));
}
