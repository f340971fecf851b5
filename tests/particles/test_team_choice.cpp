// TeamChooser on synthetic step rates: a larger team slower than a smaller one in two stretches
// in a row is left for the hold time, then tried again; a faster one is kept; the first stretch
// after a change of team and stale rates are not compared.
#include <catch2/catch.hpp>

#include "particles/team_choice.hpp"

using granmix::TeamChooser;

TEST_CASE("the team chooser keeps the faster team and retries the larger one after the hold", "[threads]") {
  TeamChooser c;
  CHECK(c.choose(2, 0.0) == 2);  // nothing measured: what is allowed
  c.record(1, 900.0, 0.5);       // the first stretch on one thread: not counted
  c.record(1, 1000.0, 1.0);      // one thread: 1000 steps/s
  CHECK(c.choose(2, 1.0) == 2);
  c.record(2, 100.0, 1.5);  // the first stretch on two: not counted, however slow
  CHECK(c.choose(2, 1.6) == 2);
  c.record(2, 1500.0, 2.0);  // two threads faster: kept
  CHECK(c.choose(2, 2.5) == 2);
  c.record(2, 200.0, 3.0);       // the second core taken by other work: 5x slower than one thread,
  CHECK(c.choose(2, 3.1) == 2);  // once: a vCPU's slow phase, perhaps
  c.record(2, 200.0, 3.2);       // twice in a row: one thread for the hold time
  CHECK(c.choose(2, 3.3) == 1);
  CHECK(c.choose(2, 3.2 + TeamChooser::kHold_s - 0.1) == 1);
  CHECK(c.choose(1, 3.5) == 1);
  CHECK(c.choose(2, 3.2 + TeamChooser::kHold_s + 0.1) == 2);  // tried again
  // Within 10 % of the smaller team's rate: not a loss (the VM's phases move rates that much).
  TeamChooser d;
  for (double t : {0.0, 0.5}) d.record(1, 1000.0, t);
  for (double t : {1.0, 1.5, 2.0}) d.record(2, 950.0, t);
  CHECK(d.choose(2, 2.5) == 2);
  // A loss, then a win: the count starts again.
  TeamChooser w;
  for (double t : {0.0, 0.5}) w.record(1, 1000.0, t);
  w.record(2, 1.0, 1.0);     // (after the change)
  w.record(2, 200.0, 1.5);   // a loss
  w.record(2, 1500.0, 2.0);  // a win
  w.record(2, 200.0, 2.5);   // one loss again
  CHECK(w.choose(2, 2.6) == 2);
  // A loss, a change of team and back, one loss: not two in a row (the other team's stretch
  // came between them).
  TeamChooser b;
  for (double t : {0.0, 0.5}) b.record(1, 1000.0, t);
  b.record(2, 1.0, 1.0);    // (after the change)
  b.record(2, 200.0, 1.5);  // a loss
  b.record(1, 900.0, 2.0);  // one thread for a stretch (fewer cores lent), not counted
  b.record(2, 1.0, 2.5);    // (after the change)
  b.record(2, 200.0, 3.0);  // one loss since the change
  CHECK(b.choose(2, 3.1) == 2);
  b.record(2, 200.0, 3.5);  // the second in a row
  CHECK(b.choose(2, 3.6) == 1);
  // A smaller team's rate older than kStale_s says nothing about now.
  TeamChooser e;
  for (double t : {0.0, 0.5}) e.record(1, 1000.0, t);
  for (double t : {1.0, 2.0, 3.0}) e.record(2, 200.0, TeamChooser::kStale_s + t);
  CHECK(e.choose(2, TeamChooser::kStale_s + 4.0) == 2);
  // Never more than allowed, never fewer than one.
  CHECK(e.choose(0, 0.0) == 1);
  CHECK(c.choose(3, 3.3) == 1);
}
