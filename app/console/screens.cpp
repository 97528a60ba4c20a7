#include "app/console/screens.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace bc::app::console {
namespace {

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
  std::string a = "joints", b = "      ";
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

void AddFault(View& v, const StationSnapshot& s) {
  if (s.estopped) v.lines.emplace_back("EMERGENCY STOP: arm holding its pose", Style::kBad);
  if (!s.last_fault.empty()) v.lines.emplace_back("last fault: " + s.last_fault, Style::kBad);
  if (!s.notice.empty()) v.lines.emplace_back(s.notice, Style::kWarn);
}

std::string JobText(const StationSnapshot& s) {
  switch (s.job) {
    case RigJob::kIdle:
      return "idle";
    case RigJob::kRecording:
      return "RECORDING";
    case RigJob::kTrial:
      return "TRIAL";
  }
  return "";
}

std::string DemoLine(const DemoInfo& d) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "demo %lld %s %s, %d frames, %.1f Hz",
                static_cast<long long>(d.id), d.placement.c_str(),
                std::string(ToString(d.status)).c_str(), d.frame_count, d.achieved_hz);
  return buf;
}

std::string TrialLine(const TrialInfo& t) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "trial %lld model %lld %s: %zu closure%s, %s%s%s",
                static_cast<long long>(t.id), static_cast<long long>(t.model_id),
                t.placement.c_str(), t.closures.size(), t.closures.size() == 1 ? "" : "s",
                std::string(ToString(t.outcome)).c_str(),
                t.reason == FailureReason::kNone ? "" : " ",
                t.reason == FailureReason::kNone ? "" : std::string(ToString(t.reason)).c_str());
  return buf;
}

Style OutcomeStyle(TrialOutcome o) {
  return o == TrialOutcome::kSuccess   ? Style::kGood
         : o == TrialOutcome::kFailure ? Style::kBad
                                       : Style::kWarn;
}

std::string ModelLine(const ModelSummary& m) {
  char buf[120];
  std::snprintf(buf, sizeof buf, "model %lld %-8s N=%-3d test %6.2fe-3  success %d/%d",
                static_cast<long long>(m.id), std::string(ToString(m.rep)).c_str(), m.demos,
                m.test_mse * 1e3, m.successes, m.trials);
  return buf;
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

constexpr int kDemoChoices[] = {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64};
constexpr int kDemoChoiceCount = static_cast<int>(std::size(kDemoChoices));  // + the sweep
constexpr int kEpochChoices[] = {1, 2, 5, 10, 20, 30, 50};
constexpr int kMinStepChoices[] = {20, 100, 300, 1000};
constexpr const char* kRepNames[] = {"delta", "position", "both"};

int CompleteDemos(const StationSnapshot& s) {
  int n = 0;
  for (const PlacementCounts& c : s.demos) n += c.complete;
  return n;
}

/// Size of the train part of the 80/10/10 split of `n` demos (split.hpp).
int TrainPart(int n) {
  if (n < 3) return 0;
  const int ten = std::max(1, static_cast<int>(std::lround(n / 10.0)));
  return n - 2 * ten;
}

}  // namespace

const std::vector<double>& PlacementChoices() {
  static const std::vector<double> p = {-1.0, 1.0, -0.5, 0.0, 0.5};
  return p;
}

std::string ProgressBar(double fraction, int width) {
  fraction = std::clamp(std::isfinite(fraction) ? fraction : 0.0, 0.0, 1.0);
  const int full = static_cast<int>(std::lround(fraction * width));
  return "[" + std::string(full, '#') + std::string(width - full, '.') + "]";
}

