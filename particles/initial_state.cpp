// Initial states: hexagonal lattice with jitter per band (or one mixed band), then overlap removal
// by Jacobi push-apart (walls clamp y), FIRE minimisation where that stalls, and, above random
// jamming (φ ≳ 0.835 with the paper's 17 % polydisperse small grains), rounds of size swaps within
// each species plus short FIRE runs: φ = 0.85 then meets the 1 % bound, segregated and mixed.
// Deterministic from the seed (std::mt19937_64 seeded by seed ^ constant).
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
    c.add_grain(grains[k].species, x, y, grains[k].radius, grains[k].mass);
  }
}

// x mapped into [0, Lx) (the second test catches x just below a multiple of Lx rounding up).
double wrapped(double x, double Lx) {
  x -= Lx * std::floor(x / Lx);
  return x >= Lx ? x - Lx : x;
}

// Wall stiffness of the soft-disk energy of minimise_overlaps and swap_diameters (pairs: 1).
constexpr double kWall = 100;

void wrap_and_clamp(Configuration& c, std::size_t i) {
  c.x[i] = wrapped(c.x[i], c.Lx);
  c.y[i] = std::min(std::max(c.y[i], c.radius[i]), c.Ly - c.radius[i]);
}

}  // namespace

WorstOverlap deepest_pair_overlap(const Configuration& c) {
  const std::size_t n = c.size();
  double dmax = 0;
  for (std::size_t i = 0; i < n; ++i) dmax = std::max(dmax, 2 * c.radius[i]);
  WorstOverlap worst;
  NeighbourList nl;
  nl.configure(c.Lx, c.Ly, dmax, 0.0);
  std::vector<double> x(c.x);
  for (auto& v : x) v = wrapped(v, c.Lx);
  nl.build(x.data(), c.y.data(), c.radius.data(), n);
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const int i = nl.pairs.i[k], j = nl.pairs.j[k];
    const double dx = x[i] - x[j] + nl.pairs.shift[k], dy = c.y[i] - c.y[j];
    const double delta = c.radius[i] + c.radius[j] - std::sqrt(dx * dx + dy * dy);
    const double relative = delta / (2 * std::min(c.radius[i], c.radius[j]));
    if (relative > worst.relative) worst = {std::min(i, j), std::max(i, j), relative};
  }
  return worst;
}

double max_relative_overlap(const Configuration& c) {
  double worst = deepest_pair_overlap(c).relative;
  for (std::size_t i = 0; i < c.size(); ++i) {
    worst = std::max(worst, (c.radius[i] - c.y[i]) / (2 * c.radius[i]));
    worst = std::max(worst, (c.y[i] + c.radius[i] - c.Ly) / (2 * c.radius[i]));
  }
  return worst;
}

namespace {
// Calls f(i, j, δ, u_x, u_y) for every listed pair that overlaps (δ = R_i + R_j − |r_i − r_j| > 0,
// u the unit vector from j to i, x̂ for coincident centres); returns the largest δ / D_min of a pair.
template <class F>
double each_overlapping_pair(const Configuration& c, const NeighbourList& nl, F&& f) {
  double worst = 0;
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const int i = nl.pairs.i[k], j = nl.pairs.j[k];
    const double dx = c.x[i] - c.x[j] + nl.pairs.shift[k], dy = c.y[i] - c.y[j];
    const double dist = std::sqrt(dx * dx + dy * dy);
    const double delta = c.radius[i] + c.radius[j] - dist;
    if (delta <= 0) continue;
    worst = std::max(worst, delta / (2 * std::min(c.radius[i], c.radius[j])));
    const double ux = dist > 0 ? dx / dist : 1.0, uy = dist > 0 ? dy / dist : 0.0;
    f(i, j, delta, ux, uy);
  }
  return worst;
}

// The neighbour list both relaxations use: skin 0.1 D_max (grains move a fraction of D in all).
struct RelaxNeighbours {
  double dmax = 0, skin = 0;
  NeighbourList nl;
  explicit RelaxNeighbours(const Configuration& c) {
    for (std::size_t i = 0; i < c.size(); ++i) dmax = std::max(dmax, 2 * c.radius[i]);
    skin = 0.1 * dmax;
    nl.configure(c.Lx, c.Ly, dmax, skin);
  }
};
}  // namespace

