#include "app/console/console_app.hpp"

#include <filesystem>
#include <fstream>
#include <map>

#include "app/services.hpp"
#include "reports/format.hpp"

namespace bc::app::console {

ConsoleApp::ConsoleApp(ConsoleOptions options)
    : db_path_(options.db_path),
      store_(options.db_path),
      rig_(
          {options.db_path, std::move(options.hardware), std::move(options.gamepad), options.seed}),
      trainer_(options.db_path) {
  for (int i = 0; i < kScreenCount; ++i) screens_[i] = MakeScreen(static_cast<ScreenId>(i));
  collect_ = static_cast<CollectScreen*>(screens_[static_cast<int>(ScreenId::kCollect)].get());
  snapshot_.sim = rig_.sim();
  snapshot_.arm = rig_.ArmDescription();
  snapshot_.camera = rig_.CameraDescription();
  snapshot_.teleop = rig_.keyboard().Describe() + (rig_.sim() ? " (+ sim expert)" : "");
  snapshot_.db_path = std::filesystem::absolute(db_path_).string();
  rig_.SetPlacement(collect_->offset());
  Refresh();
}

ConsoleApp::~ConsoleApp() { Shutdown(); }

void ConsoleApp::Shutdown() {
  trainer_.Shutdown();
  rig_.Shutdown();
}

bool ConsoleApp::HandleKey(int key) {
  const std::optional<Action> a = MapKey(screen_, key);
  return a ? HandleAction(*a) : true;
}

bool ConsoleApp::HandleAction(Action action) {
  std::vector<Command> commands;
  std::optional<KeyResult> r = HandleGlobal(action, screen_, commands);
  if (!r) r = screens_[static_cast<int>(screen_)]->HandleKey(action, snapshot_, commands);
  for (const Command& c : commands) Execute(c);
  if (r->kind == KeyResult::kClosed) return false;
  if (r->kind == KeyResult::kSwitch) screen_ = r->target;
  return true;
}

void ConsoleApp::Execute(const Command& c) {
  snapshot_.notice.clear();
  std::visit(
      [this](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, cmd::EmergencyStop>) {
          rig_.EmergencyStop();
        } else if constexpr (std::is_same_v<T, cmd::SetPlacement>) {
          rig_.SetPlacement(x.offset);
        } else if constexpr (std::is_same_v<T, cmd::StartRecording>) {
          if (!rig_.StartRecording(x.offset, x.expert)) snapshot_.notice = "the arm is busy";
        } else if constexpr (std::is_same_v<T, cmd::StopRecording>) {
          rig_.StopRecording(x.keep, x.rerecord);
        } else if constexpr (std::is_same_v<T, cmd::Teleop>) {
          rig_.keyboard().Nudge(x.joint, x.direction);
        } else if constexpr (std::is_same_v<T, cmd::Halt>) {
          rig_.keyboard().Halt();
        } else if constexpr (std::is_same_v<T, cmd::Home>) {
          if (!rig_.Home()) snapshot_.notice = "the arm is busy";
        } else if constexpr (std::is_same_v<T, cmd::StartTraining>) {
          if (!trainer_.Start(x.plan)) snapshot_.notice = "training is already running";
        } else if constexpr (std::is_same_v<T, cmd::CancelTraining>) {
          trainer_.Cancel();
        } else if constexpr (std::is_same_v<T, cmd::StartTrial>) {
          if (!rig_.StartTrial(x.model_id, x.offset, x.paced)) snapshot_.notice = "the arm is busy";
        } else if constexpr (std::is_same_v<T, cmd::AbortTrial>) {
          rig_.AbortTrial();
        } else if constexpr (std::is_same_v<T, cmd::Score>) {
          rig_.Score(x.success);
        } else if constexpr (std::is_same_v<T, cmd::Export>) {
          const std::string text = reports::RenderReport(LoadReportData(store_, std::nullopt),
                                                         x.format, reports::Section::kTable1);
          std::ofstream out(x.path, std::ios::binary);
          out << text;
          out.close();
          snapshot_.notice = out ? "wrote " + std::filesystem::absolute(x.path).string()
                                 : "cannot write " + x.path;
        }
      },
      c);
}