std::string Sparkline(const std::deque<double>& values, int width) {
  static constexpr const char* kBars[] = {"▁", "▂", "▃", "▄", "▅", "▆", "▇", "█"};
  const int n = std::min<int>(width, static_cast<int>(values.size()));
  if (n == 0) return "";
  const auto first = values.end() - n;
  const auto [lo, hi] = std::minmax_element(first, values.end());
  std::string out;
  for (auto it = first; it != values.end(); ++it) {
    const double t = *hi > *lo ? (*it - *lo) / (*hi - *lo) : 0.5;
    out += kBars[std::clamp(static_cast<int>(t * 7.999), 0, 7)];
  }
  return out;
}

std::optional<KeyResult> HandleGlobal(Action action, ScreenId current, std::vector<Command>& out) {
  const int i = static_cast<int>(current);
  switch (action) {
    case Action::kQuit:
      return KeyResult::Closed();
    case Action::kEmergencyStop:
      out.push_back(cmd::EmergencyStop{});
      return KeyResult::Changed();
    case Action::kNextScreen:
      return KeyResult::Switch(static_cast<ScreenId>((i + 1) % kScreenCount));
    case Action::kPrevScreen:
      return KeyResult::Switch(static_cast<ScreenId>((i + kScreenCount - 1) % kScreenCount));
    case Action::kGoStation:
      return KeyResult::Switch(ScreenId::kStation);
    case Action::kGoCollect:
      return KeyResult::Switch(ScreenId::kCollect);
    case Action::kGoTrain:
      return KeyResult::Switch(ScreenId::kTrain);
    case Action::kGoTrials:
      return KeyResult::Switch(ScreenId::kTrials);
    case Action::kGoReports:
      return KeyResult::Switch(ScreenId::kReports);
    default:
      return std::nullopt;
  }
}

// ---------------------------------------------------------------- Station
KeyResult StationScreen::HandleKey(Action action, const StationSnapshot& s,
                                   std::vector<Command>& out) {
  if (action == Action::kHome && s.job == RigJob::kIdle) {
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
  v.lines.push_back(Line("status  ", Style::kDim)
                        .Add(JobText(s), s.job == RigJob::kIdle ? Style::kGood : Style::kWarn)
                        .Add(s.estopped ? "  E-STOP" : "", Style::kBad));
  AddJoints(v, s);
  v.lines.emplace_back("");
  v.lines.emplace_back("demos by placement  complete discarded cut-short", Style::kHeading);
  if (s.demos.empty())
    v.lines.emplace_back("  none yet: record some on the Collect screen (2)", Style::kDim);
  for (const PlacementCounts& c : s.demos) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "  %-17s %8d %9d %9d", c.placement.c_str(), c.complete,
                  c.discarded, c.cut_short + c.recording);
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

// ---------------------------------------------------------------- Collect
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
}  // namespace

KeyResult CollectScreen::HandleKey(Action action, const StationSnapshot& s,
                                   std::vector<Command>& out) {
  const bool recording = s.job == RigJob::kRecording;
  const auto nudge = [&](int joint, double dir) {
    if (!recording) return KeyResult::Unchanged();
    out.push_back(cmd::Teleop{joint, dir});
    return KeyResult::Changed();
  };
  switch (action) {
    case Action::kRecord:
      if (s.job != RigJob::kIdle) return KeyResult::Unchanged();
      out.push_back(cmd::StartRecording{offset(), false});
      return KeyResult::Changed();
    case Action::kExpertDemo:
      if (s.job != RigJob::kIdle || !s.sim) return KeyResult::Unchanged();
      out.push_back(cmd::StartRecording{offset(), true});
      return KeyResult::Changed();
    case Action::kStopKeep:
      if (!recording) return KeyResult::Unchanged();
      out.push_back(cmd::StopRecording{true, false});
      // Balanced collection: the next demo goes to the other side.
      if (placement_ < 2) {
        placement_ = 1 - placement_;
        out.push_back(cmd::SetPlacement{offset()});
      }
      return KeyResult::Changed();
    case Action::kDiscardRerecord:
      if (!recording) return KeyResult::Unchanged();
      out.push_back(cmd::StopRecording{false, true});
      return KeyResult::Changed();
    case Action::kNextPlacement:
      if (recording) return KeyResult::Unchanged();
      placement_ = (placement_ + 1) % static_cast<int>(PlacementChoices().size());
      out.push_back(cmd::SetPlacement{offset()});
      return KeyResult::Changed();
    case Action::kHome:
      if (s.job != RigJob::kIdle) return KeyResult::Unchanged();
      out.push_back(cmd::Home{});
      return KeyResult::Changed();
    case Action::kHalt:
      out.push_back(cmd::Halt{});
      return KeyResult::Changed();
    default:
      for (const JointKey& k : kJointKeys) {
        if (k.action == action) return nudge(k.joint, k.sign);
      }
      return KeyResult::Unchanged();
  }
}