double relax_overlaps(Configuration& c, double tol, int max_iterations) {
  // Jacobi push-apart: every overlapping pair moves apart by 0.55 (δ + 1e-4 D_max) in total, split
  // equally; walls clamp y to [R, Ly − R]. Gentle enough to keep a near-crystalline start ordered.
  const std::size_t n = c.size();
  if (n == 0) return 0;
  RelaxNeighbours rn(c);
  const double dmax = rn.dmax, skin = rn.skin;
  NeighbourList& nl = rn.nl;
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
    const double worst = each_overlapping_pair(c, nl, [&](int i, int j, double delta, double ux, double uy) {
      const double move = 0.55 * (delta + 1e-4 * dmax) * 0.5;
      dx_acc[i] += move * ux;
      dy_acc[i] += move * uy;
      dx_acc[j] -= move * ux;
      dy_acc[j] -= move * uy;
    });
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

namespace {
// The forces −∇U of minimise_overlaps' soft-disk energy into fx, fy; returns the largest relative
// overlap (walls and pairs).
double soft_disk_forces(const Configuration& c, const NeighbourList& nl, std::vector<double>& fx,
                        std::vector<double>& fy) {
  double worst = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double diameter = 2 * c.radius[i];
    const double lo = c.radius[i] - c.y[i], hi = c.y[i] + c.radius[i] - c.Ly;
    fx[i] = 0;
    fy[i] = 0;
    if (lo > 0) fy[i] += kWall * lo;
    if (hi > 0) fy[i] -= kWall * hi;
    worst = std::max(worst, std::max(lo, hi) / diameter);
  }
  const double pairs = each_overlapping_pair(c, nl, [&](int i, int j, double delta, double ux, double uy) {
    const double f = delta;  // unit stiffness
    fx[i] += f * ux;
    fy[i] += f * uy;
    fx[j] -= f * ux;
    fy[j] -= f * uy;
  });
  return std::max(worst, pairs);
}
}  // namespace

double minimise_overlaps(Configuration& c, double tol, int max_steps) {
  // FIRE (Bitzek et al., PRL 97, 170201, 2006) on the soft-disk energy
  //   U = ½ Σ_pairs δ_ij² + ½ W Σ_walls δ_i²,  W = 100
  // (unit stiffness and masses). The stiff walls leave almost no wall overlap for the final clamp
  // to push into the neighbours. One stiffness for all pairs makes the relative overlaps δ/D
  // equal across sizes at pressure balance (p ∝ f/D = δ/D): with an energy in (δ/D_min)², as
  // tried first, the D = 1 grains of a band were twice as soft as the D = 0.7 grains pressing on
  // them and took overlaps of 0.9 % where the small ones had 0.5 %. Minimising spreads the
  // residual overlap of a packing above jamming evenly instead of leaving a few large ones.
  const std::size_t n = c.size();
  if (n == 0) return 0;
  RelaxNeighbours rn(c);
  const double dmax = rn.dmax, skin = rn.skin;
  NeighbourList& nl = rn.nl;
  std::vector<double> fx(n), fy(n), vx(n, 0.0), vy(n, 0.0), xr(n), yr(n);
  auto rebuild = [&] {
    for (std::size_t i = 0; i < n; ++i) c.x[i] = wrapped(c.x[i], c.Lx);
    nl.build(c.x.data(), c.y.data(), c.radius.data(), n);
    xr = c.x;
    yr = c.y;
  };
  auto forces = [&] { return soft_disk_forces(c, nl, fx, fy); };
  // FIRE constants of the paper; unit stiffness and masses: the stiffest mode (a grain on a wall)
  // has ω² ≈ W + z ≈ 106, so dt_max = 0.1 gives ω dt ≈ 1 < 2.
  double dmin = dmax;
  for (std::size_t i = 0; i < n; ++i) dmin = std::min(dmin, 2 * c.radius[i]);
  const double dt_max = 0.1;
  double dt = 0.02, alpha = 0.1;
  int positive = 0;
  rebuild();
  double worst = forces();
  // Force balance: an RMS force of 1e-9 of a 1 %-overlap force (0.01 D_min) means the overlaps
  // are final.
  const double f_done = 1e-11 * dmin;
  for (int it = 0; it < max_steps && worst >= tol; ++it) {
    double P = 0, vv = 0, ff = 0;
    for (std::size_t i = 0; i < n; ++i) {
      P += fx[i] * vx[i] + fy[i] * vy[i];
      vv += vx[i] * vx[i] + vy[i] * vy[i];
      ff += fx[i] * fx[i] + fy[i] * fy[i];
    }
    if (ff < f_done * f_done * static_cast<double>(n)) break;
    if (P > 0) {
      const double mix = ff > 0 ? alpha * std::sqrt(vv / ff) : 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        vx[i] = (1 - alpha) * vx[i] + mix * fx[i];
        vy[i] = (1 - alpha) * vy[i] + mix * fy[i];
      }
      if (++positive > 5) {
        dt = std::min(dt * 1.1, dt_max);
        alpha *= 0.99;
      }
    } else {
      positive = 0;
      dt *= 0.5;
      alpha = 0.1;
      std::fill(vx.begin(), vx.end(), 0.0);
      std::fill(vy.begin(), vy.end(), 0.0);
    }
    double moved = 0;
    for (std::size_t i = 0; i < n; ++i) {  // semi-implicit Euler
      vx[i] += dt * fx[i];
      vy[i] += dt * fy[i];
      c.x[i] += dt * vx[i];
      c.y[i] += dt * vy[i];
      const double ex = c.x[i] - xr[i], ey = c.y[i] - yr[i];
      moved = std::max(moved, ex * ex + ey * ey);
    }
    if (moved > 0.25 * skin * skin) rebuild();
    worst = forces();
  }
  for (std::size_t i = 0; i < n; ++i) wrap_and_clamp(c, i);
  return max_relative_overlap(c);
}

