// The cell-list pair search against all pairs: every pair closer than rc is visited exactly once,
// across the periodic seam, at the walls, and for trays only a few cells long.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <set>
#include <utility>

#include "analysis/neighbours.hpp"
#include "analysis/synthetic_configs.hpp"

using namespace granmix;

TEST_CASE("for_each_pair visits exactly the pairs within the cutoff", "[neighbours]") {
  std::mt19937 rng(13);
  for (double Lx : {2.5, 3.2, 7.0, 31.0}) {
    for (double rc : {0.3, 1.0}) {
      const double Ly = 5.0;
      std::uniform_real_distribution<double> ux(0, Lx), uy(-0.05, Ly + 0.05);  // a few just outside
      std::vector<testing::Point> pts(300);
      for (auto& p : pts) p = {ux(rng), uy(rng)};
      const auto c = testing::make_config(pts, Lx, Ly, 0.1, [](double, double) { return true; });
      std::set<std::pair<int, int>> want, got;
      for (int i = 0; i < 300; ++i)
        for (int j = i + 1; j < 300; ++j) {
          double dx = c.x[j] - c.x[i];
          dx -= Lx * std::round(dx / Lx);
          const double dy = c.y[j] - c.y[i];
          if (dx * dx + dy * dy < rc * rc) want.insert({i, j});
        }
      int visits = 0, bad_r = 0;
      for_each_pair(c, grains_of(c, -1), rc, [&](int i, int j, double dx, double dy, double r) {
        ++visits;
        got.insert({std::min(i, j), std::max(i, j)});
        if (std::abs(r - std::hypot(dx, dy)) > 1e-12) ++bad_r;
      });
      CHECK(visits == static_cast<int>(got.size()));  // no pair twice
      CHECK(bad_r == 0);
      CHECK(got == want);
    }
  }
}