View CollectScreen::Draw(const StationSnapshot& s) const {
  View v;
  const std::string label = PlacementLabel(offset());
  v.lines.push_back(
      Line("Collect", Style::kHeading).Add("   placement ").Add(label, Style::kSelected));
  Line state("state   ", Style::kDim);
  if (s.job == RigJob::kRecording) {
    state.Add("RECORDING", Style::kBad)
        .Add("  tick " + std::to_string(s.ticks) + "  " + Seconds(s.ticks * kTickSeconds));
  } else if (s.job == RigJob::kIdle) {
    state.Add("ready", Style::kGood);
    if (s.since_last_demo_s >= 0) state.Add("   reset timer " + Seconds(s.since_last_demo_s));
  } else {
    state.Add("busy: trial running", Style::kWarn);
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
  v.lines.emplace_back("placement  complete discarded cut-short", Style::kHeading);
  for (const PlacementCounts& c : s.demos) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s %-9s %8d %9d %9d", c.placement == label ? ">" : " ",
                  c.placement.c_str(), c.complete, c.discarded, c.cut_short + c.recording);
    v.lines.emplace_back(buf, c.placement == label ? Style::kBold : Style::kNormal);
  }
  if (s.job == RigJob::kIdle) {
    v.lines.emplace_back(s.sim ? "r: record with the keyboard, e: the scripted expert records one"
                               : "r: record; reset the scene like the reference first",
                         Style::kDim);
  } else if (s.job == RigJob::kRecording) {
    v.lines.emplace_back("centre the plant, c closes once, Enter keeps the demo", Style::kDim);
  }
  AddFault(v, s);
  v.images.push_back({"live", s.live, s.live_version});
  v.images.push_back({"reference " + label, s.reference, s.reference_version});
  return v;
}

// ---------------------------------------------------------------- Train
std::vector<TrainRequest> TrainScreen::Plan(const StationSnapshot& s) const {
  std::vector<int> counts;
  if (demos_ == kDemoChoiceCount) {
    const int most = TrainPart(CompleteDemos(s));
    for (int n = 2; n <= most; n *= 2) counts.push_back(n);
    if (counts.empty() && most >= 1) counts.push_back(most);
  } else {
    counts.push_back(kDemoChoices[demos_]);
  }
  std::vector<ActionRep> reps;
  if (rep_ != 1) reps.push_back(ActionRep::kDelta);
  if (rep_ != 0) reps.push_back(ActionRep::kPosition);
  std::vector<TrainRequest> plan;
  for (int n : counts) {
    for (ActionRep r : reps) {
      TrainRequest q;
      q.rep = r;
      q.demos = n;
      q.epochs = kEpochChoices[epochs_];
      q.min_steps = kMinStepChoices[min_steps_];
      q.seed = static_cast<std::uint64_t>(seed_);
      q.split_seed = 0;
      plan.push_back(q);
    }
  }
  return plan;
}

