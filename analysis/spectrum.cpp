// FFTW wrappers and spectra (see spectrum.hpp for the normalisation). FFTW's planner is not
// thread-safe, so plan creation and destruction are serialised by one mutex; fftw_execute on
// distinct plans may run concurrently.
#include "analysis/spectrum.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>

namespace granmix {
namespace {
std::mutex& planner_mutex() {
  static std::mutex m;
  return m;
}
constexpr double kPi = 3.14159265358979323846;
}  // namespace

struct RealFft::Impl {
  double* in = nullptr;
  fftw_complex* out = nullptr;
  fftw_plan plan = nullptr;
};

RealFft::RealFft(int n) : n_(n), impl_(std::make_unique<Impl>()) {
  if (n < 2) throw std::invalid_argument("RealFft: length must be >= 2, got " + std::to_string(n));
  std::lock_guard<std::mutex> lock(planner_mutex());
  impl_->in = fftw_alloc_real(static_cast<std::size_t>(n));
  impl_->out = fftw_alloc_complex(static_cast<std::size_t>(n / 2 + 1));
  if (impl_->in && impl_->out) impl_->plan = fftw_plan_dft_r2c_1d(n, impl_->in, impl_->out, FFTW_ESTIMATE);
  if (!impl_->plan) {
    if (impl_->in) fftw_free(impl_->in);
    if (impl_->out) fftw_free(impl_->out);
    throw std::runtime_error("RealFft: FFTW could not make a plan of length " + std::to_string(n));
  }
  out_.resize(static_cast<std::size_t>(n / 2 + 1));
}

RealFft::~RealFft() {
  std::lock_guard<std::mutex> lock(planner_mutex());
  fftw_destroy_plan(impl_->plan);
  fftw_free(impl_->in);
  fftw_free(impl_->out);
}

const std::vector<std::complex<double>>& RealFft::forward(const std::vector<double>& samples) {
  if (static_cast<int>(samples.size()) != n_)
    throw std::invalid_argument("RealFft: expected " + std::to_string(n_) + " samples, got " +
                                std::to_string(samples.size()));
  std::copy(samples.begin(), samples.end(), impl_->in);
  fftw_execute(impl_->plan);
  const double norm = 1.0 / n_;
  for (std::size_t m = 0; m < out_.size(); ++m) out_[m] = {impl_->out[m][0] * norm, impl_->out[m][1] * norm};
  return out_;
}

std::vector<double> mode_amplitudes(RealFft& fft, const std::vector<double>& samples, int M) {
  const int n = fft.size();
  if (M < 1 || M > n / 2)
    throw std::invalid_argument("mode_amplitudes: need 1 <= M <= N/2 = " + std::to_string(n / 2) +
                                ", got M = " + std::to_string(M));
  const auto& F = fft.forward(samples);
  std::vector<double> a(static_cast<std::size_t>(M));
  for (int m = 1; m <= M; ++m) {
    const bool nyquist = (n % 2 == 0) && (m == n / 2);
    a[m - 1] = (nyquist ? 1.0 : 2.0) * std::abs(F[m]);
  }
  return a;
}

std::vector<double> mode_amplitudes(const std::vector<double>& samples, int M) {
  thread_local std::map<int, std::unique_ptr<RealFft>> cache;
  const int n = static_cast<int>(samples.size());
  auto& slot = cache[n];
  if (!slot) slot = std::make_unique<RealFft>(n);
  return mode_amplitudes(*slot, samples, M);
}

StripeSpectrum stripe_spectrum(const std::vector<double>& c, double L) {
  if (!(L > 0.0)) throw std::invalid_argument("stripe_spectrum: L must be > 0");
  const int n = static_cast<int>(c.size());
  StripeSpectrum s;
  if (n < 2) return s;
  const auto amp = mode_amplitudes(c, n / 2);
  s.k.resize(amp.size());
  s.S.resize(amp.size());
  double sum_S = 0.0, sum_kS = 0.0, best = -1.0;
  for (std::size_t i = 0; i < amp.size(); ++i) {
    const int m = static_cast<int>(i) + 1;
    s.k[i] = 2.0 * kPi * m / L;
    const bool nyquist = (n % 2 == 0) && (m == n / 2);
    // Variance of mode m: a^2/2 for a cosine of amplitude a, a^2 for the Nyquist mode.
    s.S[i] = nyquist ? amp[i] * amp[i] : 0.5 * amp[i] * amp[i];
    sum_S += s.S[i];
    sum_kS += s.k[i] * s.S[i];
    if (s.S[i] > best) {
      best = s.S[i];
      s.peak_mode = m;
    }
  }
  if (sum_S > 1e-14) {
    s.ok = true;
    s.lambda_peak = L / s.peak_mode;
    s.lambda_mean = 2.0 * kPi / (sum_kS / sum_S);
  } else {
    s.peak_mode = 0;
  }
  return s;
}

StructureFactor2D structure_factor_2d(const std::vector<double>& c, int nx, int ny, double Lx, double Ly) {
  if (nx < 2 || ny < 2 || c.size() != static_cast<std::size_t>(nx) * ny || !(Lx > 0) || !(Ly > 0))
    throw std::invalid_argument("structure_factor_2d: need an nx x ny field with nx, ny >= 2");
  StructureFactor2D out;
  out.nkx = nx / 2 + 1;
  out.nky = ny;
  const std::size_t nin = static_cast<std::size_t>(nx) * ny, nout = static_cast<std::size_t>(ny) * out.nkx;
  struct Buffers {  // one owner for the plan and its arrays
    double* in = nullptr;
    fftw_complex* out = nullptr;
    fftw_plan plan = nullptr;
    ~Buffers() {
      std::lock_guard<std::mutex> lock(planner_mutex());
      if (plan) fftw_destroy_plan(plan);
      if (in) fftw_free(in);
      if (out) fftw_free(out);
    }
  } b;
  {
    std::lock_guard<std::mutex> lock(planner_mutex());
    b.in = fftw_alloc_real(nin);
    b.out = fftw_alloc_complex(nout);
    // Row-major [iy][ix]: FFTW's first dimension is y, the last (halved) is x.
    if (b.in && b.out) b.plan = fftw_plan_dft_r2c_2d(ny, nx, b.in, b.out, FFTW_ESTIMATE);
  }
  if (!b.plan) throw std::runtime_error("structure_factor_2d: FFTW could not make a plan");
  double mean = 0.0;
  for (double v : c) mean += v;
  mean /= static_cast<double>(nin);
  for (std::size_t k = 0; k < nin; ++k) b.in[k] = c[k] - mean;
  fftw_execute(b.plan);
  out.kx.resize(out.nkx);
  out.ky.resize(ny);
  for (int i = 0; i < out.nkx; ++i) out.kx[i] = 2.0 * kPi * i / Lx;
  for (int j = 0; j < ny; ++j) out.ky[j] = 2.0 * kPi * (j <= ny / 2 ? j : j - ny) / Ly;
  out.S.resize(nout);
  const double norm = 1.0 / static_cast<double>(nin);
  double best = -1.0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < out.nkx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * out.nkx + i;
      const double re = b.out[k][0] * norm, im = b.out[k][1] * norm;
      out.S[k] = re * re + im * im;
      if ((i != 0 || j != 0) && out.S[k] > best) {
        best = out.S[k];
        out.peak_kx = out.kx[i];
        out.peak_ky = out.ky[j];
      }
    }
  return out;
}

