// c from the interface's own growth: the slope of |h_m|(t), and an error that stays honest when
// the frames' departures from the line are serially correlated.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "compare/model_parameters.hpp"

using namespace granmix;

namespace {

// |h_m| = 0.05 + c t at 20 frames 0.5 s apart from t = 0.5 s, plus AR(1) noise of lag-1
// correlation rho and marginal s.d. sd (cm).
std::vector<double> ar1_line(double c, double rho, double sd, std::mt19937& rng, std::vector<double>& t) {
  std::normal_distribution<double> g(0.0, sd * std::sqrt(1 - rho * rho));
  std::normal_distribution<double> g0(0.0, sd);
  t.clear();
  std::vector<double> a;
  double e = g0(rng);
  for (int i = 0; i < 20; ++i) {
    t.push_back(0.5 + 0.5 * i);
    if (i > 0) e = rho * e + g(rng);
    a.push_back(0.05 + c * t.back() + e);
  }
  return a;
}

}  // namespace

TEST_CASE("the growth of |h_m| gives c exactly for a noiseless line, frames outside the window ignored") {
  std::vector<double> t, a;
  for (int i = 0; i < 12; ++i) {
    t.push_back(0.5 * i);
    a.push_back(i == 0 ? 1.0 : 0.01 + 0.13 * t.back());  // the first frame: the jump from rest
  }
  const GrowthC g = growth_rate_c(t, a, 0.5, 10.0);
  REQUIRE(g.ok);
  CHECK(g.frames == 11);
  CHECK(g.c == Approx(0.13).epsilon(1e-12));  // a line: only rounding remains
}

// The honesty of the quoted error: over 400 realisations with residuals correlated from frame to
// frame (rho = 0.6, as bursts lasting a few frames give), c ± 2 errors covers the truth in at
// least 88 % (95 % nominal; 2 s.e. of a 400-trial proportion at 0.95 is 2 %, and the estimated ρ
// of 20 frames is biased low, so 88 % leaves room for both). The uncorrected error, 1/2 as large
// here, covers only ~70 %.
TEST_CASE("the error of the growth c covers the truth under serially correlated noise") {
  std::mt19937 rng(2024);
  const double c = 0.12, rho = 0.6, sd = 0.05;
  int covered = 0, covered_plain = 0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> t;
    const std::vector<double> a = ar1_line(c, rho, sd, rng, t);
    const GrowthC g = growth_rate_c(t, a, 0.0, 100.0);
    if (std::fabs(g.c - c) < 2 * g.err) ++covered;
    // the same data read as uncorrelated: the error of a plain line fit
    double tm = 0, am = 0, stt = 0, sta = 0, s2 = 0;
    for (std::size_t i = 0; i < t.size(); ++i) tm += t[i] / t.size(), am += a[i] / t.size();
    for (std::size_t i = 0; i < t.size(); ++i)
      stt += (t[i] - tm) * (t[i] - tm), sta += (t[i] - tm) * (a[i] - am);
    for (std::size_t i = 0; i < t.size(); ++i) s2 += std::pow(a[i] - am - sta / stt * (t[i] - tm), 2);
    const double plain = std::sqrt(s2 / (t.size() - 2) / stt);
    if (std::fabs(g.c - c) < 2 * plain) ++covered_plain;
  }
  INFO("covered " << covered << " plain " << covered_plain << " of " << trials);
  CHECK(covered >= 0.88 * trials);
  CHECK(covered_plain < covered);
}

TEST_CASE("a flat |h_m| reports no growth measured instead of a rate") {
  std::mt19937 rng(5);
  std::vector<double> t;
  const std::vector<double> a = ar1_line(0.0, 0.0, 0.05, rng, t);
  const GrowthC g = growth_rate_c(t, a, 0.0, 100.0);
  CHECK_FALSE(g.ok);  // c = 0: within 2 errors of 0 except in ~2.5 % of seeds; this one is not
  CHECK_FALSE(g.message.empty());
  std::vector<double> few_t{1, 2, 3}, few_a{1, 2, 3};
  CHECK_FALSE(growth_rate_c(few_t, few_a, 0, 10).ok);
}