KeyResult TrainScreen::HandleKey(Action action, const StationSnapshot& s,
                                 std::vector<Command>& out) {
  if (MoveField(action, field_, kFieldCount)) return KeyResult::Changed();
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
      if (s.train.running) return KeyResult::Unchanged();
      switch (field_) {
        case kRep:
          rep_ = Step(rep_, 3, action);
          break;
        case kDemos:
          demos_ = Step(demos_, kDemoChoiceCount + 1, action);
          break;
        case kEpochs:
          epochs_ = Step(epochs_, static_cast<int>(std::size(kEpochChoices)), action);
          break;
        case kMinSteps:
          min_steps_ = Step(min_steps_, static_cast<int>(std::size(kMinStepChoices)), action);
          break;
        case kSeed:
          seed_ = std::max(0, seed_ + (action == Action::kValueUp ? 1 : -1));
          break;
      }
      return KeyResult::Changed();
    case Action::kStart: {
      if (s.train.running) return KeyResult::Unchanged();
      std::vector<TrainRequest> plan = Plan(s);
      if (plan.empty()) return KeyResult::Unchanged();
      out.push_back(cmd::StartTraining{std::move(plan)});
      return KeyResult::Changed();
    }
    case Action::kCancel:
      if (!s.train.running) return KeyResult::Unchanged();
      out.push_back(cmd::CancelTraining{});
      return KeyResult::Changed();
    default:
      return KeyResult::Unchanged();
  }
}

View TrainScreen::Draw(const StationSnapshot& s) const {
  View v;
  const int complete = CompleteDemos(s);
  v.lines.push_back(Line("Train", Style::kHeading)
                        .Add("   " + std::to_string(complete) + " complete demos, train part " +
                             std::to_string(TrainPart(complete))));
  AddField(v, field_ == kRep, "representation", kRepNames[rep_]);
  std::string demos;
  if (demos_ == kDemoChoiceCount) {
    demos = "sweep";
    for (const TrainRequest& q : Plan(s)) {
      if (q.rep == (rep_ == 1 ? ActionRep::kPosition : ActionRep::kDelta)) {
        demos += " " + std::to_string(q.demos);
      }
    }
  } else {
    demos = std::to_string(kDemoChoices[demos_]);
  }
  AddField(v, field_ == kDemos, "demos N", demos);
  AddField(v, field_ == kEpochs, "epochs", std::to_string(kEpochChoices[epochs_]));
  AddField(v, field_ == kMinSteps, "min steps", std::to_string(kMinStepChoices[min_steps_]));
  AddField(v, field_ == kSeed, "seed", std::to_string(seed_));
  v.lines.emplace_back("");
  const TrainState& t = s.train;
  if (t.running) {
    const nn::TrainProgress& p = t.progress;
    const double done =
        p.epochs > 0
            ? (p.epoch - 1 + static_cast<double>(p.batch) / std::max(1, p.batches)) / p.epochs
            : 0.0;
    v.lines.push_back(
        Line("training ", Style::kWarn)
            .Add(t.what + "  (" + std::to_string(t.job) + "/" + std::to_string(t.jobs) + ")"));
    v.lines.emplace_back(ProgressBar(done, 30) + Fmt(" %3.0f%%", 100 * done));
    char buf[128];
    std::snprintf(buf, sizeof buf, "epoch %d/%d  batch %d/%d  loss %.4f  ETA %s", p.epoch, p.epochs,
                  p.batch, p.batches, p.loss, Seconds(p.eta_seconds).c_str());
    v.lines.emplace_back(buf);
    v.lines.push_back(Line("loss ", Style::kDim).Add(Sparkline(t.losses, 40), Style::kGood));
  } else {
    v.lines.emplace_back(Plan(s).empty() ? "not enough complete demos to train (need 3+)"
                                         : "Enter trains " + std::to_string(Plan(s).size()) +
                                               " model(s) in the background",
                         Style::kDim);
    if (!t.losses.empty()) {
      v.lines.push_back(Line("loss ", Style::kDim).Add(Sparkline(t.losses, 40), Style::kGood));
    }
  }
  if (!t.message.empty()) v.lines.emplace_back(t.message, Style::kBold);
  v.lines.emplace_back("");
  v.lines.emplace_back("models", Style::kHeading);
  const std::size_t shown = std::min<std::size_t>(s.models.size(), 6);
  for (std::size_t i = s.models.size() - shown; i < s.models.size(); ++i) {
    v.lines.emplace_back("  " + ModelLine(s.models[i]));
  }
  AddFault(v, s);
  return v;
}

