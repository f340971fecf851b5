// Gaussian coarse-graining of grain area onto a grid (see coarse_grain.hpp): the kernel is
// separable, W(dx, dy) = g(dx) g(dy) with g the 1D normal density of width w, so each grain costs
// one outer product over the (8w/dx) x (8w/dy) cells it reaches. Periodic images in x are summed
// by walking the unwrapped cell range; the walls reflect the kernel (images at -y and 2Ly - y).
#include "continuum/coarse_grain.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace granmix {
namespace {

constexpr double kCutoff = 4.0;  // kernel cut off at 4 standard deviations
constexpr double kPi = 3.14159265358979323846;

void check_inputs(const Configuration& config, int heavy_species, double kernel_width) {
  if (!(config.Lx > 0.0) || !(config.Ly > 0.0))
    throw std::invalid_argument("coarse_grain: tray size must be positive");
  if (!(kernel_width > 0.0)) throw std::invalid_argument("coarse_grain: kernel_width must be > 0");
  if (heavy_species < 0 ||
      (!config.species_names.empty() && heavy_species >= static_cast<int>(config.species_names.size())))
    throw std::invalid_argument("coarse_grain: heavy species " + std::to_string(heavy_species) +
                                " is not a species of the configuration");
  if (config.y.size() != config.size() || config.radius.size() != config.size() ||
      config.species.size() != config.size())
    throw std::invalid_argument("coarse_grain: configuration arrays have different lengths");
}

inline double gauss(double d, double w) {
  return std::exp(-0.5 * d * d / (w * w)) / (std::sqrt(2.0 * kPi) * w);
}

}  // namespace

ConcentrationField coarse_grain(const Configuration& config, int heavy_species, double kernel_width,
                                double cell) {
  check_inputs(config, heavy_species, kernel_width);
  if (!(cell > 0.0)) throw std::invalid_argument("coarse_grain: cell must be > 0");
  ConcentrationField f;
  f.Lx = config.Lx;
  f.Ly = config.Ly;
  f.time = config.time;
  f.nx = std::max(1, static_cast<int>(std::lround(config.Lx / cell)));
  f.ny = std::max(1, static_cast<int>(std::lround(config.Ly / cell)));
  const double dx = f.dx(), dy = f.dy(), w = kernel_width, reach = kCutoff * w;
  const std::size_t ncell = static_cast<std::size_t>(f.nx) * f.ny;
  std::vector<double> heavy(ncell, 0.0), total(ncell, 0.0);
  std::vector<double> gx, gy;
  std::vector<int> wrapped_ix;

  for (std::size_t i = 0; i < config.size(); ++i) {
    const double xi = config.x[i] - std::floor(config.x[i] / config.Lx) * config.Lx;
    const double yi = std::clamp(config.y[i], 0.0, config.Ly);
    const double area = kPi * config.radius[i] * config.radius[i];
    // Columns: unwrapped index range, each unwrapped column is one periodic image.
    const int ix0 = static_cast<int>(std::floor((xi - reach) / dx - 0.5));
    const int ix1 = static_cast<int>(std::ceil((xi + reach) / dx - 0.5));
    gx.clear();
    wrapped_ix.clear();
    for (int ix = ix0; ix <= ix1; ++ix) {
      gx.push_back(gauss((ix + 0.5) * dx - xi, w));
      wrapped_ix.push_back(((ix % f.nx) + f.nx) % f.nx);
    }
    const int iy0 = std::max(0, static_cast<int>(std::floor((yi - reach) / dy - 0.5)));
    const int iy1 = std::min(f.ny - 1, static_cast<int>(std::ceil((yi + reach) / dy - 0.5)));
    gy.clear();
    for (int iy = iy0; iy <= iy1; ++iy) {
      const double yc = (iy + 0.5) * dy;
      gy.push_back(gauss(yc - yi, w) + gauss(yc + yi, w) + gauss(yc - (2.0 * config.Ly - yi), w));
    }
    const bool is_heavy = config.species[i] == heavy_species;
    for (int a = 0; a <= iy1 - iy0; ++a) {
      const std::size_t row = static_cast<std::size_t>(iy0 + a) * f.nx;
      const double wy = area * gy[a];
      for (std::size_t b = 0; b < gx.size(); ++b) {
        const double v = wy * gx[b];
        total[row + wrapped_ix[b]] += v;
        if (is_heavy) heavy[row + wrapped_ix[b]] += v;
      }
    }
  }

  f.density = total;
  f.heavy_density = heavy;
  f.heavy_fraction.assign(ncell, 0.5);
  for (std::size_t c = 0; c < ncell; ++c)
    if (total[c] > empty_density) f.heavy_fraction[c] = std::clamp(heavy[c] / total[c], 0.0, 1.0);
  return f;
}

