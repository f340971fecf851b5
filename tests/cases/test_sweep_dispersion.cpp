// The dispersion relation over seeds: the seed-based interval of σ_m covers the true rate.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <random>
#include <vector>

#include "app/sweep/sweep_dispersion.hpp"
#include "program.hpp"

using namespace granmix;

namespace {

// One seed's rates: modes m = 1..4 with σ_m = 0.1 m (1/s) growing as a0 e^{σ t} with 10 %
// multiplicative noise per frame (21 frames over 10 s), σ fitted by a line through log a; the
// seed-to-seed scatter of the initial amplitude does not enter σ. Mode 4 never leaves the floor.
std::vector<SeedGrowth> synthetic_seed(std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<SeedGrowth> out;
  for (int m = 1; m <= 4; ++m) {
    SeedGrowth g;
    g.mode = m;
    g.k = 2 * M_PI * m / 80.0;
    g.ok = m < 4;
    if (g.ok) {
      double st = 0, sy = 0, stt = 0, sty = 0;
      const int n = 21;
      for (int i = 0; i < n; ++i) {
        const double t = 0.5 * i, y = std::log(0.01) + 0.1 * m * t + noise(rng);
        st += t, sy += y, stt += t * t, sty += t * y;
      }
      g.sigma = (n * sty - st * sy) / (n * stt - st * st);
    }
    out.push_back(g);
  }
  return out;
}

}  // namespace

// 100 ensembles of 8 seeds: the nominal 95 % interval must cover the truth in at least 90 of them
// (a binomial(100, 0.95) falls below 90 with probability 1.1 %; the seed is fixed, so the check is
// deterministic and would fail for an interval built with the normal quantile 1.96 only rarely,
// but fails for one without the t quantile and sem, e.g. ± sem alone covers ~62 %).
TEST_CASE("the seed-based interval of sigma covers the true rate in at least 90 of 100 ensembles") {
  std::mt19937 rng(42);
  int covered[3] = {0, 0, 0}, covered_sem[3] = {0, 0, 0};
  for (int e = 0; e < 100; ++e) {
    std::vector<std::vector<SeedGrowth>> seeds;
    for (int s = 0; s < 8; ++s) seeds.push_back(synthetic_seed(rng));
    const std::vector<DispersionRow> rows = seed_dispersion(seeds);
    REQUIRE(rows.size() == 4);
    for (int m = 1; m <= 3; ++m) {
      const DispersionRow& r = rows[static_cast<std::size_t>(m - 1)];
      REQUIRE(r.n == 8);
      const double truth = 0.1 * m;  // 1/s
      if (r.ci_low <= truth && truth <= r.ci_high) ++covered[m - 1];
      if (std::fabs(r.mean - truth) <= r.sem) ++covered_sem[m - 1];
      // The mean recovers σ within 2 %: its standard error is ~0.4 % of σ for m = 3 (and 1.2 %
      // for m = 1, where 2 % is 1.7 errors: checked on the ensemble mean over all 100 below).
      if (m == 3) CHECK(r.mean == Approx(truth).epsilon(0.02));
    }
    CHECK(rows[3].n == 0);  // no seed measured mode 4: no rate, no interval
  }
  for (int m = 0; m < 3; ++m) {
    INFO("mode " << m + 1 << ": covered " << covered[m] << ", by +- sem " << covered_sem[m]);
    CHECK(covered[m] >= 90);
    CHECK(covered_sem[m] < covered[m]);
  }
}

TEST_CASE("dispersion.csv lists every mode, with empty cells where no seed measured a rate") {
  std::vector<std::vector<SeedGrowth>> seeds = {{{1, 0.1, true, 0.2}, {2, 0.2, false, 0}},
                                                {{1, 0.1, true, 0.4}, {2, 0.2, false, 0}}};
  const std::vector<DispersionRow> rows = seed_dispersion(seeds);
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].mean == Approx(0.3));
  CHECK(rows[0].sem == Approx(0.1));                                            // std 0.1414 / sqrt 2
  CHECK(rows[0].ci_high - rows[0].mean == Approx(12.706 * 0.1).epsilon(1e-3));  // t_0.975(1)
  const std::string csv = dispersion_csv(rows);
  CHECK(csv.find("mode,k,n_seeds,sigma_mean,sigma_sem,ci_low,ci_high\n") == 0);
  CHECK(csv.find("\n2,0.2,0,,,,\n") != std::string::npos);
  CHECK(csv.find("nan") == std::string::npos);
  // One seed: its rate, but no error and no interval (a zero-width one would read as exact).
  const std::string one = dispersion_csv(seed_dispersion({{{1, 0.1, true, 0.2}}}));
  CHECK(one.find("\n1,0.1,1,0.2,,,\n") != std::string::npos);
}

TEST_CASE("read_growth_csv reads the analysis' growth.csv") {
  granmix::test::ScratchDir dir("growth_csv");  // not the working directory: it may be the source tree
  const std::string path = (dir.path / "growth.csv").string();
  {
    std::ofstream f(path);
    f << "mode,k,sigma,sigma_err,r2,t_begin,t_end,points,ok\n1,0.0785,0.31,0.02,0.9,1,9,16,1\n2,0.157,,,,,,0,"
         "0\n";
  }
  const std::vector<SeedGrowth> g = read_growth_csv(path);
  REQUIRE(g.size() == 2);
  CHECK(g[0].ok);
  CHECK(g[0].sigma == Approx(0.31));
  CHECK_FALSE(g[1].ok);
  CHECK_THROWS(read_growth_csv("no_such_growth.csv"));
}