// ---------------------------------------------------------------- Trials
KeyResult TrialsScreen::HandleKey(Action action, const StationSnapshot& s,
                                  std::vector<Command>& out) {
  const int models = static_cast<int>(s.models.size());
  const int model = model_ < 0 || model_ >= models ? models - 1 : model_;
  if (MoveField(action, field_, kFieldCount)) return KeyResult::Changed();
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
      if (s.job == RigJob::kTrial) return KeyResult::Unchanged();
      if (field_ == kModel && models > 0) model_ = Step(model, models, action);
      if (field_ == kPlacement) {
        placement_ = Step(placement_, static_cast<int>(PlacementChoices().size()), action);
      }
      if (field_ == kPace) paced_ = !paced_;
      return KeyResult::Changed();
    case Action::kStart:
      if (s.job != RigJob::kIdle || models == 0 || s.awaiting_score) return KeyResult::Unchanged();
      out.push_back(
          cmd::StartTrial{s.models[model].id, PlacementChoices()[placement_], paced_ || !s.sim});
      return KeyResult::Changed();
    case Action::kCancel:
      if (s.job != RigJob::kTrial) return KeyResult::Unchanged();
      out.push_back(cmd::AbortTrial{});
      return KeyResult::Changed();
    case Action::kScoreSuccess:
    case Action::kScoreFailure:
      if (!s.awaiting_score) return KeyResult::Unchanged();
      out.push_back(cmd::Score{action == Action::kScoreSuccess});
      return KeyResult::Changed();
    default:
      return KeyResult::Unchanged();
  }
}

View TrialsScreen::Draw(const StationSnapshot& s) const {
  View v;
  v.lines.emplace_back("Trials", Style::kHeading);
  const int models = static_cast<int>(s.models.size());
  const int model = model_ < 0 || model_ >= models ? models - 1 : model_;
  if (models == 0) {
    AddField(v, field_ == kModel, "model", "none: train one (3)");
  } else {
    const ModelSummary& m = s.models[model];
    AddField(v, field_ == kModel, "model",
             std::to_string(m.id) + " " + std::string(ToString(m.rep)) +
                 " N=" + std::to_string(m.demos));
  }
  AddField(v, field_ == kPlacement, "placement", PlacementLabel(PlacementChoices()[placement_]));
  AddField(v, field_ == kPace, "pace",
           !s.sim   ? "wall clock (hardware)"
           : paced_ ? "real time"
                    : "fast (virtual clock)");
  v.lines.emplace_back("");
  if (s.job == RigJob::kTrial) {
    const double left = std::max(0, s.trial_steps - s.ticks) * kTickSeconds;
    v.lines.push_back(
        Line("RUNNING ", Style::kWarn)
            .Add(Fmt("%4.1f s left", left), Style::kBold)
            .Add("   closures ")
            .Add(std::to_string(s.closures), s.closures > 1 ? Style::kBad : Style::kBold));
  } else if (s.awaiting_score) {
    v.lines.push_back(
        Line("Trial over with exactly one closure. Settled on the plant?", Style::kWarn));
    v.lines.push_back(
        Line("y", Style::kSelected).Add(" success   ").Add("n", Style::kSelected).Add(" failure"));
  } else if (s.last_trial) {
    v.lines.push_back(Line("last  ", Style::kDim)
                          .Add(TrialLine(*s.last_trial), OutcomeStyle(s.last_trial->outcome)));
    v.lines.push_back(Line("      scored by " + s.last_trial->scorer, Style::kDim));
  } else {
    v.lines.emplace_back("Enter starts a 10.0 s trial", Style::kDim);
  }
  v.lines.emplace_back("");
  v.lines.emplace_back("success k/n per model", Style::kHeading);
  int listed = 0;
  for (auto it = s.models.rbegin(); it != s.models.rend() && listed < 4; ++it) {
    if (it->trials == 0) continue;
    v.lines.emplace_back("  " + ModelLine(*it));
    ++listed;
  }
  if (listed == 0) v.lines.emplace_back("  no trials yet", Style::kDim);
  v.lines.emplace_back("recent", Style::kHeading);
  const std::size_t shown = std::min<std::size_t>(s.recent_trials.size(), 4);
  for (std::size_t i = s.recent_trials.size() - shown; i < s.recent_trials.size(); ++i) {
    v.lines.emplace_back("  " + TrialLine(s.recent_trials[i]),
                         OutcomeStyle(s.recent_trials[i].outcome));
  }
  AddFault(v, s);
  v.images.push_back({"policy view", s.live, s.live_version});
  return v;
}

