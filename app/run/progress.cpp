#include "app/run/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace granmix {

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)), quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(double t, double t_end, double rate, const char* rate_unit, const std::string& note) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  // In place on a terminal (4 updates/s at most); a new line every 10 s in a log.
  if (since_last < (tty_ ? 0.25 : 10.0)) return;
  last_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double frac = t_end > 0 ? std::clamp(t / t_end, 0.0, 1.0) : 1.0;
  const double eta = frac > 1e-9 ? wall * (1.0 - frac) / frac : 0.0;
  char rate_text[64] = "";
  if (rate > 0 && std::isfinite(rate)) std::snprintf(rate_text, sizeof rate_text, "  %.3g %s", rate, rate_unit);
  char text[256];
  const int full = std::snprintf(text, sizeof text, "%s: t = %.4g / %.4g s (%3.0f%%)%s  ETA %.0f s%s",
                                 label_.c_str(), t, t_end, 100.0 * frac, rate_text, eta, note.c_str());
  const int len = std::min(full, static_cast<int>(sizeof text) - 1);  // what was written
  // In place: blanks over what a longer line before (e.g. with a note) left.
  const int pad = tty_ ? std::max(0, width_ - len) : 0;
  width_ = std::max(width_, len);
  std::fprintf(stderr, "%s%s%*s%s", tty_ ? "\r" : "", text, pad, "", tty_ ? "" : "\n");
  std::fflush(stderr);
  shown_ = true;
}

void Progress::done() {
  if (!quiet_ && tty_ && shown_) std::fputc('\n', stderr);
  shown_ = false;
  width_ = 0;
}

}  // namespace granmix
