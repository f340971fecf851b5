// Pairs of grains closer than a cutoff, for g(r), psi6 and neighbour statistics: a cell list of
// cells at least rc wide (periodic in x, bounded by the walls in y), visiting each unordered pair
// once through a half stencil; O(N) per call for a fixed density. Falls back to all pairs when
// the tray is less than three cells long (where the periodic stencil would repeat cells).
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

#include "particles/configuration.hpp"

namespace granmix {

// Calls f(i, j, dx, dy, r) for i != j among `ids` with r < rc, where (dx, dy) = r_j - r_i with the
// minimum image in x.
template <class F>
void for_each_pair(const Configuration& c, const std::vector<int>& ids, double rc, F&& f) {
  const double rc2 = rc * rc;
  auto visit = [&](int i, int j) {
    double dx = c.x[j] - c.x[i];
    dx -= c.Lx * std::round(dx / c.Lx);
    const double dy = c.y[j] - c.y[i];
    const double r2 = dx * dx + dy * dy;
    if (r2 < rc2) f(i, j, dx, dy, std::sqrt(r2));
  };
  const int ncx = std::max(1, static_cast<int>(std::floor(c.Lx / rc)));
  const int ncy = std::max(1, static_cast<int>(std::floor(c.Ly / rc)));
  if (ncx < 3) {
    for (std::size_t a = 0; a < ids.size(); ++a)
      for (std::size_t b = a + 1; b < ids.size(); ++b) visit(ids[a], ids[b]);
    return;
  }
  const double wx = c.Lx / ncx, wy = c.Ly / ncy;
  std::vector<int> head(static_cast<std::size_t>(ncx) * ncy, -1), next(c.size(), -1);
  for (int i : ids) {
    double x = c.x[i] - std::floor(c.x[i] / c.Lx) * c.Lx;
    int cx = std::min(ncx - 1, static_cast<int>(x / wx));
    int cy = std::clamp(static_cast<int>(std::floor(c.y[i] / wy)), 0, ncy - 1);
    const std::size_t cell = static_cast<std::size_t>(cy) * ncx + cx;
    next[i] = head[cell];
    head[cell] = i;
  }
  static const int stencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (int cy = 0; cy < ncy; ++cy)
    for (int cx = 0; cx < ncx; ++cx) {
      const int h = head[static_cast<std::size_t>(cy) * ncx + cx];
      for (int i = h; i >= 0; i = next[i])
        for (int j = next[i]; j >= 0; j = next[j]) visit(i, j);
      for (const auto& s : stencil) {
        const int ny = cy + s[1];
        if (ny >= ncy) continue;
        const int nx = (cx + s[0] + ncx) % ncx;
        for (int i = h; i >= 0; i = next[i])
          for (int j = head[static_cast<std::size_t>(ny) * ncx + nx]; j >= 0; j = next[j]) visit(i, j);
      }
    }
}

// Indices of the grains of one species (all grains for species < 0).
inline std::vector<int> grains_of(const Configuration& c, int species) {
  std::vector<int> ids;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (species < 0 || c.species[i] == species) ids.push_back(static_cast<int>(i));
  return ids;
}

}  // namespace granmix
