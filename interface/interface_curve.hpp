// A periodic chain of markers (X_i, Y_i) (cm) representing the interface between the two species
// in the kinematic model (paper Eq. 1). X is unwrapped: the chain closes from the last marker to
// (X_0 + L, Y_0), so curls and overhangs are representable; Y(X) need not be single-valued.
#pragma once
#include <string>
#include <vector>

namespace granmix {

struct InterfaceCurve {
  double L = 0;     // cm, period in X
  double time = 0;  // s
  std::vector<double> X, Y;
  // Lagrangian labels (material_curve.hpp), increasing along the chain, or empty: label[i] is
  // the parameter on the initial curve of the material point marker i stands for; label[0] +
  // label_span continues the chain one period on (X + L).
  std::vector<double> label;
  double label_span = 0;

  std::size_t size() const { return X.size(); }

  // N markers equally spaced on [0, L) at height Y = y0.
  static InterfaceCurve flat(double L, int markers, double y0 = 0.0);
  // Y = amplitude sin(wavenumber X) (+ y0). wavenumber in 1/cm (should be 2πn/L to be periodic).
  static InterfaceCurve sine(double L, int markers, double amplitude, double wavenumber, double y0 = 0.0);
  // A CSV of X,Y (cm), one marker a line, an optional header; markers in chain order over one
  // period. Throws std::invalid_argument naming file and line.
  static InterfaceCurve from_file(const std::string& path, double L);
};

double amplitude(const InterfaceCurve& c);  // (max Y − min Y)/2, cm
// |Fourier coefficient| of Y along the chain at k_n = 2πn/L, normalised so that Y = ε sin(k_n X)
// gives ε: (2/L)|∮ Y e^{−i k_n X} dX| by the trapezoid rule over the segments.
double mode_amplitude(const InterfaceCurve& c, int n = 1);
double length(const InterfaceCurve& c);  // arc length of one period (polygon), cm
// Signed area between the curve and Y = 0 over one period, ∮ Y dX along the polygon (cm²).
double signed_area(const InterfaceCurve& c);
// Length of segment i (from marker i to i+1, the last one closing onto marker 0 + L), cm.
double segment_length(const InterfaceCurve& c, std::size_t i);
// Throws std::invalid_argument unless the curve has ≥ 3 markers, finite coordinates, L > 0.
void validate(const InterfaceCurve& c);

}  // namespace granmix
