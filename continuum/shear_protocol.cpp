// Shear protocols Δv(t) for the kinematic interface model (paper Eq. 1): constant, oscillating
// U sin(2πνt + φ) and GSL-interpolated tables, summed term by term.
#include "continuum/shear_protocol.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace granmix {

namespace {
struct InterpDeleter {
  void operator()(gsl_interp* p) const { gsl_interp_free(p); }
};

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (std::isspace(static_cast<unsigned char>(s[a])) || s[a] == '"')) ++a;
  while (b > a && (std::isspace(static_cast<unsigned char>(s[b - 1])) || s[b - 1] == '"')) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_double(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}
}  // namespace

struct ShearProtocol::Table {
  std::vector<double> t, dv;
  std::unique_ptr<gsl_interp, InterpDeleter> interp;
  double eval(double x) const {
    if (x <= t.front()) return dv.front();
    if (x >= t.back()) return dv.back();
    // x is inside the table, so gsl_interp_eval cannot signal a domain error.
    return gsl_interp_eval(interp.get(), t.data(), dv.data(), x, nullptr);
  }
  double max_abs() const {
    double m = 0;
    for (double v : dv) m = std::max(m, std::fabs(v));
    return m;
  }
};

ShearProtocol ShearProtocol::constant(double dv0) {
  if (!std::isfinite(dv0)) throw std::invalid_argument("constant shear: dv0 must be finite");
  ShearProtocol p;
  p.terms_.push_back({Kind::constant, dv0, 0, 0, nullptr});
  return p;
}

ShearProtocol ShearProtocol::oscillating(double U, double nu, double phase) {
  if (!std::isfinite(U) || !std::isfinite(nu) || !std::isfinite(phase))
    throw std::invalid_argument("oscillating shear: U, nu and phase must be finite");
  if (nu < 0) throw std::invalid_argument("oscillating shear: nu must be >= 0 Hz");
  ShearProtocol p;
  p.terms_.push_back({Kind::oscillating, U, nu, phase, nullptr});
  return p;
}

ShearProtocol ShearProtocol::table(std::vector<double> t, std::vector<double> dv, TableInterp interp) {
  if (t.size() != dv.size())
    throw std::invalid_argument("shear table: " + std::to_string(t.size()) + " times but " +
                                std::to_string(dv.size()) + " values");
  const std::size_t need = interp == TableInterp::steffen ? 3 : 2;
  if (t.size() < need)
    throw std::invalid_argument("shear table: needs at least " + std::to_string(need) + " rows for " +
                                (interp == TableInterp::steffen ? "steffen" : "linear") +
                                " interpolation, got " + std::to_string(t.size()));
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(dv[i]))
      throw std::invalid_argument("shear table: row " + std::to_string(i + 1) + " is not finite");
    if (i > 0 && !(t[i] > t[i - 1]))
      throw std::invalid_argument(
          "shear table: row " + std::to_string(i + 1) + ": time " + std::to_string(t[i]) +
          (t[i] == t[i - 1] ? " repeats" : " is smaller than") + " the previous time " +
          std::to_string(t[i - 1]) + " (times must be strictly increasing)");
  }
  auto tab = std::make_shared<Table>();
  tab->t = std::move(t);
  tab->dv = std::move(dv);
  const gsl_interp_type* type = interp == TableInterp::steffen ? gsl_interp_steffen : gsl_interp_linear;
  tab->interp.reset(gsl_interp_alloc(type, tab->t.size()));
  if (!tab->interp) throw std::runtime_error("shear table: gsl_interp_alloc failed");
  const int rc = gsl_interp_init(tab->interp.get(), tab->t.data(), tab->dv.data(), tab->t.size());
  if (rc != GSL_SUCCESS)
    throw std::invalid_argument(std::string("shear table: gsl_interp_init failed: ") + gsl_strerror(rc));
  ShearProtocol p;
  p.terms_.push_back({Kind::table, 0, 0, 0, std::move(tab)});
  return p;
}

ShearProtocol ShearProtocol::from_csv(const std::string& path, const std::string& column,
                                      TableInterp interp) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open shear table");
  std::string line;
  int lineno = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    header = split_csv(line);
    break;
  }
  if (header.empty()) throw std::invalid_argument(path + ": empty shear table (no header line)");
  const std::string where_header = path + ":" + std::to_string(lineno);
  int tcol = 0, vcol = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "t" || header[i] == "time") tcol = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == column) vcol = static_cast<int>(i);
  if (vcol < 0) {
    std::string names;
    for (const auto& h : header) names += (names.empty() ? "" : ", ") + h;
    throw std::invalid_argument(where_header + ": no column '" + column + "' in header (" + names + ")");
  }
  if (vcol == tcol)
    throw std::invalid_argument(where_header + ": column '" + column + "' is the time column");
  std::vector<double> t, dv;
  std::vector<int> lines;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const auto cells = split_csv(line);
    const std::string where = path + ":" + std::to_string(lineno);
    if (cells.size() <= static_cast<std::size_t>(std::max(tcol, vcol)))
      throw std::invalid_argument(where + ": expected " + std::to_string(header.size()) + " columns, found " +
                                  std::to_string(cells.size()));
    double tv = 0, v = 0;
    if (!parse_double(cells[tcol], &tv) || !std::isfinite(tv))
      throw std::invalid_argument(where + ": time '" + cells[tcol] + "' is not a finite number");
    if (!parse_double(cells[vcol], &v) || !std::isfinite(v))
      throw std::invalid_argument(where + ": " + column + " '" + cells[vcol] + "' is not a finite number");
    if (!t.empty() && !(tv > t.back()))
      throw std::invalid_argument(where + ": time " + cells[tcol] +
                                  (tv == t.back()
                                       ? " repeats the previous row"
                                       : " is smaller than the previous row's " + std::to_string(t.back())) +
                                  " (times must be strictly increasing)");
    t.push_back(tv);
    dv.push_back(v);
  }
  try {
    return table(std::move(t), std::move(dv), interp);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

ShearProtocol& ShearProtocol::operator+=(const ShearProtocol& other) {
  terms_.insert(terms_.end(), other.terms_.begin(), other.terms_.end());
  return *this;
}

double ShearProtocol::operator()(double t) const {
  constexpr double two_pi = 6.283185307179586476925286766559;
  double v = 0;
  for (const Term& term : terms_) {
    switch (term.kind) {
      case Kind::constant:
        v += term.a;
        break;
      case Kind::oscillating:
        v += term.a * std::sin(two_pi * term.nu * t + term.phase);
        break;
      case Kind::table:
        v += term.table->eval(t);
        break;
    }
  }
  return v;
}

double ShearProtocol::bound() const {
  double b = 0;
  for (const Term& term : terms_) b += term.kind == Kind::table ? term.table->max_abs() : std::fabs(term.a);
  return b;
}

double ShearProtocol::max_frequency() const {
  double f = 0;
  for (const Term& term : terms_)
    if (term.kind == Kind::oscillating) f = std::max(f, term.nu);
  return f;
}

bool ShearProtocol::is_constant() const {
  for (const Term& term : terms_)
    if (term.kind != Kind::constant) return false;
  return true;
}

}  // namespace granmix
