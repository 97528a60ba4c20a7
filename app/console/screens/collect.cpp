// The Collect screen (2): placement and bench, recording, keep or discard.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "app/console/screens/screen_text.hpp"

namespace bc::app::console {

namespace {
/// Teleop keys: which joint each drives, and which way (+ = the joint's
/// positive direction, engine/types.hpp).
struct JointKey {
  Action action;
  int joint;
  int sign;
};
constexpr JointKey kJointKeys[] = {
    {Action::kBaseLeft, 0, +1},         {Action::kBaseRight, 0, -1},
    {Action::kShoulderFwd, 1, +1},      {Action::kShoulderBack, 1, -1},
    {Action::kElbowDown, 2, +1},        {Action::kElbowUp, 2, -1},
    {Action::kWristDown, 3, +1},        {Action::kWristUp, 3, -1},
    {Action::kRotateLeft, 4, +1},       {Action::kRotateRight, 4, -1},
    {Action::kGripClose, kGripper, +1}, {Action::kGripOpen, kGripper, -1},
};

bool IsJointKey(Action a) {
  for (const JointKey& k : kJointKeys) {
    if (k.action == a) return true;
  }
  return false;
}

constexpr int kSides = 2;  // PlacementChoices: left, right, then the intermediate offsets

/// Why a demo with these closures would teach the wrong thing ("never
/// closed", "closed only off centre"), or empty. `centred` < 0: nothing
/// can tell where the plant was (the real arm): only a closure is asked for.
std::string NotClosedCentred(int closures, int centred) {
  if (closures == 0) return "never closed";
  if (centred == 0) return "closed only off centre";
  return "";
}
}  // namespace

std::string CollectScreen::Refusal(Action action, const StationSnapshot& s) const {
  const bool recording = s.job == RigJob::kRecording;
  switch (action) {
    case Action::kRecord:
    case Action::kExpertDemo:
      if (!Busy(s).empty()) return Busy(s);
      if (action == Action::kExpertDemo && !s.sim) return "e needs the simulator: r records here";
      return "";
    case Action::kStopKeep:
    case Action::kDiscardRerecord:
      return recording ? "" : "not recording: r starts a demo";
    case Action::kNextPlacement:
    case Action::kPickOffset:
      return recording ? "recording: the placement changes after Enter or d" : "";
    case Action::kNextBench:
      if (!s.sim) return "the bench is the simulator's: the real arm records its own";
      return recording ? "recording: the bench changes after Enter or d" : "";
    case Action::kHome:
      return Busy(s);
    case Action::kExcludeDemo:
      if (recording) return "recording: keep it first";
      if (!s.last_demo) return "no demo yet this session";
      return "";
    case Action::kReplayDemo:
      if (recording) return "recording: keep it first";
      if (!s.last_demo) return "no demo yet this session";
      if (s.last_demo->frame_count == 0) return "the last demo has no frames to replay";
      return Busy(s);
    default:
      if (IsJointKey(action) && !recording) return "not recording: r starts a demo";
      return "";
  }
}

bool CollectScreen::Observe(const StationSnapshot& s) {
  const std::optional<std::int64_t> id =
      s.last_demo ? std::optional<std::int64_t>(s.last_demo->id) : std::nullopt;
  const bool first = !seen_any_;
  seen_any_ = true;
  if (first && placement_ < kSides) {
    // A new session goes on where the store is: the side with fewer
    // complete demos next (left on a tie), not always left.
    int left = 0, right = 0;
    for (const PlacementCounts& c : s.demos) {
      if (c.placement == PlacementLabel(-1.0)) left = c.complete;
      if (c.placement == PlacementLabel(1.0)) right = c.complete;
    }
    const int side = right < left ? 1 : 0;
    seen_demo_ = id;
    if (side != placement_) {
      placement_ = side;
      return true;
    }
    return false;
  }
  if (id == seen_demo_) return false;
  seen_demo_ = id;
  // After keep: next side. Only a demo kept in this session moves it.
  if (first || !s.last_demo || s.last_demo->status != DemoStatus::kComplete) return false;
  if (placement_ >= kSides || s.last_demo->placement != PlacementLabel(offset())) return false;
  placement_ = 1 - placement_;
  return true;
}

KeyResult CollectScreen::HandleKey(Action action, const StationSnapshot& s,
                                   std::vector<Command>& out) {
  if (!Refusal(action, s).empty()) return KeyResult::Unchanged();
  const int choices = static_cast<int>(PlacementChoices().size());
  switch (action) {
    case Action::kRecord:
    case Action::kExpertDemo:
      out.push_back(cmd::StartRecording{offset(), action == Action::kExpertDemo});
      return KeyResult::Changed();
    case Action::kStopKeep:
      // A demo that never closed on the centred plant teaches the wrong
      // thing: asked first (kept only on y).
      if (const std::string why = NotClosedCentred(s.closures, s.centred_closures); !why.empty()) {
        out.push_back(
            cmd::Ask{{Question::Kind::kKeepUnclosed, "demo " + why + ": keep it anyway? y/n",
                      "still recording: centre the plant, c closes once, Enter keeps"}});
        return KeyResult::Changed();
      }
      out.push_back(cmd::StopRecording{true, false});
      return KeyResult::Changed();  // the side follows when the kept demo is seen (Observe)
    case Action::kExcludeDemo: {
      const DemoInfo& d = *s.last_demo;
      const std::string name = "demo " + std::to_string(d.id);
      if (d.excluded) {
        cmd::Question q{Question::Kind::kIncludeDemo,
                        "include " + name + " again (train, pools, exports)? y/n",
                        name + " stays excluded"};
        q.demo_id = d.id;
        out.push_back(cmd::Ask{q});
        return KeyResult::Changed();
      }
      const std::string why = NotClosedCentred(s.last_demo_closures, s.last_demo_centred);
      cmd::Question q{Question::Kind::kExcludeDemo,
                      "exclude " + name + " from training, pools and exports" +
                          (why.empty() ? "" : " (" + why + ")") + "? y/n",
                      name + " kept as it was"};
      q.demo_id = d.id;
      q.reason = "at the console: " + (why.empty() ? std::string("the operator's judgement") : why);
      out.push_back(cmd::Ask{q});
      return KeyResult::Changed();
    }
    case Action::kReplayDemo: {
      const std::string name = "demo " + std::to_string(s.last_demo->id);
      cmd::Question q{Question::Kind::kReplayDemo,
                      "replay " + name + (s.sim ? " in the simulator" : " on the arm") +
                          ": to its start pose, then its joints at 10 Hz? y/n",
                      name + " not replayed"};
      q.demo_id = s.last_demo->id;
      out.push_back(cmd::Ask{q});
      return KeyResult::Changed();
    }
    case Action::kDiscardRerecord:
      out.push_back(cmd::StopRecording{false, true});
      return KeyResult::Changed();
    case Action::kNextPlacement:
      placement_ = placement_ == 0 ? 1 : 0;
      out.push_back(cmd::SetPlacement{offset()});
      return KeyResult::Changed();
    case Action::kPickOffset:
      placement_ = placement_ < kSides || placement_ + 1 >= choices ? kSides : placement_ + 1;
      out.push_back(cmd::SetPlacement{offset()});
      return KeyResult::Changed();
    case Action::kNextBench:
      bench_ = (bench_ + 1) % static_cast<int>(BenchChoices().size());
      out.push_back(cmd::SetBench{bench()});
      return KeyResult::Changed();
    case Action::kHome:
      out.push_back(cmd::Home{});
      return KeyResult::Changed();
    case Action::kHalt:
      out.push_back(cmd::Halt{});
      return KeyResult::Changed();
    default:
      for (const JointKey& k : kJointKeys) {
        if (k.action != action) continue;
        out.push_back(cmd::Teleop{k.joint, static_cast<double>(k.sign)});
        return KeyResult::Changed();
      }
      return KeyResult::Unchanged();
  }
}

View CollectScreen::Draw(const StationSnapshot& s) const {
  View v;
  const std::string label = PlacementLabel(offset());
  Line heading("Collect", Style::kHeading);
  heading.Add("   placement ").Add(label, Style::kSelected);
  if (s.sim) heading.Add("   bench ").Add(bench().Id(), Style::kSelected);  // what sim demos store
  v.lines.push_back(heading);
  // Two lines, each within the text column beside two panels at 80x24.
  v.lines.push_back(
      Line("        ", Style::kDim)
          .Add(placement_ < kSides ? "after keep: next side" : "after keep: stays", Style::kDim));
  v.lines.push_back(Line("        ", Style::kDim)
                        .Add(s.sim ? "n side  p offset  b bench  X excl  P replay"
                                   : "n side  p offset  X exclude  P replay",
                             Style::kDim));
  Line state("state   ", Style::kDim);
  if (s.estopped) {
    state.Add(kEstopRefusal, Style::kBad);  // never "ready" under a stop
  } else if (s.job == RigJob::kRecording) {
    state.Add("RECORDING", Style::kBad)
        .Add("  tick " + std::to_string(s.ticks) + "  " + Seconds(s.ticks * kTickSeconds));
  } else if (s.job == RigJob::kReplay) {
    state.Add("REPLAYING", Style::kWarn)
        .Add("  tick " + std::to_string(s.ticks) + "  " + Seconds(s.ticks * kTickSeconds));
  } else if (s.job == RigJob::kIdle) {
    state.Add("ready", Style::kGood);
    if (s.since_last_demo_s >= 0) state.Add("   reset timer " + Seconds(s.since_last_demo_s));
  } else {
    state.Add("busy: trial running", Style::kWarn);  // kTrial
  }
  v.lines.push_back(state);
  v.lines.push_back(Line("teleop  ", Style::kDim).Add(s.teleop));
  AddJoints(v, s);
  if (s.last_demo) {
    v.lines.push_back(Line("last    ", Style::kDim)
                          .Add(DemoLine(*s.last_demo), s.last_demo->status == DemoStatus::kComplete
                                                           ? Style::kGood
                                                           : Style::kWarn));
  }
  v.lines.emplace_back("");
  // Within the text column beside two panels at 80x24 (46 columns).
  v.lines.emplace_back("placement complete discarded cut-short excl", Style::kHeading);
  for (const PlacementCounts& c : s.demos) {
    char buf[112];
    std::snprintf(buf, sizeof buf, "%s %-7s %8d %9d %9d %4d%s", c.placement == label ? ">" : " ",
                  c.placement.c_str(), c.complete, c.discarded, CutShort(c, s), c.excluded,
                  Recording(c, s) ? " +1" : "");
    v.lines.emplace_back(buf, c.placement == label ? Style::kBold : Style::kNormal);
  }
  if (s.estopped) {
    v.lines.emplace_back("nothing moves until R, y release it", Style::kDim);
  } else if (s.job == RigJob::kIdle) {
    v.lines.emplace_back(s.sim ? "r: record by keys, e: the expert records one"
                               : "r: record; reset the scene like the reference first",
                         Style::kDim);
  } else if (s.job == RigJob::kRecording) {
    v.lines.emplace_back("centre the plant on the +, c closes once, Enter keeps", Style::kDim);
  }
  AddFault(v, s);
  ImagePanel live{"live", s.live, s.live_version};
  live.crosshair = true;  // the task: the plant on the image centre
  v.images.push_back(live);
  ImagePanel reference{"reference " + label, s.reference, s.reference_version};
  // While recording the live view comes first: where both would be too small
  // to centre the plant (80x24), the reference gives way.
  reference.optional = s.job == RigJob::kRecording;
  v.images.push_back(reference);
  return v;
}

}  // namespace bc::app::console
