// The stripe wavelength lambda of the late stage of a run (paper, Fig. 3b, c). The stripe spectrum
// S(k_m) of c(x) (spectrum.hpp: the variance of the heavy fraction across y carried by mode m,
// k_m = 2 pi m / Lx) is averaged over the frames of the late window and the noise floor S0 is
// taken off: the same spectrum of the same grains shuffled among their places, each with its
// species and radius (a random mixture at the same positions), averaged over a few labellings per
// frame. The peak is
// located between the grid modes by a parabola through log(S - S0) at the three modes around the
// largest, m*, and
//   lambda = Lx / m*            (cm; the period of the pattern, one heavy and one light stripe),
//   lambda_moment = 2 pi / <k>  with <k> the first moment of max(0, S - S0) over k > 0.
// A pattern with a non-integer number of periods over Lx (stripes with a defect at the seam)
// thus gives its own period rather than the nearest Lx/m.
// Detection: in one frame of a random mixture each mode's S is an exponential variable of mean
// <S0>, and S0, the mean of K = shuffles × frames labellings, is <S0> times a Gamma(K, 1/K)
// variable, so S / S0 passes t with chance (1 + t / K)^-K. A peak counts only where that chance,
// times the M modes, is below false_alarm: S / S0 > K ((M / false_alarm)^(1/K) - 1) (→ ln(M /
// false_alarm) for many labellings). A random mixture then reports a wavelength in at most a
// fraction false_alarm of runs. The threshold is one frame's, not that of an average over n
// independent frames, because the window's frames are not independent draws of the labels'
// noise: a blocked (glassy) state shows the same configuration in every frame, and a fluid's long
// modes persist over many frames. The label noise of many grains is Gaussian, so the window's
// average is a weighted sum of independent exponentials (weights adding to one), and this far
// out in the tail (S / S0 above ≈ 2; here 10–14) such a sum passes less often than one of them.
// M counts the modes searched: m = 1 .. floor((nx - 1) / 2) (on an even grid of nx points the
// Nyquist mode m = nx/2 is left out).
#pragma once
#include <limits>
#include <vector>

#include "particles/configuration.hpp"

namespace granmix {

struct WavelengthParams {
  int heavy_species = 0;
  double kernel_width = 1.0;  // cm, 1D Gaussian kernel of the stripe profile
  double cell = 0.5;          // cm, profile grid spacing (nx = round(Lx / cell))
  double window = 0.25;       // the late window: the last fraction of the run's duration
  int shuffles = 4;           // labellings per frame for the noise floor
  double false_alarm = 0.01;  // chance that a random mixture shows a peak
};

struct StripeWavelength {
  bool ok = false;                    // a peak stands above the floor (else no wavelength is reported)
  int frames = 0;                     // frames in the late window
  double t_begin = 0.0, t_end = 0.0;  // s, the window
  double peak_mode = 0.0;             // m*, between grid modes
  double lambda = 0.0;                // cm, Lx / m*
  // cm, jackknife over the window's frames (not over seeds); NaN where not measured (fewer than
  // 3 frames, or a frame without which no peak is detected)
  double lambda_frames_err = std::numeric_limits<double>::quiet_NaN();
  double lambda_moment = 0.0;         // cm
  double peak_signal_to_noise = 0.0;  // (S - S0) / S0 at the largest mode
  double detection_threshold = 0.0;   // the (S - S0) / S0 a peak needed
  std::vector<double> k, S, S_floor;  // 1/cm and fraction^2, m = 1..nx/2
};

// The peak of S - S0 on the grid k_m = 2 pi m / L (S, S_floor indexed m - 1, m = 1 .. nx/2 for
// a profile of nx = grid_points samples), S averaged over `frames` frames and S_floor over
// params.shuffles labellings of each (the threshold's K).
StripeWavelength wavelength_from_spectra(const std::vector<double>& S, const std::vector<double>& S_floor,
                                         double L, int grid_points, int frames, const WavelengthParams& params);

// frames of one run in time order. Deterministic: the labellings come from a fixed seed per frame.
StripeWavelength stripe_wavelength(const std::vector<Configuration>& frames, const WavelengthParams& params);

}  // namespace granmix
