// The Station screen (1): the rig, the store and the stop.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "app/console/screens/screen_text.hpp"

namespace bc::app::console {

std::string StationScreen::Refusal(Action action, const StationSnapshot& s) const {
  return action == Action::kHome ? Busy(s) : "";
}

KeyResult StationScreen::HandleKey(Action action, const StationSnapshot& s,
                                   std::vector<Command>& out) {
  if (action == Action::kHome && Refusal(action, s).empty()) {
    out.push_back(cmd::Home{});
    return KeyResult::Changed();
  }
  return KeyResult::Unchanged();
}

View StationScreen::Draw(const StationSnapshot& s) const {
  View v;
  v.lines.emplace_back("Station", Style::kHeading);
  v.lines.push_back(Line("arm     ", Style::kDim).Add(s.arm));
  v.lines.push_back(Line("camera  ", Style::kDim).Add(s.camera));
  v.lines.push_back(Line("teleop  ", Style::kDim).Add(s.teleop));
  v.lines.push_back(Line("store   ", Style::kDim).Add(s.db_path));
  Line status("status  ", Style::kDim);
  if (s.estopped) {
    if (s.job != RigJob::kIdle) status.Add(JobText(s) + " ending  ", Style::kWarn);
    status.Add(kEstopRefusal, Style::kBad);
  } else {
    status.Add(JobText(s), s.job == RigJob::kIdle ? Style::kGood : Style::kWarn);
  }
  v.lines.push_back(status);
  AddJoints(v, s);
  v.lines.emplace_back("");
  // Within the text column beside the panel at 80x24 (47 columns).
  v.lines.emplace_back("demo placement  complete discarded cut-short", Style::kHeading);
  if (s.demos.empty())
    v.lines.emplace_back("  none yet: record some on the Collect screen (2)", Style::kDim);
  for (const PlacementCounts& c : s.demos) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "  %-13s %8d %9d %9d%s", c.placement.c_str(), c.complete,
                  c.discarded, CutShort(c, s), Recording(c, s) ? " +1" : "");
    v.lines.emplace_back(buf);
  }
  v.lines.emplace_back(
      "models " + std::to_string(s.models.size()) + "   trials " + std::to_string(s.trial_total),
      Style::kHeading);
  const std::size_t shown = std::min<std::size_t>(s.models.size(), 3);
  for (std::size_t i = s.models.size() - shown; i < s.models.size(); ++i) {
    v.lines.emplace_back("  " + ModelLine(s.models[i]));
  }
  if (!s.recent_trials.empty()) {
    v.lines.emplace_back("  last " + TrialLine(s.recent_trials.back()),
                         OutcomeStyle(s.recent_trials.back().outcome));
  }
  AddFault(v, s);
  v.images.push_back({"live camera", s.live, s.live_version});
  return v;
}

}  // namespace bc::app::console