namespace {
// Full adjacency (CSR) from a half list: grain i's neighbours are neighbour[start[i] .. start[i+1]),
// with the x shift seen from i.
struct Adjacency {
  std::vector<std::int32_t> start, neighbour;
  std::vector<double> shift;
};

Adjacency full_adjacency(const NeighbourList& nl, std::size_t n) {
  Adjacency a;
  a.start.assign(n + 1, 0);
  a.neighbour.resize(2 * nl.size());
  a.shift.resize(2 * nl.size());
  for (std::size_t k = 0; k < nl.size(); ++k) {
    ++a.start[nl.pairs.i[k] + 1];
    ++a.start[nl.pairs.j[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i) a.start[i + 1] += a.start[i];
  std::vector<std::int32_t> fill(a.start.begin(), a.start.end() - 1);
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const int i = nl.pairs.i[k], j = nl.pairs.j[k];
    a.neighbour[fill[i]] = j;
    a.shift[fill[i]++] = nl.pairs.shift[k];
    a.neighbour[fill[j]] = i;
    a.shift[fill[j]++] = -nl.pairs.shift[k];
  }
  return a;
}

// Each species' grains sorted by radius (by_size[s]) and every grain's place in its list (rank).
struct SizeRanks {
  std::vector<std::vector<std::size_t>> by_size;
  std::vector<std::size_t> rank;
};

SizeRanks size_ranks(const Configuration& c) {
  SizeRanks out;
  out.by_size.resize(c.species_names.size());
  out.rank.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) out.by_size[static_cast<std::size_t>(c.species[i])].push_back(i);
  for (auto& list : out.by_size) {
    std::stable_sort(list.begin(), list.end(),
                     [&](std::size_t a, std::size_t b) { return c.radius[a] < c.radius[b]; });
    for (std::size_t k = 0; k < list.size(); ++k) out.rank[list[k]] = k;
  }
  return out;
}
}  // namespace

