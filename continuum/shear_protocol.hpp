// Shear protocols Δv(t) (cm/s): the relative bulk velocity of the two species that drives the
// kinematic interface model v_X = Δv(t) tanh(Y/δ), v_Y = c sin(kX) (paper Eq. 1). A protocol is a
// sum of terms: constant Δv0 (inclined tray), U sin(2πνt + φ) (vibrated tray, paper: U = 2πAν),
// and tabulated samples (e.g. the Δv(t) a DEM run measures) interpolated with GSL.
#pragma once
#include <memory>
#include <string>
#include <vector>

namespace granmix {

enum class TableInterp { linear, steffen };

class ShearProtocol {
 public:
  // The zero protocol (no terms): Δv = 0.
  ShearProtocol() = default;

  // Δv(t) = dv0 (cm/s).
  static ShearProtocol constant(double dv0);
  // Δv(t) = U sin(2πνt + φ): U amplitude (cm/s), nu frequency (Hz, cycles per second, so the
  // angular frequency is 2πν), phase φ (rad).
  static ShearProtocol oscillating(double U, double nu, double phase = 0.0);
  // Δv(t) interpolated through samples (t_i, dv_i), t in s, dv in cm/s. Needs ≥ 2 rows (≥ 3 for
  // steffen), strictly increasing finite times and finite values; throws std::invalid_argument.
  // Outside [t_0, t_last] the end value is held.
  static ShearProtocol table(std::vector<double> t, std::vector<double> dv,
                             TableInterp interp = TableInterp::linear);
  // Reads a CSV with a header line (e.g. the DEM's series.csv: t, ..., delta_v). The time column is
  // the one named "t" (or "time"), else the first; `column` names the Δv column. Errors
  // (std::invalid_argument) name the file and line.
  static ShearProtocol from_csv(const std::string& path, const std::string& column = "delta_v",
                                TableInterp interp = TableInterp::linear);

  // Sum of protocols.
  ShearProtocol& operator+=(const ShearProtocol& other);
  friend ShearProtocol operator+(ShearProtocol a, const ShearProtocol& b) { return a += b; }

  double operator()(double t) const;  // cm/s
  // An upper bound on |Δv(t)| over all t (sum of the terms' bounds), cm/s.
  double bound() const;
  // Largest frequency present (Hz; 0 without oscillating terms): sets the output resolution.
  double max_frequency() const;
  bool empty() const { return terms_.empty(); }
  std::size_t term_count() const { return terms_.size(); }
  // True when Δv does not depend on t (no oscillating or table terms).
  bool is_constant() const;

 private:
  struct Table;  // samples + GSL interpolation object, shared read-only between copies
  enum class Kind { constant, oscillating, table };
  struct Term {
    Kind kind = Kind::constant;
    double a = 0, nu = 0, phase = 0;  // constant: a = dv0; oscillating: a = U
    std::shared_ptr<const Table> table;
  };
  std::vector<Term> terms_;
};

}  // namespace granmix
