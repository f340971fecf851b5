#include "particles/team_choice.hpp"

#include <algorithm>

namespace granmix {

int TeamChooser::choose(int allowed, double now_s) const {
  allowed = std::max(1, allowed);
  if (held_team_ > 0 && now_s < hold_until_s_) return std::min(held_team_, allowed);
  return allowed;
}

void TeamChooser::record(int team, double steps_per_s, double now_s) {
  if (team < 1 || !(steps_per_s > 0)) return;
  const bool changed = team != last_team_;
  last_team_ = team;
  if (changed) {  // (the stretch paid the change of team; losses count in a row on one team)
    losses_ = 0;
    return;
  }
  if (rates_.size() <= static_cast<std::size_t>(team)) rates_.resize(static_cast<std::size_t>(team) + 1);
  rates_[static_cast<std::size_t>(team)] = {steps_per_s, now_s};
  // The best recent smaller team: if it was clearly faster, hold it.
  int best = 0;
  double best_rate = 0;
  for (int k = 1; k < team; ++k) {
    const Rate& r = rates_[static_cast<std::size_t>(k)];
    if (now_s - r.at_s <= kStale_s && r.steps_per_s > best_rate) {  // (0: never measured)
      best = k;
      best_rate = r.steps_per_s;
    }
  }
  losses_ = best > 0 && steps_per_s < kSlower * best_rate ? losses_ + 1 : 0;
  if (losses_ >= 2) {
    held_team_ = best;
    hold_until_s_ = now_s + kHold_s;
    losses_ = 0;
  }
}

}  // namespace granmix
