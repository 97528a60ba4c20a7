#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "app/console/screens/screen_text.hpp"
#include "app/console/screens/screens.hpp"

namespace bc::app::console {

const std::vector<double>& PlacementChoices() {
  static const std::vector<double> p = {-1.0, 1.0, -0.5, 0.0, 0.5};
  return p;
}

const std::vector<sim::Bench>& BenchChoices() {
  static const std::vector<sim::Bench> b = {sim::Bench::FromSeed(1), sim::Bench::FromSeed(2),
                                            sim::Bench::FromSeed(3), sim::Bench::Randomised()};
  return b;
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

std::optional<KeyResult> HandleGlobal(Action action, ScreenId current, const StationSnapshot& s,
                                      std::vector<Command>& out) {
  const int i = static_cast<int>(current);
  if (const std::string why = StopRefusal(current, action, s); !why.empty()) {
    out.push_back(cmd::Notice{why});
    return KeyResult::Changed();
  }
  switch (action) {
    case Action::kQuit:
      // Nothing is lost by a key (q or Ctrl-C): what quitting would end is asked first.
      if (const std::string q = QuitQuestion(s); !q.empty()) {
        out.push_back(cmd::Ask{{Question::Kind::kQuit, q, "quit cancelled"}});
        return KeyResult::Changed();
      }
      return KeyResult::Closed();
    case Action::kEmergencyStop:
      out.push_back(cmd::EmergencyStop{});
      return KeyResult::Changed();
    case Action::kReleaseStop:
      if (!s.estopped) {
        out.push_back(cmd::Notice{"no emergency stop is latched"});
      } else {
        out.push_back(cmd::Ask{{Question::Kind::kReleaseStop,
                                "release the E-STOP? y releases (nothing moves), else kept",
                                "release cancelled: E-STOP still latched"}});
      }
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

std::string Screen::Refusal(Action, const StationSnapshot&) const { return ""; }

std::string QuitQuestion(const StationSnapshot& s) {
  if (s.train.running) return "training runs: quit and lose it? y/n";
  if (s.job == RigJob::kRecording) {
    return "recording: quit and keep " + std::to_string(s.ticks) + " frames as cut short? y/n";
  }
  if (s.job == RigJob::kTrial) return "trial running: quit and store it as aborted? y/n";
  return "";
}

std::string QuitKeeps(const StationSnapshot& s) {
  std::vector<std::string> parts;
  if (s.train.running) parts.push_back("the training run was cancelled (models stored so far kept)");
  if (s.job == RigJob::kRecording) {
    parts.push_back("the demo was kept as cut short (" + std::to_string(s.ticks) + " frames)");
  }
  if (s.job == RigJob::kTrial) parts.push_back("the trial was stored as aborted");
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out.empty() ? "nothing was running" : out;
}

std::string StopRefusal(ScreenId screen, Action action, const StationSnapshot& s) {
  if (!s.estopped) return "";
  if (MovesArm(screen, action)) return kEstopRefusal;
  return "";
}

std::string RefusalNow(const Screen& screen, Action action, const StationSnapshot& s) {
  if (std::string why = StopRefusal(screen.id(), action, s); !why.empty()) return why;
  std::string why = screen.Refusal(action, s);
  // A key that ends the rig's job (keep a demo, abort a trial) has nothing to
  // end once the stop ended it: say the stop, not "start one with ...".
  if (!why.empty() && s.estopped && EndsRigJob(screen.id(), action)) return kEstopRefusal;
  return why;
}

KeyResult Dispatch(Screen& screen, Action action, const StationSnapshot& s,
                   std::vector<Command>& out) {
  if (std::optional<KeyResult> r = HandleGlobal(action, screen.id(), s, out)) return *r;
  if (const std::string why = RefusalNow(screen, action, s); !why.empty()) {
    out.push_back(cmd::Notice{why});
    return KeyResult::Changed();
  }
  return screen.HandleKey(action, s, out);
}

std::string EstopBanner(const StationSnapshot& s, int width) {
  if (!s.estopped || width <= 0) return "";
  const std::string tail =
      s.question.kind == Question::Kind::kReleaseStop ? " | release? y/n" : " | R releases";
  std::vector<std::string> choices;  // best first
  if (s.held_ok) {
    const std::string full = "E-STOP: held at " + PoseText(s.held, false);
    const std::string brief = "E-STOP: held at " + PoseText(s.held, true);
    choices = {full + tail, brief + tail, brief};
    if (ExplainStop(s)) {
      const std::string what = std::string("STOP (") + kControlledStop + "): held at ";
      choices.insert(choices.begin(),
                     {what + PoseText(s.held, false) + tail, what + PoseText(s.held, true) + tail});
    }
  } else if (s.stop_failed) {
    choices = {"E-STOP: the stop FAILED (" + s.estop_fault + "); cut the arm's power" + tail,
               "E-STOP: the stop FAILED (" + s.estop_fault + ")"};
  } else {
    choices = {"E-STOP: stopped, pose unknown (" + s.estop_fault + ")" + tail};
  }
  for (const std::string& c : choices) {
    if (static_cast<int>(c.size()) <= width) return c;
  }
  return choices.back().substr(0, width);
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
