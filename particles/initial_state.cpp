// Initial states: hexagonal lattice with jitter per band (or one mixed band), then overlap removal
// by Jacobi push-apart (walls clamp y). Reaches φ = 0.85 monodisperse and with small
// polydispersity; the paper's 17 % reaches φ ≈ 0.82 (a random polydisperse packing jams near 0.84). Deterministic from the seed (std::mt19937_64 seeded by seed ^ constant).
#include "particles/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "particles/frames_io.hpp"
#include "particles/neighbour_list.hpp"

namespace granmix {

double draw_diameter(const SpeciesParams& s, std::mt19937_64& rng) {
  if (s.polydispersity <= 0) return s.diameter;
  std::normal_distribution<double> g(1.0, s.polydispersity);
  const double lo = min_relative_diameter(s.polydispersity), hi = max_relative_diameter(s.polydispersity);
  for (;;) {
    const double d = g(rng);
    if (d >= lo && d <= hi) return d * s.diameter;
  }
}

namespace {

struct Grain {
  int species;
  double radius, mass;
};

// Grains of one species: `count`, or diameters drawn until the area reaches φ·Lx·Ly.
std::vector<Grain> draw_species(const DemParams& p, int s, std::mt19937_64& rng) {
  const auto& sp = p.species[s];
  std::vector<Grain> out;
  const double target = sp.area_fraction * p.tray.Lx * p.tray.Ly;
  double area = 0;
  for (std::int64_t k = 0;; ++k) {
    if (sp.count > 0 && k >= sp.count) break;
    const double d = draw_diameter(sp, rng);
    const double a = M_PI * 0.25 * d * d;
    if (sp.count <= 0 && area + 0.5 * a > target) break;
    area += a;
    const double rel = d / sp.diameter;
    out.push_back({s, 0.5 * d, p.mass_scales_with_area ? sp.mass * rel * rel : sp.mass});
  }
  return out;
}

// Places grains on a near-hexagonal lattice filling [0, Lx) × [y0, y0 + H] with jitter.
void place_band(std::vector<Grain> grains, double Lx, double y0, double H, std::mt19937_64& rng,
                Configuration& c) {
  const std::size_t n = grains.size();
  if (n == 0) return;
  std::shuffle(grains.begin(), grains.end(), rng);
  // rows × cols ≥ n sites; pick the row count that maximises the nearest-site distance
  // min(a_x, √(a_x²/4 + a_y²)) of the staggered lattice.
  std::size_t rows = 1, cols = n;
  double best = -1;
  for (std::size_t nr = 1; nr <= n; ++nr) {
    const std::size_t nc = (n + nr - 1) / nr;
    const double ax = Lx / nc, ay = H / nr;
    const double dmin = std::min(ax, std::sqrt(0.25 * ax * ax + ay * ay));
    if (dmin > best) {
      best = dmin;
      rows = nr;
      cols = nc;
    }
    if (ay < 0.3 * ax) break;
  }
  const double ax = Lx / cols, ay = H / rows;
  std::vector<std::size_t> sites(rows * cols);
  std::iota(sites.begin(), sites.end(), 0);
  std::shuffle(sites.begin(), sites.end(), rng);
  sites.resize(n);
  std::sort(sites.begin(), sites.end());
  std::uniform_real_distribution<double> jit(-0.5, 0.5);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t row = sites[k] / cols, col = sites[k] % cols;
    const double mean_d = 2 * grains[k].radius;
    const double room = std::max(0.0, std::min(ax, ay) - mean_d);
    double x = (col + 0.5 * (row % 2) + 0.25) * ax + room * jit(rng);
    double y = y0 + (row + 0.5) * ay + room * jit(rng);
    x -= Lx * std::floor(x / Lx);
    c.species.push_back(grains[k].species);
    c.x.push_back(x);
    c.y.push_back(y);
    c.vx.push_back(0);
    c.vy.push_back(0);
    c.radius.push_back(grains[k].radius);
    c.mass.push_back(grains[k].mass);
  }
}

void wrap_and_clamp(Configuration& c, std::size_t i) {
  c.x[i] -= c.Lx * std::floor(c.x[i] / c.Lx);
  if (c.x[i] >= c.Lx) c.x[i] -= c.Lx;
  c.y[i] = std::min(std::max(c.y[i], c.radius[i]), c.Ly - c.radius[i]);
}

}  // namespace

double max_relative_overlap(const Configuration& c) {
  const std::size_t n = c.size();
  double dmax = 0;
  for (std::size_t i = 0; i < n; ++i) dmax = std::max(dmax, 2 * c.radius[i]);
  double worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    worst = std::max(worst, (c.radius[i] - c.y[i]) / (2 * c.radius[i]));
    worst = std::max(worst, (c.y[i] + c.radius[i] - c.Ly) / (2 * c.radius[i]));
  }
  NeighbourList nl;
  nl.configure(c.Lx, c.Ly, dmax, 0.0);
  std::vector<double> x(c.x);
  for (auto& v : x) {
    v -= c.Lx * std::floor(v / c.Lx);
    if (v >= c.Lx) v -= c.Lx;
  }
  nl.build(x.data(), c.y.data(), c.radius.data(), n);
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const int i = nl.pi[k], j = nl.pj[k];
    const double dx = x[i] - x[j] + nl.shift[k], dy = c.y[i] - c.y[j];
    const double delta = c.radius[i] + c.radius[j] - std::sqrt(dx * dx + dy * dy);
    worst = std::max(worst, delta / (2 * std::min(c.radius[i], c.radius[j])));
  }
  return worst;
}

