#include "app/console/screens/screen_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bc::app::console {

std::string Fmt(const char* f, double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string Seconds(double s) { return Fmt("%.1f s", s); }

void AddJoints(View& v, const StationSnapshot& s) {
  if (!s.joints_ok) {
    v.lines.emplace_back("joints  (no reading)", Style::kDim);
    return;
  }
  // The board's read-back (SSC-32U QP, or the simulated board's ramp): the
  // commanded pulse, never the servo's angle (docs/hardware.md).
  v.lines.emplace_back("joints  commanded, not measured: a stalled servo reads as arrived",
                       Style::kDim);
  std::string a = "      ", b = "      ";
  for (int j = 0; j < kJointCount; ++j) {
    static constexpr const char* kShort[] = {"base", "shld", "elbw", "wrst", "rot", "grip"};
    const std::string name = kShort[j];
    std::string& line = j < 3 ? a : b;
    char buf[32];
    std::snprintf(buf, sizeof buf, " %-4s%+6.2f", name.c_str(), s.joints[j]);
    line += buf;
  }
  v.lines.emplace_back(a);
  v.lines.emplace_back(b);
}

/// "base +0.20 shoulder -0.25 ..." of `q`, long or short joint names.
std::string PoseText(const Joints& q, bool short_names) {
  static constexpr const char* kLong[] = {"base", "shoulder", "elbow", "wrist", "rotate", "grip"};
  static constexpr const char* kShort[] = {"base", "shld", "elbw", "wrst", "rot", "grip"};
  std::string out;
  for (int j = 0; j < kJointCount; ++j) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%s %+.2f", j == 0 ? "" : " ",
                  short_names ? kShort[j] : kLong[j], q[j]);
    out += buf;
  }
  return out;
}

/// The first stop on hardware says what the software stop is (docs/hardware.md).
bool ExplainStop(const StationSnapshot& s) { return !s.sim && s.stops <= 1; }

/// What the stop did, for the body of a screen (the header has the pose).
std::string EstopLine(const StationSnapshot& s) {
  const std::string note = ExplainStop(s) ? std::string("; ") + kControlledStop : "";
  if (!s.estop_fault.empty() && !s.held_ok) {
    return "EMERGENCY STOP latched; the stop reported: " + s.estop_fault + note;
  }
  return "EMERGENCY STOP: the arm holds its pose" + note;
}

void AddFault(View& v, const StationSnapshot& s) {
  // Pinned: drawn under the screen's text even when that text runs past the
  // window, so a stop, a fault or the answer to a key is never pushed off.
  if (s.estopped) v.pinned.emplace_back(EstopLine(s), Style::kBad);
  if (!s.last_fault.empty()) v.pinned.emplace_back("last fault: " + s.last_fault, Style::kBad);
  // The notice lasts while it is true (ConsoleApp: its screen, a few
  // seconds, a refusal while it holds); an open question is on the modal
  // line, never here.
  if (!s.notice.empty()) v.pinned.emplace_back(s.notice, Style::kWarn);
}

std::string JobText(const StationSnapshot& s) {
  switch (s.job) {
    case RigJob::kIdle:
      return "idle";
    case RigJob::kRecording:
      return "RECORDING";
    case RigJob::kTrial:
      return "TRIAL";
    case RigJob::kReplay:
      return "REPLAY";
  }
  return "";
}

std::string DemoLine(const DemoInfo& d) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "demo %lld %s %s, %d frames, ", static_cast<long long>(d.id),
                d.placement.c_str(), std::string(ToString(d.status)).c_str(), d.frame_count);
  std::string out = buf;
  // The simulator's own clock runs as fast as it computes: no rate to show.
  out += d.clock == "virtual" ? std::string("virtual clock") : Fmt("%.1f Hz", d.achieved_hz);
  if (!d.source.empty()) out += ", " + d.source;
  if (d.excluded) out += ", EXCLUDED";
  return out;
}

std::string TrialLine(const TrialInfo& t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "trial %lld model %lld %s: %zu closure%s, %s%s%s",
                static_cast<long long>(t.id), static_cast<long long>(t.model_id),
                t.placement.c_str(), t.closures.size(), t.closures.size() == 1 ? "" : "s",
                std::string(ToString(t.outcome)).c_str(),
                // A stopped trial's outcome says it all ("aborted", not "aborted aborted").
                !IsScored(t.outcome) || t.reason == FailureReason::kNone ? "" : " ",
                !IsScored(t.outcome) || t.reason == FailureReason::kNone
                    ? ""
                    : std::string(ToString(t.reason)).c_str());
  return buf;
}

Style OutcomeStyle(TrialOutcome o) {
  return o == TrialOutcome::kSuccess   ? Style::kGood
         : o == TrialOutcome::kFailure ? Style::kBad
                                       : Style::kWarn;  // running, aborted, e-stopped: not scored
}

std::string ModelLine(const ModelSummary& m) {
  char buf[120];
  // Within the text column beside a panel at 80x24 (47 columns, indented 2).
  std::snprintf(buf, sizeof buf, "model %lld %-8s N=%-3d test %.2fe-3  k/n %d/%d",
                static_cast<long long>(m.id), std::string(ToString(m.rep)).c_str(), m.demos,
                m.test_mse * 1e3, m.success.successes, m.success.trials);
  const int stopped = m.success.aborted + m.success.estopped;
  if (m.superseded_by) {
    return std::string(buf) + " superseded by " + std::to_string(*m.superseded_by);
  }
  return stopped > 0 ? buf + std::string(" (+") + std::to_string(stopped) + " stopped)" : buf;
}

void AddField(View& v, bool selected, const std::string& name, const std::string& value) {
  Line l;
  l.Add(selected ? "> " : "  ", Style::kBold);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%-15s", name.c_str());
  l.Add(buf);
  l.Add("< " + value + " >", selected ? Style::kSelected : Style::kNormal);
  v.lines.push_back(l);
}

int Step(int index, int count, Action a) {
  if (a == Action::kValueUp) return (index + 1) % count;
  return (index + count - 1) % count;
}

/// Up/Down between a form's fields (wrapping); false for any other action.
bool MoveField(Action a, int& field, int count) {
  if (a == Action::kFieldUp) {
    field = (field + count - 1) % count;
    return true;
  }
  if (a == Action::kFieldDown) {
    field = (field + 1) % count;
    return true;
  }
  return false;
}

int CompleteDemos(const StationSnapshot& s) {
  int n = 0;
  for (const PlacementCounts& c : s.demos) n += c.complete;
  return n;
}

/// The cut-short count of a placement row: a demo still being recorded there
/// is not cut short (an earlier session's orphan is).
int CutShort(const PlacementCounts& c, const StationSnapshot& s) {
  const int live = s.job == RigJob::kRecording && c.placement == s.recording_placement ? 1 : 0;
  return c.cut_short + std::max(0, c.recording - live);
}

bool Recording(const PlacementCounts& c, const StationSnapshot& s) {
  return s.job == RigJob::kRecording && c.placement == s.recording_placement;
}

/// Why a key that moves the rig waits: the job in progress, or "" when idle.
std::string Busy(const StationSnapshot& s) {
  switch (s.job) {
    case RigJob::kIdle:
      return "";
    case RigJob::kRecording:
      return "recording: Enter keeps, d discards (screen 2)";
    case RigJob::kTrial:
      return "trial running: a aborts (screen 4)";
    case RigJob::kReplay:
      return "replaying a demo: Space stops it";
  }
  return "";
}

}  // namespace bc::app::console