int swap_diameters(Configuration& c, std::uint64_t seed, int partners) {
  // Zero-temperature swap moves: exchanging the sizes of two grains of one species keeps every
  // grain's species and position and the species' size distribution exactly, and lowers the overlap
  // energy U of minimise_overlaps where a large grain sits in a small hole. Each grain, most
  // squeezed first, tries `partners` random grains of its species and takes the best swap.
  const std::size_t n = c.size();
  if (n < 2) return 0;
  double dmax = 0, dmin = 1e300;
  for (std::size_t i = 0; i < n; ++i) {
    dmax = std::max(dmax, 2 * c.radius[i]);
    dmin = std::min(dmin, 2 * c.radius[i]);
  }
  // Skin D_max − D_min: a pair that could touch after any swap of either member is listed.
  NeighbourList nl;
  nl.configure(c.Lx, c.Ly, dmax, dmax - dmin + 1e-9);
  std::vector<double> xw(c.x), yw(c.y);  // the list wants x in [0, Lx), y in [0, Ly]; c stays
  for (std::size_t i = 0; i < n; ++i) {
    xw[i] = wrapped(xw[i], c.Lx);
    yw[i] = std::min(std::max(yw[i], 0.0), c.Ly);
  }
  nl.build(xw.data(), yw.data(), c.radius.data(), n);
  const Adjacency adj = full_adjacency(nl, n);
  const std::vector<std::int32_t>&start = adj.start, &nb = adj.neighbour;
  const std::vector<double>& nb_shift = adj.shift;
  // U of grain i if its radius were R, without the pair with `skip` (a swap leaves the i–j pair's
  // R_i + R_j, hence its energy, unchanged).
  auto energy = [&](std::size_t i, double R, std::size_t skip) {
    const double lo = std::max(0.0, R - c.y[i]), hi = std::max(0.0, c.y[i] + R - c.Ly);
    double u = 0.5 * kWall * (lo * lo + hi * hi);
    for (std::int32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(nb[k]);
      if (j == skip) continue;
      const double dx = xw[i] - xw[j] + nb_shift[k], dy = c.y[i] - c.y[j];
      const double delta = R + c.radius[j] - std::sqrt(dx * dx + dy * dy);
      if (delta > 0) u += 0.5 * delta * delta;
    }
    return u;
  };
  // Swap partners: grains of the same species and smaller size (a larger one can only squeeze i
  // more). Across species, e.g. D = 1 with D = 0.7, no swap lowers U in a jammed packing: the
  // grown grain would overlap all its contacts by ~0.15 cm. by_size[s] lists species s by radius;
  // a swap exchanges two grains' radii, so exchanging their ranks keeps the list sorted.
  SizeRanks ranks = size_ranks(c);
  std::vector<std::vector<std::size_t>>& by_size = ranks.by_size;
  std::vector<std::size_t>& rank = ranks.rank;
  std::vector<std::pair<double, std::size_t>> order;  // (−U_i, i): most squeezed first
  for (std::size_t i = 0; i < n; ++i) {
    const double u = energy(i, c.radius[i], n);
    if (u > 0) order.push_back({-u, i});
  }
  std::sort(order.begin(), order.end());
  std::mt19937_64 rng(seed);
  int swaps = 0;
  for (const auto& entry : order) {
    const std::size_t i = entry.second;
    auto& list = by_size[static_cast<std::size_t>(c.species[i])];
    std::size_t smaller = rank[i];
    while (smaller > 0 && c.radius[list[smaller - 1]] == c.radius[i]) --smaller;
    if (smaller == 0) continue;
    std::uniform_int_distribution<std::size_t> pick(0, smaller - 1);
    double best = -1e-12;
    std::size_t best_j = n;
    for (int t = 0; t < partners; ++t) {
      const std::size_t j = list[pick(rng)];
      const double du = energy(i, c.radius[j], j) + energy(j, c.radius[i], i) - energy(i, c.radius[i], j) -
                        energy(j, c.radius[j], i);
      if (du < best) {
        best = du;
        best_j = j;
      }
    }
    if (best_j == n) continue;
    std::swap(c.radius[i], c.radius[best_j]);
    std::swap(c.mass[i], c.mass[best_j]);  // mass goes with size (mass_scales_with_area)
    std::swap(list[rank[i]], list[rank[best_j]]);
    std::swap(rank[i], rank[best_j]);
    ++swaps;
  }
  return swaps;
}

