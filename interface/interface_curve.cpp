// Geometry of a periodic marker chain: amplitude, Fourier mode, length and the signed area
// ∮ Y dX, which the divergence-free field of paper Eq. 1 conserves.
#include "interface/interface_curve.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace granmix {

namespace {
constexpr double two_pi = 6.283185307179586476925286766559;

void check_size(int markers, double L) {
  if (markers < 3) throw std::invalid_argument("interface: need at least 3 markers");
  if (!(L > 0) || !std::isfinite(L)) throw std::invalid_argument("interface: L must be > 0");
}

// Next marker of segment i, with the periodic shift applied to the closing segment.
inline void next_point(const InterfaceCurve& c, std::size_t i, double* x, double* y) {
  const std::size_t n = c.X.size();
  if (i + 1 < n) {
    *x = c.X[i + 1];
    *y = c.Y[i + 1];
  } else {
    *x = c.X[0] + c.L;
    *y = c.Y[0];
  }
}
}  // namespace

InterfaceCurve InterfaceCurve::flat(double L, int markers, double y0) {
  return sine(L, markers, 0.0, 0.0, y0);
}

InterfaceCurve InterfaceCurve::sine(double L, int markers, double amplitude, double wavenumber, double y0) {
  check_size(markers, L);
  InterfaceCurve c;
  c.L = L;
  c.X.resize(markers);
  c.Y.resize(markers);
  for (int i = 0; i < markers; ++i) {
    c.X[i] = L * i / markers;
    c.Y[i] = y0 + amplitude * std::sin(wavenumber * c.X[i]);
  }
  return c;
}

InterfaceCurve InterfaceCurve::from_file(const std::string& path, double L) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open interface file");
  InterfaceCurve c;
  c.L = L;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    double x, y;
    if (!(s >> x >> y)) {
      if (c.X.empty() && lineno == 1) continue;  // header
      throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": expected two numbers X,Y");
    }
    if (!std::isfinite(x) || !std::isfinite(y))
      throw std::invalid_argument(path + ":" + std::to_string(lineno) + ": non-finite X or Y");
    c.X.push_back(x);
    c.Y.push_back(y);
  }
  if (c.X.size() < 3)
    throw std::invalid_argument(path + ": an interface needs at least 3 markers, found " +
                                std::to_string(c.X.size()));
  if (!(L > 0)) throw std::invalid_argument(path + ": interface period L must be > 0");
  return c;
}

void validate(const InterfaceCurve& c) {
  if (c.X.size() != c.Y.size()) throw std::invalid_argument("interface: X and Y sizes differ");
  check_size(static_cast<int>(c.X.size()), c.L);
  for (std::size_t i = 0; i < c.X.size(); ++i)
    if (!std::isfinite(c.X[i]) || !std::isfinite(c.Y[i]))
      throw std::invalid_argument("interface: marker " + std::to_string(i) + " is not finite");
}

double amplitude(const InterfaceCurve& c) {
  if (c.Y.empty()) return 0;
  const auto [lo, hi] = std::minmax_element(c.Y.begin(), c.Y.end());
  return 0.5 * (*hi - *lo);
}

double mode_amplitude(const InterfaceCurve& c, int n) {
  const double kn = two_pi * n / c.L;
  std::complex<double> sum = 0;
  for (std::size_t i = 0; i < c.X.size(); ++i) {
    double x1, y1;
    next_point(c, i, &x1, &y1);
    const double dx = x1 - c.X[i];
    sum += 0.5 * dx * (c.Y[i] * std::polar(1.0, -kn * c.X[i]) + y1 * std::polar(1.0, -kn * x1));
  }
  return 2.0 * std::abs(sum) / c.L;
}

double segment_length(const InterfaceCurve& c, std::size_t i) {
  double x1, y1;
  next_point(c, i, &x1, &y1);
  return std::hypot(x1 - c.X[i], y1 - c.Y[i]);
}

double length(const InterfaceCurve& c) {
  double s = 0;
  for (std::size_t i = 0; i < c.X.size(); ++i) s += segment_length(c, i);
  return s;
}

double signed_area(const InterfaceCurve& c) {
  double a = 0;
  for (std::size_t i = 0; i < c.X.size(); ++i) {
    double x1, y1;
    next_point(c, i, &x1, &y1);
    a += 0.5 * (c.Y[i] + y1) * (x1 - c.X[i]);
  }
  return a;
}

}  // namespace granmix