double relax_overlaps(Configuration& c, double tol, int max_iterations) {
  // Jacobi push-apart: every overlapping pair moves apart by 0.55 (δ + 1e-4 D_max) in total, split
  // equally; walls clamp y to [R, Ly − R]. Gentle enough to keep a near-crystalline start ordered.
  const std::size_t n = c.size();
  if (n == 0) return 0;
  double dmax = 0;
  for (std::size_t i = 0; i < n; ++i) dmax = std::max(dmax, 2 * c.radius[i]);
  const double skin = 0.1 * dmax;
  NeighbourList nl;
  nl.configure(c.Lx, c.Ly, dmax, skin);
  std::vector<double> dx_acc(n), dy_acc(n), xr(n), yr(n);
  auto rebuild = [&] {
    for (std::size_t i = 0; i < n; ++i) wrap_and_clamp(c, i);
    nl.build(c.x.data(), c.y.data(), c.radius.data(), n);
    xr = c.x;
    yr = c.y;
  };
  rebuild();
  for (int it = 0; it < max_iterations; ++it) {
    std::fill(dx_acc.begin(), dx_acc.end(), 0.0);
    std::fill(dy_acc.begin(), dy_acc.end(), 0.0);
    double worst = 0;
    for (std::size_t k = 0; k < nl.size(); ++k) {
      const int i = nl.pi[k], j = nl.pj[k];
      const double dx = c.x[i] - c.x[j] + nl.shift[k], dy = c.y[i] - c.y[j];
      const double d = std::sqrt(dx * dx + dy * dy);
      const double delta = c.radius[i] + c.radius[j] - d;
      if (delta <= 0) continue;
      worst = std::max(worst, delta / (2 * std::min(c.radius[i], c.radius[j])));
      const double ux = d > 0 ? dx / d : 1.0, uy = d > 0 ? dy / d : 0.0;
      const double move = 0.55 * (delta + 1e-4 * dmax) * 0.5;
      dx_acc[i] += move * ux;
      dy_acc[i] += move * uy;
      dx_acc[j] -= move * ux;
      dy_acc[j] -= move * uy;
    }
    if (worst < tol) break;
    double moved = 0;
    for (std::size_t i = 0; i < n; ++i) {
      c.x[i] += dx_acc[i];
      c.y[i] = std::min(std::max(c.y[i] + dy_acc[i], c.radius[i]), c.Ly - c.radius[i]);
      const double ex = c.x[i] - xr[i], ey = c.y[i] - yr[i];
      moved = std::max(moved, ex * ex + ey * ey);
    }
    if (moved > 0.25 * skin * skin) rebuild();
  }
  for (std::size_t i = 0; i < n; ++i) wrap_and_clamp(c, i);
  return max_relative_overlap(c);
}

Configuration make_initial_configuration(const DemParams& p) {
  if (p.init == "file") return read_configuration_file(p.init_file);
  Configuration c;
  c.Lx = p.tray.Lx;
  c.Ly = p.tray.Ly;
  for (const auto& s : p.species) c.species_names.push_back(s.name);
  std::mt19937_64 rng(p.seed ^ 0x5DEECE66Dull);
  std::vector<std::vector<Grain>> grains(p.species.size());
  std::vector<double> area(p.species.size(), 0.0);
  double total_area = 0;
  for (std::size_t s = 0; s < p.species.size(); ++s) {
    grains[s] = draw_species(p, static_cast<int>(s), rng);
    for (const auto& g : grains[s]) area[s] += M_PI * g.radius * g.radius;
    total_area += area[s];
  }
  if (total_area <= 0) throw std::invalid_argument("initial state: no grains to place");
  if (total_area > 0.86 * p.tray.Lx * p.tray.Ly)
    throw std::invalid_argument("initial state: total area fraction " +
                                std::to_string(total_area / (p.tray.Lx * p.tray.Ly)) +
                                " above 0.85 cannot be packed without overlaps");
  if (p.init == "segregated") {
    std::vector<int> order;
    if (p.band_order.empty()) {
      for (std::size_t s = 0; s < p.species.size(); ++s) order.push_back(static_cast<int>(s));
    } else {
      for (const auto& name : p.band_order) {
        const int s = c.species_id(name);
        if (s < 0) throw std::invalid_argument("band_order names unknown species '" + name + "'");
        order.push_back(s);
      }
    }
    double y0 = 0;
    for (int s : order) {
      const double H = p.tray.Ly * area[s] / total_area;
      place_band(grains[s], p.tray.Lx, y0, H, rng, c);
      y0 += H;
    }
  } else if (p.init == "mixed") {
    std::vector<Grain> all;
    for (auto& g : grains) all.insert(all.end(), g.begin(), g.end());
    place_band(all, p.tray.Lx, 0, p.tray.Ly, rng, c);
  } else {
    throw std::invalid_argument("unknown init '" + p.init + "' (segregated, mixed, file)");
  }
  const double reached = relax_overlaps(c, 0.005);
  if (reached > 0.01)
    throw std::invalid_argument("initial state: overlaps of " + std::to_string(100 * reached) +
                                " % of D remain; lower the area fraction");
  return c;
}

}  // namespace granmix
