// Synthetic configurations with known structure for the analysis tests: a triangular lattice
// (spacing D, optional Gaussian jitter), a random sequential adsorption gas (no overlaps) and
// species assignment by a rule on the position.
#pragma once
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "particles/configuration.hpp"

namespace granmix::testing {

struct Point {
  double x, y;
};

// Rows at y = D/2 + k sqrt(3)/2 D inside [0, Ly]; every other row shifted by D/2. Lx should be a
// multiple of D so the lattice is periodic.
inline std::vector<Point> hex_lattice(double Lx, double Ly, double D, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, jitter > 0 ? jitter : 1.0);
  std::vector<Point> p;
  const int nx = static_cast<int>(std::lround(Lx / D));
  for (int row = 0;; ++row) {
    const double y = 0.5 * D + row * std::sqrt(3.0) / 2.0 * D;
    if (y > Ly - 0.5 * D + 1e-9) break;
    for (int i = 0; i < nx; ++i) {
      double x = (i + 0.5 * (row % 2)) * D;
      double yy = y;
      if (jitter > 0) {
        x += n(rng);
        yy += n(rng);
      }
      x -= std::floor(x / Lx) * Lx;
      yy = std::min(std::max(yy, 0.0), Ly);
      p.push_back({x, yy});
    }
  }
  return p;
}

// Random sequential adsorption of discs of diameter D up to area fraction phi (or until
// max_tries consecutive failures), periodic in x, discs inside the walls.
inline std::vector<Point> rsa_gas(double Lx, double Ly, double D, double phi, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, Lx), uy(0.5 * D, Ly - 0.5 * D);
  const double pi = 3.14159265358979323846;
  const std::size_t target = static_cast<std::size_t>(phi * Lx * Ly / (pi * D * D / 4.0));
  std::vector<Point> p;
  // Bins of size D for the overlap test.
  const int bx = static_cast<int>(Lx / D), by = static_cast<int>(Ly / D) + 1;
  std::vector<std::vector<int>> bins(static_cast<std::size_t>(bx) * by);
  int fails = 0;
  while (p.size() < target && fails < 100000) {
    const Point q{ux(rng), uy(rng)};
    const int cx = std::min(bx - 1, static_cast<int>(q.x / (Lx / bx)));
    const int cy = std::min(by - 1, static_cast<int>(q.y / D));
    bool ok = true;
    for (int dy = -1; dy <= 1 && ok; ++dy)
      for (int dx = -1; dx <= 1 && ok; ++dx) {
        const int yy = cy + dy;
        if (yy < 0 || yy >= by) continue;
        const int xx = (cx + dx + bx) % bx;
        for (int j : bins[static_cast<std::size_t>(yy) * bx + xx]) {
          double ddx = p[j].x - q.x;
          ddx -= Lx * std::round(ddx / Lx);
          const double ddy = p[j].y - q.y;
          if (ddx * ddx + ddy * ddy < D * D) {
            ok = false;
            break;
          }
        }
      }
    if (!ok) {
      ++fails;
      continue;
    }
    fails = 0;
    bins[static_cast<std::size_t>(cy) * bx + cx].push_back(static_cast<int>(p.size()));
    p.push_back(q);
  }
  return p;
}

// Species 0 ("b", heavy) where heavy(x, y) is true, species 1 ("s") elsewhere; all of diameter D.
inline Configuration make_config(const std::vector<Point>& pts, double Lx, double Ly, double D,
                                 const std::function<bool(double, double)>& heavy, double time = 0.0) {
  Configuration c;
  c.time = time;
  c.Lx = Lx;
  c.Ly = Ly;
  c.species_names = {"b", "s"};
  for (const auto& q : pts) {
    c.x.push_back(q.x);
    c.y.push_back(q.y);
    c.vx.push_back(0.0);
    c.vy.push_back(0.0);
    c.radius.push_back(0.5 * D);
    const bool h = heavy(q.x, q.y);
    c.species.push_back(h ? 0 : 1);
    c.mass.push_back(h ? 1.0 : 0.03);
  }
  return c;
}

}  // namespace granmix::testing
