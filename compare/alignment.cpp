#include "compare/alignment.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <utility>
#include <vector>

#include "analysis/interface_kinematics.hpp"

namespace granmix {

InterfaceCurve aligned_initial(const InterfaceCurve& in, int m) {
  const std::complex<double> H = velocity_mode(in.X, in.Y, in.L, m).V;
  const double k = 2 * M_PI * m / in.L;
  const double shift = std::abs(H) > 0 ? (std::arg(H) + M_PI / 2) / k : 0.0;
  std::vector<std::pair<double, double>> pts;
  for (std::size_t i = 0; i < in.X.size(); ++i) {
    double X = std::fmod(in.X[i] + shift, in.L);
    if (X < 0) X += in.L;
    pts.emplace_back(X, in.Y[i]);
  }
  std::sort(pts.begin(), pts.end());
  InterfaceCurve out;
  out.L = in.L;
  out.time = in.time;
  for (const auto& [X, Y] : pts) {
    out.X.push_back(X);
    out.Y.push_back(Y);
  }
  return out;
}

}  // namespace granmix
