// Seed ensembles of a sweep: points that differ only in the seed are grouped, numbers get mean,
// standard deviation and standard error, labels the share of seeds that agree.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "app/sweep/sweep_ensemble.hpp"

using namespace granmix;
using nlohmann::json;

namespace {
json row(int point, const std::string& nu, const std::string& seed, double lambda, const std::string& phase) {
  return json{{"point", point},
              {"keys", {{"tray.nu", nu}, {"seed", seed}}},
              {"results", {{"analysis.lambda", lambda}, {"analysis.phase", phase}}}};
}
}  // namespace

TEST_CASE("points differing only in the seed form one ensemble", "[sweep_ensemble]") {
  json rows = json::array({row(0, "4", "1", 20.0, "stripes-fluid"), row(1, "4", "2", 22.0, "stripes-fluid"),
                           row(2, "4", "3", 24.0, "mixed-fluid"), row(3, "8", "1", 30.0, "stripes-fluid")});
  const auto e = seed_ensembles(rows, {"tray.nu", "seed"});
  REQUIRE(e.size() == 2);
  CHECK(e[0].keys == std::vector<std::pair<std::string, std::string>>{{"tray.nu", "4"}});
  CHECK(e[0].points == std::vector<int>{0, 1, 2});
  const auto& l = e[0].numbers.at("analysis.lambda");
  CHECK(l.n == 3);
  CHECK(l.mean == Approx(22.0));
  CHECK(l.std == Approx(2.0));  // sample standard deviation of 20, 22, 24
  CHECK(l.sem == Approx(2.0 / std::sqrt(3.0)));
  CHECK(e[0].labels.at("analysis.phase").value == "stripes-fluid");
  CHECK(e[0].labels.at("analysis.phase").agree == 2);
  CHECK_FALSE(e[1].numbers.at("analysis.lambda").has_spread);  // one seed: no spread
  const std::string csv = ensembles_csv(e);
  CHECK(csv.rfind("tray.nu,seeds,analysis.lambda.mean,analysis.lambda.sem,analysis.lambda.std,analysis.lambda.n,"
                  "analysis.phase,analysis.phase.share,analysis.phase.n\n",
                  0) == 0);
  CHECK(csv.find("\n4,3,22,1.1547,2,3,stripes-fluid,0.666667,3\n") != std::string::npos);
  CHECK(csv.find("\n8,1,30,,,1,stripes-fluid,1,1\n") != std::string::npos);
}

TEST_CASE("two seeds that disagree are a tie, not the alphabetically first label", "[sweep_ensemble]") {
  json rows = json::array({row(0, "4", "1", 20.0, "stripes-fluid"), row(1, "4", "2", 22.0, "clusters-fluid"),
                           row(2, "8", "1", 30.0, "stripes-fluid"), row(3, "8", "2", 31.0, "clusters-fluid"),
                           row(4, "8", "3", 32.0, "stripes-fluid")});
  const auto e = seed_ensembles(rows, {"tray.nu", "seed"});
  REQUIRE(e.size() == 2);
  const EnsembleLabel& tie = e[0].labels.at("analysis.phase");
  CHECK(tie.value == "clusters-fluid / stripes-fluid");
  CHECK(tie.tied);
  CHECK(tie.agree == 1);
  CHECK(tie.n == 2);
  const EnsembleLabel& majority = e[1].labels.at("analysis.phase");  // 2 of 3: a majority
  CHECK(majority.value == "stripes-fluid");
  CHECK_FALSE(majority.tied);
  CHECK(majority.agree == 2);
  CHECK(ensembles_csv(e).find(",clusters-fluid / stripes-fluid,0.5,2\n") != std::string::npos);
}

TEST_CASE("a result some seeds lack is counted over the seeds that report it", "[sweep_ensemble]") {
  // λ undetected (null) in seed 2 of 3: the mean and its error are those of seeds 1 and 3, and
  // the row says 2 of 3, not 3.
  json rows = json::array({row(0, "4", "1", 20.0, "stripes-fluid"), row(1, "4", "2", 0.0, "mixed-fluid"),
                           row(2, "4", "3", 26.0, "stripes-fluid")});
  rows[1]["results"]["analysis.lambda"] = nullptr;
  const auto e = seed_ensembles(rows, {"tray.nu", "seed"});
  REQUIRE(e.size() == 1);
  const auto& l = e[0].numbers.at("analysis.lambda");
  CHECK(l.n == 2);
  CHECK(l.mean == Approx(23.0));
  CHECK(l.sem == Approx(3.0));  // sd of 20 and 26 is 3√2, over √2
  CHECK(ensembles_csv(e).find("\n4,3,23,3,4.24264,2,stripes-fluid,0.666667,3\n") != std::string::npos);
}

TEST_CASE("mean +- 2.78 standard errors of 5 seeds covers the true value 95 % of the time",
          "[sweep_ensemble]") {
  // 400 ensembles of 5 normal draws; Student's t(4) 97.5 % point is 2.776. The binomial standard
  // error of the coverage is 1.1 %, so [91 %, 99 %] is a 3.6-sigma band.
  std::mt19937 rng(11);
  std::normal_distribution<double> draw(30.0, 4.0);
  int covered = 0;
  for (int k = 0; k < 400; ++k) {
    json rows = json::array();
    for (int s = 0; s < 5; ++s) rows.push_back(row(s, "12", std::to_string(s), draw(rng), "stripes-fluid"));
    const auto n = seed_ensembles(rows, {"tray.nu", "seed"}).front().numbers.at("analysis.lambda");
    if (std::abs(n.mean - 30.0) <= 2.776 * n.sem) ++covered;
  }
  CHECK(covered >= 364);
  CHECK(covered <= 396);
}
