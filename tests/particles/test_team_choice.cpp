// TeamChooser on synthetic step rates: a larger team slower than a smaller one is left for the
// hold time, then tried again; a faster one is kept; stale rates are not compared.
#include <catch2/catch.hpp>

#include "particles/team_choice.hpp"

using granmix::TeamChooser;

TEST_CASE("the team chooser keeps the faster team and retries the larger one after the hold", "[threads]") {
  TeamChooser c;
  CHECK(c.choose(2, 0.0) == 2);  // nothing measured: what is allowed
  c.record(1, 1000.0, 1.0);      // one thread: 1000 steps/s
  CHECK(c.choose(2, 1.0) == 2);
  c.record(2, 1500.0, 2.0);  // two threads faster: kept
  CHECK(c.choose(2, 2.5) == 2);
  c.record(2, 200.0, 3.0);  // the second core taken by other work: 5x slower than one thread
  CHECK(c.choose(2, 3.1) == 1);
  CHECK(c.choose(2, 3.0 + TeamChooser::kHold_s - 0.1) == 1);
  CHECK(c.choose(1, 3.5) == 1);
  CHECK(c.choose(2, 3.0 + TeamChooser::kHold_s + 0.1) == 2);  // tried again
  // Within 10 % of the smaller team's rate: not a loss (the VM's phases move rates that much).
  TeamChooser d;
  d.record(1, 1000.0, 0.0);
  d.record(2, 950.0, 1.0);
  CHECK(d.choose(2, 1.5) == 2);
  // A smaller team's rate older than kStale_s says nothing about now.
  TeamChooser e;
  e.record(1, 1000.0, 0.0);
  e.record(2, 200.0, TeamChooser::kStale_s + 1.0);
  CHECK(e.choose(2, TeamChooser::kStale_s + 2.0) == 2);
  // Never more than allowed, never fewer than one.
  CHECK(e.choose(0, 0.0) == 1);
  CHECK(c.choose(3, 3.2) == 1);
}