void ConsoleApp::Refresh() {
  const RigStatus rs = rig_.Status();
  snapshot_.job = rs.job;
  snapshot_.ticks = rs.ticks;
  snapshot_.closures = rs.closures;
  snapshot_.trial_steps = rs.trial_steps;
  snapshot_.awaiting_score = rs.awaiting_score;
  snapshot_.estopped = rs.estopped;
  snapshot_.joints = rs.joints;
  snapshot_.joints_ok = rs.joints_ok;
  snapshot_.last_fault = rs.fault;
  snapshot_.last_demo = rs.last_demo;
  snapshot_.last_trial = rs.last_trial;
  snapshot_.since_last_demo_s =
      rs.last_demo_end
          ? std::chrono::duration<double>(std::chrono::steady_clock::now() - *rs.last_demo_end)
                .count()
          : -1.0;
  if (rs.frame_version != snapshot_.live_version) {
    Frame f;
    std::uint64_t version = 0;
    if (rig_.CopyFrame(f, version)) {
      snapshot_.live = f;
      snapshot_.live_version = version;
    }
  }
  snapshot_.train = trainer_.State();
  const std::uint64_t train_version = trainer_.store_version();
  if (rs.store_version != seen_rig_version_ || train_version != seen_train_version_) {
    seen_rig_version_ = rs.store_version;
    seen_train_version_ = train_version;
    LoadStore();
    reference_offset_ = 99.0;
  }
  if (collect_->offset() != reference_offset_) LoadReference();
}

void ConsoleApp::LoadStore() {
  try {
    std::map<std::string, PlacementCounts> by;
    snapshot_.demo_total = 0;
    for (const DemoInfo& d : store_.ListDemos()) {
      PlacementCounts& c = by[d.placement];
      c.placement = d.placement;
      switch (d.status) {
        case DemoStatus::kComplete:
          ++c.complete;
          break;
        case DemoStatus::kDiscarded:
          ++c.discarded;
          break;
        case DemoStatus::kCutShort:
          ++c.cut_short;
          break;
        case DemoStatus::kRecording:
          ++c.recording;
          break;
      }
      ++snapshot_.demo_total;
    }
    snapshot_.demos.clear();
    for (auto& [label, c] : by) snapshot_.demos.push_back(c);
    const std::vector<TrialInfo> trials = store_.ListTrials();
    std::map<std::int64_t, std::pair<int, int>> kn;
    for (const TrialInfo& t : trials) {
      if (t.outcome == TrialOutcome::kRunning) continue;
      auto& [k, n] = kn[t.model_id];
      k += t.outcome == TrialOutcome::kSuccess;
      ++n;
    }
    snapshot_.models.clear();
    for (const ModelRecord& m : store_.ListModels()) {
      ModelSummary s;
      s.id = m.id;
      s.rep = m.rep;
      s.demos = static_cast<int>(m.train_demo_ids.size());
      s.test_mse = m.test_mse.overall;
      s.successes = kn[m.id].first;
      s.trials = kn[m.id].second;
      snapshot_.models.push_back(s);
    }
    snapshot_.trial_total = static_cast<int>(trials.size());
    snapshot_.recent_trials.assign(trials.end() - std::min<std::size_t>(trials.size(), 8),
                                   trials.end());
    snapshot_.table1_preview = reports::RenderReport(
        LoadReportData(store_, std::nullopt), reports::Format::kTable, reports::Section::kTable1);
  } catch (const std::exception& e) {
    snapshot_.last_fault = e.what();
  }
}

void ConsoleApp::LoadReference() {
  reference_offset_ = collect_->offset();
  const std::string label = PlacementLabel(reference_offset_);
  snapshot_.reference.reset();
  ++snapshot_.reference_version;
  try {
    for (const DemoInfo& d : store_.ListDemos()) {
      if (d.placement != label || d.status != DemoStatus::kComplete) continue;
      std::vector<FrameRecord> frames = store_.LoadFrames(d.id);
      if (frames.empty()) continue;
      snapshot_.reference = frames.front().frame;
      return;
    }
  } catch (const std::exception& e) {
    snapshot_.last_fault = e.what();
  }
}

}  // namespace bc::app::console