std::vector<double> resample_periodic(const std::vector<double>& x, const std::vector<double>& h, double L,
                                      int n) {
  if (x.size() != h.size() || x.empty())
    throw std::invalid_argument("resample_periodic: x and h must be non-empty and of equal length");
  if (!(L > 0.0) || n < 1) throw std::invalid_argument("resample_periodic: need L > 0 and n >= 1");
  std::vector<std::pair<double, double>> pts(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) pts[i] = {x[i] - std::floor(x[i] / L) * L, h[i]};
  std::sort(pts.begin(), pts.end());
  std::vector<double> out(static_cast<std::size_t>(n));
  const std::size_t np = pts.size();
  std::size_t hi = 0;  // first point with abscissa >= xj
  for (int j = 0; j < n; ++j) {
    const double xj = j * L / n;
    while (hi < np && pts[hi].first < xj) ++hi;
    // Neighbours across the period: the left one wraps to the last point, the right to the first.
    const auto& right = hi < np ? pts[hi] : pts[0];
    const double xr = hi < np ? right.first : right.first + L;
    const auto& left = hi > 0 ? pts[hi - 1] : pts[np - 1];
    const double xl = hi > 0 ? left.first : left.first - L;
    const double span = xr - xl;
    out[j] = span > 0.0 ? left.second + (right.second - left.second) * (xj - xl) / span : right.second;
  }
  return out;
}

}  // namespace granmix
