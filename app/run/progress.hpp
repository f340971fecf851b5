// A progress line on stderr: simulated time, rate and ETA. On a terminal it updates in place;
// otherwise (logs, batch jobs) it prints one line every ~10 s. Quiet mode prints nothing.
#pragma once
#include <chrono>
#include <string>

namespace granmix {

class Progress {
 public:
  Progress(std::string label, bool quiet);
  // t, t_end in simulated seconds; rate in the unit named by rate_unit (e.g. "steps/s"); note is
  // appended to the line (e.g. how far a model beside the DEM is).
  void update(double t, double t_end, double rate = 0.0, const char* rate_unit = "steps/s",
              const std::string& note = "");
  void done();  // ends the in-place line

 private:
  std::string label_;
  bool quiet_, tty_, shown_ = false;
  int width_ = 0;  // of the longest line shown in place
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace granmix