// ---------------------------------------------------------------- Reports
namespace {
constexpr reports::Format kFormats[] = {reports::Format::kCsv, reports::Format::kLatex,
                                        reports::Format::kMarkdown};
constexpr const char* kFormatNames[] = {"CSV", "LaTeX", "Markdown"};
constexpr const char* kExtensions[] = {"csv", "tex", "md"};
}  // namespace

std::string ReportsScreen::path() const { return std::string("table1.") + kExtensions[format_]; }

KeyResult ReportsScreen::HandleKey(Action action, const StationSnapshot&,
                                   std::vector<Command>& out) {
  switch (action) {
    case Action::kValueUp:
    case Action::kValueDown:
      format_ = Step(format_, 3, action);
      return KeyResult::Changed();
    case Action::kExport:
      out.push_back(cmd::Export{kFormats[format_], path()});
      return KeyResult::Changed();
    default:
      return KeyResult::Unchanged();
  }
}

View ReportsScreen::Draw(const StationSnapshot& s) const {
  View v;
  v.lines.emplace_back("Reports: Table I (MSE x1e-3, success k/n)", Style::kHeading);
  AddField(v, true, "export as", std::string(kFormatNames[format_]) + " -> " + path());
  v.lines.emplace_back("");
  std::size_t start = 0;
  while (start < s.table1_preview.size()) {
    std::size_t end = s.table1_preview.find('\n', start);
    if (end == std::string::npos) end = s.table1_preview.size();
    v.lines.emplace_back(s.table1_preview.substr(start, end - start));
    start = end + 1;
  }
  AddFault(v, s);
  return v;
}

std::unique_ptr<Screen> MakeStationScreen() { return std::make_unique<StationScreen>(); }
std::unique_ptr<Screen> MakeCollectScreen() { return std::make_unique<CollectScreen>(); }
std::unique_ptr<Screen> MakeTrainScreen() { return std::make_unique<TrainScreen>(); }
std::unique_ptr<Screen> MakeTrialsScreen() { return std::make_unique<TrialsScreen>(); }
std::unique_ptr<Screen> MakeReportsScreen() { return std::make_unique<ReportsScreen>(); }

std::unique_ptr<Screen> MakeScreen(ScreenId id) {
  switch (id) {
    case ScreenId::kStation:
      return MakeStationScreen();
    case ScreenId::kCollect:
      return MakeCollectScreen();
    case ScreenId::kTrain:
      return MakeTrainScreen();
    case ScreenId::kTrials:
      return MakeTrialsScreen();
    case ScreenId::kReports:
      return MakeReportsScreen();
  }
  return MakeStationScreen();
}

}  // namespace bc::app::console