namespace {
// The drawn grains of every species on lattices: one band per species (bottom to top in
// band_order) for a segregated start, one band of all of them for a mixed one.
Configuration place_grains(const DemParams& p) {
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
  if (p.init == InitialState::segregated) {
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
  } else {  // mixed
    std::vector<Grain> all;
    for (auto& g : grains) all.insert(all.end(), g.begin(), g.end());
    place_band(all, p.tray.Lx, 0, p.tray.Ly, rng, c);
  }
  return c;
}

// Above random jamming (polydisperse species, φ ≳ 0.835): swap sizes within each species where
// that lowers the overlap energy, relax briefly, repeat (zero-temperature swap Monte Carlo, which
// reaches packings far denser than a quench). Measured at φ = 0.85 with the paper's 17 %
// polydisperse small grains (40 × 16 cm): the largest overlap falls from 2–3 % to 0.75 % in
// 30–60 rounds. Short FIRE runs (500 steps) between swaps cost less and ended lower than full
// minimisations (0.6 % against 0.8 % after 60 rounds); 128 partners per grain reach the bound
// where 8 and 32 stalled above 1 %. Rounds stop at `done` (0.75 %, a quarter below the 1 % bound).
// `reached` is c's largest relative overlap on entry; returns it after the rounds.
double swap_rounds(Configuration& c, const DemParams& p, double reached, double done) {
  Configuration best = c;
  bool improved = false;
  int stalled = 0;
  for (int round = 0; round < 150 && reached > done && stalled < 25; ++round) {
    const int swaps = swap_diameters(c, p.seed * 1000003ull + static_cast<std::uint64_t>(round), 128);
    if (swaps == 0) break;
    const double fire = minimise_overlaps(c, 0.005, 500);
    if (fire < reached) {
      best = c;
      reached = fire;
      improved = true;
      stalled = 0;
    } else {
      ++stalled;
    }
  }
  c = best;
  if (improved) {  // the best round's state relaxed fully (the rounds stop FIRE at 500 steps)
    const double relaxed = minimise_overlaps(c, 0.005);
    if (relaxed > reached) c = best;
    reached = std::min(reached, relaxed);
  }
  return reached;
}
}  // namespace

Configuration read_initial_file(const DemParams& p) {
  Configuration c = read_configuration_file(p.init_file);
  c.Lx = p.tray.Lx;  // the case's tray is the box; a file's own Lx, Ly are not used
  c.Ly = p.tray.Ly;
  // The engine refuses a grain that overlaps a wall, an unknown species and δ > D_min/2 only
  // once running, the last as a time-step problem; in a given configuration they are the file's,
  // so they are named here (grains counted from 1, in file order), by the engine's own bound.
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::string& name = c.species_names.at(static_cast<std::size_t>(c.species[i]));
    const bool known = std::any_of(p.species.begin(), p.species.end(),
                                   [&](const SpeciesParams& s) { return s.name == name; });
    if (!known)
      throw FormatError(p.init_file + ": grain " + std::to_string(i + 1) + " (in file order) is of species \"" +
                        name + "\", which the case does not define");
    if (!within_walls(c.y[i], c.radius[i], c.Ly))
      throw FormatError(p.init_file + ": grain " + std::to_string(i + 1) + " (in file order) at y = " +
                        std::to_string(c.y[i]) + " cm with radius " + std::to_string(c.radius[i]) +
                        " cm crosses a wall of the case's tray (radius ≤ y ≤ Ly − radius, Ly = " +
                        std::to_string(c.Ly) + " cm)");
  }
  const WorstOverlap w = deepest_pair_overlap(c);
  if (w.relative > 0.5)
    throw FormatError(p.init_file + ": grains " + std::to_string(w.i + 1) + " and " + std::to_string(w.j + 1) +
                      " (in file order) overlap by " + std::to_string(100 * w.relative) +
                      " % of the smaller diameter; the DEM accepts at most 50 % (δ ≤ D_min/2)");
  return c;
}

Configuration make_initial_configuration(const DemParams& p) {
  if (p.init == InitialState::file) return read_initial_file(p);
  Configuration c = place_grains(p);
  // Gentle push-apart first (keeps a lattice start ordered); where it stalls, FIRE finds the
  // nearest force-balanced packing. Above jamming (random polydisperse or mixed packings jam near
  // φ ≈ 0.835 here) overlaps remain, which the swaps below remove where sizes differ; what is left
  // is refused unless init_max_overlap allows it.
  double reached = relax_overlaps(c, 0.005);
  if (reached > 0.005) {
    const Configuration pushed = c;
    const double fire = minimise_overlaps(c, 0.005);
    if (fire > reached) c = pushed;  // keep the better of the two
    reached = std::min(reached, fire);
  }
  constexpr double kSwapDone = 0.0075;
  bool sizes_differ = false;  // swaps need a species with polydispersity
  for (const auto& sp : p.species) sizes_differ = sizes_differ || sp.polydispersity > 0;
  if (reached > kSwapDone && sizes_differ) reached = swap_rounds(c, p, reached, kSwapDone);
  if (reached > p.init_max_overlap)
    throw std::invalid_argument(
        "initial state: overlaps of " + std::to_string(100 * reached) +
        " % of the smaller diameter remain (limit " + std::to_string(100 * p.init_max_overlap) +
        " %): this packing is above jamming; lower the area fraction, or raise dem.init_max_overlap to start "
        "from the jammed packing");
  return c;
}

}  // namespace granmix
