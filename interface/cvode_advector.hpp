// Integrators of the 2N marker ODEs dX_i/dt = Δv(t) tanh(Y_i/δ), dY_i/dt = c sin(kX_i) (paper
// Eq. 1). Unknowns are interleaved X0,Y0,X1,Y1,…, so the Jacobian is block diagonal with 2×2 blocks
// [[0, Δv sech²(Y/δ)/δ], [ck cos kX, 0]]: CVODE BDF's Newton matrix holds just those blocks (O(N)).
// CVODE Adams uses fixed-point iteration; GSL odeiv2 (rk8pd, msbdf) is an independent cross-check.
#pragma once
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "continuum/kinematic_field.hpp"

namespace granmix {

// A step failure, too much work, a non-finite state: the run stops with this message.
struct IntegrationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct IntegratorStats {
  long steps = 0;      // accepted steps
  long rhs_evals = 0;  // right-hand-side evaluations (including those for difference quotients)
};

class MarkerIntegrator {
 public:
  virtual ~MarkerIntegrator() = default;
  // Starts (or restarts, after remeshing) from state y = [X0,Y0,X1,Y1,…] at time t0. The marker
  // count may change between resets. Counters keep accumulating.
  virtual void reset(double t0, const std::vector<double>& y) = 0;
  // Integrates to tout (> current time) and writes the state there into y. Throws
  // IntegrationError on failure (y then holds the last good state and time() its time).
  virtual void advance(double tout, std::vector<double>& y) = 0;
  virtual double time() const = 0;
  virtual IntegratorStats stats() const = 0;
  virtual std::string name() const = 0;
};

struct IntegratorOptions {
  double rtol = 1e-8;
  double atol = 1e-10;       // cm
  long max_steps = 1000000;  // per advance() call
  double max_step = 0;       // s; 0 → no limit
};

// "bdf" | "adams" (CVODE) | "rk8pd" | "msbdf" (GSL). Throws std::invalid_argument for others.
std::unique_ptr<MarkerIntegrator> make_integrator(const std::string& method, const KinematicField& field,
                                                  const IntegratorOptions& options);
const std::vector<std::string>& integrator_methods();

// CVODE with BDF + Newton (analytic Jacobian; the Newton matrix's 2×2 marker blocks inverted in
// closed form), or Adams + fixed-point iteration.
class CvodeAdvector final : public MarkerIntegrator {
 public:
  enum class Method { bdf, adams };
  CvodeAdvector(const KinematicField& field, Method method, const IntegratorOptions& options);
  ~CvodeAdvector() override;
  CvodeAdvector(const CvodeAdvector&) = delete;
  CvodeAdvector& operator=(const CvodeAdvector&) = delete;

  void reset(double t0, const std::vector<double>& y) override;
  void advance(double tout, std::vector<double>& y) override;
  double time() const override { return t_; }
  IntegratorStats stats() const override;
  std::string name() const override { return method_ == Method::bdf ? "bdf" : "adams"; }

  struct Impl;  // SUNDIALS handles; public only for the C callbacks in the .cpp

 private:
  KinematicField field_;
  Method method_;
  IntegratorOptions options_;
  double t_ = 0;
  IntegratorStats done_;  // counts from solvers already released by a resize
  std::unique_ptr<Impl> impl_;
};

// GSL odeiv2 driver with rk8pd (explicit Runge–Kutta–Prince–Dormand 8(9)) or msbdf (variable-order
// BDF; GSL needs the Jacobian as a dense 2N×2N matrix, so keep N modest for this cross-check).
class GslAdvector final : public MarkerIntegrator {
 public:
  enum class Method { rk8pd, msbdf };
  GslAdvector(const KinematicField& field, Method method, const IntegratorOptions& options);
  ~GslAdvector() override;
  GslAdvector(const GslAdvector&) = delete;
  GslAdvector& operator=(const GslAdvector&) = delete;

  void reset(double t0, const std::vector<double>& y) override;
  void advance(double tout, std::vector<double>& y) override;
  double time() const override { return t_; }
  IntegratorStats stats() const override;
  std::string name() const override { return method_ == Method::rk8pd ? "rk8pd" : "msbdf"; }

  struct Impl;

 private:
  KinematicField field_;
  Method method_;
  IntegratorOptions options_;
  double t_ = 0;
  IntegratorStats stats_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granmix
