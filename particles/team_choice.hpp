// Whether the cores a run is lent help it. A sweep point given the cores that finished points
// freed (app/run/thread_share.hpp) may find them taken by other work; there the step loop's
// spinning barriers make two threads many times slower than one (measured: 15× on the 2-core VM
// beside two other busy processes). The chooser keeps each team size's latest measured step rate
// and, when a larger team runs slower than a smaller one did in two stretches in a row, holds the
// smaller one for a while before it tries the larger again. The first stretch after a change of
// team is not counted: it pays the change (the list split, the threads' first balance), and the
// VM's vCPUs change speed for seconds at a time. The team size changes no result, only the speed.
#pragma once
#include <vector>

namespace granmix {

class TeamChooser {
 public:
  // The team for the next stretch of steps, at most `allowed` (≥ 1) threads; now_s: any clock, s.
  int choose(int allowed, double now_s) const;
  // The step rate a stretch on `team` threads reached, measured at now_s.
  void record(int team, double steps_per_s, double now_s);

  static constexpr double kSlower = 0.9;    // a larger team below 0.9× a smaller one's rate loses
  static constexpr double kHold_s = 30.0;   // how long the smaller team is kept before a retry
  static constexpr double kStale_s = 60.0;  // rates older than this are not compared

 private:
  struct Rate {
    double steps_per_s = 0, at_s = 0;  // steps_per_s 0: not measured
  };
  std::vector<Rate> rates_;  // by team size
  int last_team_ = 0;        // the team of the last stretch recorded
  int losses_ = 0;           // stretches in a row the larger team lost
  int held_team_ = 0;        // > 0: at most this many threads until hold_until_s_
  double hold_until_s_ = 0;
};

}  // namespace granmix