std::vector<double> stripe_profile(const ConcentrationField& field) {
  if (field.heavy_density.size() != field.density.size())
    throw std::invalid_argument("stripe_profile: field has no heavy density");
  std::vector<double> c(static_cast<std::size_t>(field.nx), 0.5);
  for (int ix = 0; ix < field.nx; ++ix) {
    double heavy = 0.0, total = 0.0;
    for (int iy = 0; iy < field.ny; ++iy) {
      const std::size_t k = static_cast<std::size_t>(iy) * field.nx + ix;
      total += field.density[k];
      heavy += field.heavy_density[k];
    }
    if (total > empty_density * field.ny) c[ix] = std::clamp(heavy / total, 0.0, 1.0);
  }
  return c;
}

StripeProfile stripe_profile(const Configuration& config, int heavy_species, double kernel_width, int nx) {
  check_inputs(config, heavy_species, kernel_width);
  if (nx < 1) throw std::invalid_argument("stripe_profile: nx must be >= 1");
  StripeProfile p;
  p.Lx = config.Lx;
  const double dx = config.Lx / nx, w = kernel_width, reach = kCutoff * w;
  std::vector<double> sum_w(nx, 0.0), sum_wh(nx, 0.0), sum_w2(nx, 0.0);
  double area_heavy = 0.0, area_total = 0.0;
  std::vector<double> wcol(nx, 0.0);  // one grain's weights per column, reset after use
  std::vector<int> touched;
  for (std::size_t i = 0; i < config.size(); ++i) {
    const double xi = config.x[i] - std::floor(config.x[i] / config.Lx) * config.Lx;
    const double area = kPi * config.radius[i] * config.radius[i];
    const bool is_heavy = config.species[i] == heavy_species;
    area_total += area;
    if (is_heavy) area_heavy += area;
    // Weights of one grain in one column add over its periodic images before squaring.
    const int ix0 = static_cast<int>(std::floor((xi - reach) / dx - 0.5));
    const int ix1 = static_cast<int>(std::ceil((xi + reach) / dx - 0.5));
    touched.clear();
    for (int ix = ix0; ix <= ix1; ++ix) {
      const int j = ((ix % nx) + nx) % nx;
      if (wcol[j] == 0.0) touched.push_back(j);
      wcol[j] += area * gauss((ix + 0.5) * dx - xi, w);
    }
    for (int j : touched) {
      sum_w[j] += wcol[j];
      sum_w2[j] += wcol[j] * wcol[j];
      if (is_heavy) sum_wh[j] += wcol[j];
      wcol[j] = 0.0;
    }
  }
  p.mean_fraction = area_total > 0.0 ? area_heavy / area_total : 0.5;
  const double q = p.mean_fraction * (1.0 - p.mean_fraction);
  p.x.resize(nx);
  p.c.assign(nx, 0.5);
  p.noise_var.assign(nx, 0.0);
  for (int j = 0; j < nx; ++j) {
    p.x[j] = (j + 0.5) * dx;
    if (sum_w[j] > empty_density * config.Ly) {
      p.c[j] = std::clamp(sum_wh[j] / sum_w[j], 0.0, 1.0);
      p.noise_var[j] = q * sum_w2[j] / (sum_w[j] * sum_w[j]);
    } else {
      p.noise_var[j] = q;  // an empty column carries no information
    }
  }
  return p;
}

}  // namespace granmix
