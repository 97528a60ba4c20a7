#include "app/console/console_app.hpp"

#include <filesystem>
#include <map>

#include "app/common/output_file.hpp"
#include "app/services/benches.hpp"
#include "app/services/report_data.hpp"
#include "app/sweep/console_work.hpp"
#include "reports/format.hpp"

namespace bc::app::console {

ConsoleApp::ConsoleApp(ConsoleOptions options)
    : now_(std::move(options.now)),
      db_path_(options.db_path),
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
  snapshot_.export_name = std::filesystem::path(db_path_).stem().string();
  rig_.SetPlacement(collect_->offset());
  rig_.SetBench(collect_->bench());
  Refresh();
}

ConsoleApp::~ConsoleApp() { Shutdown(); }

void ConsoleApp::Shutdown() {
  trainer_.Shutdown();
  rig_.Shutdown();
}

View ConsoleApp::Draw() const {
  const Screen& screen = *screens_[static_cast<int>(screen_)];
  if (!help_open_) return screen.Draw(snapshot_);
  View v;
  v.lines = HelpOverlay(screen_, [&](Action a) { return RefusalNow(screen, a, snapshot_); });
  return v;
}

std::vector<Line> ConsoleApp::KeyLine(int width, int rows) const {
  if (snapshot_.question.open()) return QuestionLines(width);
  if (help_open_) return {Line("any key closes help")};
  const Screen& screen = *screens_[static_cast<int>(screen_)];
  return KeyLines(
      screen_, width, rows, [&](Action a) { return RefusalNow(screen, a, snapshot_); },
      snapshot_.estopped);
}

std::vector<Line> ConsoleApp::QuestionLines(int width) const {
  std::vector<Line> lines;
  const Question& q = snapshot_.question;
  if (!q.open()) return lines;
  // Whole: wrapped at spaces within the width, the last row a column short.
  for (const std::string& l : WrapWords(q.text, std::max(1, width - 1))) {
    lines.emplace_back(l, Style::kWarn);
  }
  lines.emplace_back(q.kind == Question::Kind::kQuit
                         ? "y or Ctrl-C: quit   SPC: STOP   any other key: stay"
                         : "y: yes   SPC: STOP (no)   any other key: no",
                     Style::kDim);
  return lines;
}

void ConsoleApp::SetTerminalSize(int cols, int rows) {
  const std::string small = TooSmallMessage(cols, rows);
  if (small == snapshot_.too_small) return;
  snapshot_.too_small = small;
  if (small.empty()) return;
  help_open_ = false;
  // Only the stop and quit act here: a question they do not ask is not
  // left open for a key typed at a screen that cannot show it.
  if (snapshot_.question.open() && snapshot_.question.kind != Question::Kind::kQuit) {
    const std::string declined = snapshot_.question.declined;
    snapshot_.question = {};
    SetNotice(declined);
  }
}

std::vector<Line> ConsoleApp::TooSmallView(int width) const {
  std::vector<Line> lines;
  const auto add = [&](const std::string& text, Style style) {
    for (const std::string& l : WrapWords(text, std::max(1, width))) lines.emplace_back(l, style);
  };
  const StationSnapshot& s = snapshot_;
  if (s.estopped) {
    // R does not act at this size: the banner without "| R releases".
    std::string banner = EstopBanner(s, 1000);
    for (const std::string tail : {" | R releases", " | release? y/n"}) {
      if (banner.ends_with(tail)) banner.resize(banner.size() - tail.size());
    }
    add(banner + " (R releases at 80x24 or larger)", Style::kBad);
  } else {
    add(std::string("no stop latched (") + (s.job == RigJob::kIdle ? "idle" : JobName(s.job)) +
            (s.train.running ? ", training" : "") + "): SPC stops the arm",
        Style::kBold);
  }
  if (s.question.open()) {
    for (const Line& l : QuestionLines(width)) lines.push_back(l);
  }
  add(s.too_small, Style::kNormal);
  add("only SPC (stop) and q (quit) act at this size", Style::kDim);
  if (!s.notice.empty()) add(s.notice, Style::kWarn);
  return lines;
}

const char* ConsoleApp::JobName(RigJob job) {
  switch (job) {
    case RigJob::kRecording:
      return "recording";
    case RigJob::kTrial:
      return "trial running";
    case RigJob::kReplay:
      return "replaying a demo";
    case RigJob::kIdle:
      break;
  }
  return "idle";
}

bool ConsoleApp::HandleKey(int key) {
  const std::optional<Action> a = MapKey(screen_, key);
  if (help_open_) {  // any key closes help; the stop still stops, Ctrl-C still quits
    help_open_ = false;
    if (a == Action::kEmergencyStop) return HandleAction(*a);
    if (key == kKeyCtrlC) return HandleAction(Action::kQuit);  // asks as q does on a screen
    return true;
  }
  if (snapshot_.question.open()) {
    // The one open question takes the key: y says yes, the stop stops (and
    // cancels it), any other key is a no and is not acted on. Ctrl-C again
    // answers the quit question yes: it forces the quit.
    if (a == Action::kEmergencyStop) return HandleAction(*a);  // the stop cancels it
    const Question q = std::exchange(snapshot_.question, {});
    const bool yes = ConfirmsYes(key) || (q.kind == Question::Kind::kQuit && key == kKeyCtrlC);
    if (!yes) {
      Execute(cmd::Notice{q.declined});
      return true;
    }
    switch (q.kind) {
      case Question::Kind::kQuit:
        quit_note_ = QuitKeeps(snapshot_);
        quit_forced_ = key == kKeyCtrlC;
        return false;
      case Question::Kind::kReleaseStop:
        Execute(cmd::ReleaseStop{});
        break;
      case Question::Kind::kBringUp:
        if (const bc::Status s = rig_.ConfirmBringUp(); !s) Execute(cmd::Notice{s.what()});
        break;
      case Question::Kind::kReplaceExport:
        if (q.replace_with) Execute(*q.replace_with);
        break;
      case Question::Kind::kCancelTraining:
        Execute(cmd::CancelTraining{});
        break;
      case Question::Kind::kKeepUnclosed:
        Execute(cmd::StopRecording{true, false});
        break;
      case Question::Kind::kExcludeDemo:
      case Question::Kind::kIncludeDemo:
        try {
          const DemoInfo d = q.kind == Question::Kind::kExcludeDemo
                                 ? store_.ExcludeDemo(q.demo_id, q.reason)
                                 : store_.IncludeDemo(q.demo_id);
          Execute(cmd::Notice{
              "demo " + std::to_string(d.id) +
              (d.excluded ? " excluded: " + d.excluded->reason : std::string(" included again"))});
          LoadStore();
          if (snapshot_.last_demo && snapshot_.last_demo->id == d.id) {
            snapshot_.last_demo->excluded = d.excluded;
          }
        } catch (const std::exception& e) {
          Execute(cmd::Notice{e.what()});
        }
        break;
      case Question::Kind::kReplayDemo:
        if (const bc::Status s = rig_.StartReplay(q.demo_id); !s) Execute(cmd::Notice{s.what()});
        break;
      case Question::Kind::kNone:
        break;
    }
    return true;
  }
  if (!snapshot_.too_small.empty()) {
    // The size gate is the dispatch's, not only the drawing's: at a size that
    // shows nothing but the stop, only the stop and quit (which asks) act.
    if (a == Action::kEmergencyStop || a == Action::kQuit) return HandleAction(*a);
    Execute(cmd::Notice{"refused: terminal too small; only SPC (stop) and q (quit) act"});
    return true;
  }
  if (a == Action::kHelp) {
    help_open_ = true;
    return true;
  }
  return a ? HandleAction(*a) : true;
}

bool ConsoleApp::HandleAction(Action action) {
  std::vector<Command> commands;
  Screen& screen = *screens_[static_cast<int>(screen_)];
  const KeyResult r = Dispatch(screen, action, snapshot_, commands);
  for (const Command& c : commands) Execute(c);
  // A refused key's reason is a state line: it goes when the refusal does
  // ("trial running: a aborts" once the trial ended).
  if (!snapshot_.notice.empty() && snapshot_.notice == RefusalNow(screen, action, snapshot_)) {
    notice_.refused = action;
  }
  if (r.kind == KeyResult::kClosed) return false;
  if (r.kind == KeyResult::kSwitch) screen_ = r.target;
  return true;
}

void ConsoleApp::Execute(const Command& c) {
  SetNotice("");
  std::visit(
      [this](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, cmd::EmergencyStop>) {
          rig_.EmergencyStop();
          CancelQuestion();         // a stop cancels any open question
          CopyStop(rig_.Status());  // the next key already sees the latch
        } else if constexpr (std::is_same_v<T, cmd::Ask>) {
          // Asked, never assumed: the answer is a key typed after it showed.
          // On the modal line only: not also as a notice.
          snapshot_.question = x.question;
          drop_typeahead_ = true;
        } else if constexpr (std::is_same_v<T, cmd::ReleaseStop>) {
          const bc::Status s = rig_.ReleaseStop();
          CopyStop(rig_.Status());
          SetNotice(s ? "E-STOP released; the arm has not moved" : s.what());
        } else if constexpr (std::is_same_v<T, cmd::Notice>) {
          SetNotice(x.text);
        } else if constexpr (std::is_same_v<T, cmd::SetPlacement>) {
          rig_.SetPlacement(x.offset);
        } else if constexpr (std::is_same_v<T, cmd::SetBench>) {
          rig_.SetBench(x.bench);
        } else if constexpr (std::is_same_v<T, cmd::StartRecording>) {
          if (const bc::Status s = rig_.StartRecording(x.offset, x.expert); !s) {
            SetNotice(s.what());
          }
        } else if constexpr (std::is_same_v<T, cmd::StopRecording>) {
          rig_.StopRecording(x.keep, x.rerecord);
        } else if constexpr (std::is_same_v<T, cmd::Teleop>) {
          rig_.keyboard().Nudge(x.joint, x.direction);
        } else if constexpr (std::is_same_v<T, cmd::Halt>) {
          rig_.keyboard().Halt();
        } else if constexpr (std::is_same_v<T, cmd::Home>) {
          if (rig_.NeedsBringUp() && !snapshot_.estopped) {
            // Asked, never assumed: the answer is the next key, and keys
            // typed before the question showed are dropped (typeahead).
            snapshot_.question = {Question::Kind::kBringUp, rig_.BringUpQuestion(),
                                  "bring-up cancelled: nothing moved"};
            drop_typeahead_ = true;
          } else if (const bc::Status s = rig_.Home(); !s) {
            SetNotice(s.what());
          }
        } else if constexpr (std::is_same_v<T, cmd::StartTraining>) {
          // Console work forms an experiment: each model is its cell's one
          // model, a retrain supersedes (app/sweep/console_work.hpp).
          std::vector<TrainRequest> plan = x.plan;
          try {
            const std::int64_t work = ConsoleExperiment(store_, rig_.driver());
            for (TrainRequest& q : plan) {
              q.experiment_id = work;
              q.supersede = true;
              q.driver = rig_.driver();
            }
            if (!trainer_.Start(std::move(plan))) SetNotice("training is already running");
          } catch (const std::exception& e) {
            SetNotice(std::string("training not started: ") + e.what());
          }
        } else if constexpr (std::is_same_v<T, cmd::CancelTraining>) {
          trainer_.Cancel();
        } else if constexpr (std::is_same_v<T, cmd::StartTrial>) {
          if (const bc::Status s = rig_.StartTrial(x.model_id, x.offset, x.paced, x.count, x.seed);
              !s) {
            SetNotice(s.what());
          }
        } else if constexpr (std::is_same_v<T, cmd::ContinueSeries>) {
          rig_.ContinueSeries();
        } else if constexpr (std::is_same_v<T, cmd::AbortTrial>) {
          rig_.AbortTrial();
        } else if constexpr (std::is_same_v<T, cmd::Score>) {
          rig_.Score(x.success);
        } else if constexpr (std::is_same_v<T, cmd::Export>) {
          const std::string text = reports::RenderReport(LoadReportData(store_, std::nullopt),
                                                         x.format, reports::Section::kTable1);
          try {
            const std::filesystem::path folder = std::filesystem::path(x.path).parent_path();
            std::error_code ec;
            if (!folder.empty()) std::filesystem::create_directories(folder, ec);
            if (ec) throw OutputError(OutputProblem::kIo, x.path + ": " + ec.message());
            WriteOutputFile(x.path, text, {x.replace, db_path_});
            SetNotice("wrote " + std::filesystem::absolute(x.path).string());
          } catch (const OutputError& e) {
            // Appeared since the screen looked: export again to be asked.
            SetNotice(e.problem == OutputProblem::kExists
                          ? x.path + " exists now; export again to replace it"
                          : e.what());
          }
        }
      },
      c);
}

void ConsoleApp::Refresh() {
  const RigStatus rs = rig_.Status();
  snapshot_.job = rs.job;
  snapshot_.ticks = rs.ticks;
  snapshot_.closures = rs.closures;
  snapshot_.centred_closures = rs.centred_closures;
  snapshot_.trial_steps = rs.trial_steps;
  snapshot_.awaiting_score = rs.awaiting_score;
  CopyStop(rs);
  snapshot_.joints = rs.joints;
  snapshot_.joints_ok = rs.joints_ok;
  snapshot_.last_fault = rs.fault;
  snapshot_.last_demo = rs.last_demo;
  if (snapshot_.last_demo) {  // as the store has it now (X may have excluded it since)
    const auto at = exclusions_.find(snapshot_.last_demo->id);
    if (at != exclusions_.end()) snapshot_.last_demo->excluded = at->second;
  }
  snapshot_.last_demo_closures = rs.last_demo_closures;
  snapshot_.last_demo_centred = rs.last_demo_centred;
  snapshot_.last_trial = rs.last_trial;
  snapshot_.series_total = rs.series_total;
  snapshot_.series_run = rs.series_run;
  snapshot_.series = rs.series;
  snapshot_.awaiting_placement = rs.awaiting_placement;
  if (rs.series_total > 0 &&
      (rs.series_offset != snapshot_.series_offset || snapshot_.trial_reference_version == 0)) {
    snapshot_.series_offset = rs.series_offset;
    snapshot_.trial_reference = FirstFrameAt(rs.series_offset);
    ++snapshot_.trial_reference_version;
  }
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
  snapshot_.recording_placement =
      rs.job == RigJob::kRecording ? PlacementLabel(collect_->offset()) : std::string();
  if (collect_->Observe(snapshot_)) rig_.SetPlacement(collect_->offset());
  snapshot_.existing_exports.clear();
  for (const std::string& p : ReportsScreen::ExportPaths(snapshot_.export_name)) {
    if (OutputTargetExists(p)) snapshot_.existing_exports.push_back(p);
  }
  // What a rig job ended with (home: where it got) is a notice like any other.
  if (rs.notice != seen_rig_notice_) {
    seen_rig_notice_ = rs.notice;
    if (!rs.notice.empty()) SetNotice(rs.notice);
  }
  ExpireMessages();
}

std::chrono::steady_clock::time_point ConsoleApp::Now() const {
  return now_ ? now_() : std::chrono::steady_clock::now();
}

void ConsoleApp::SetNotice(std::string text, std::optional<Action> refused) {
  snapshot_.notice = std::move(text);
  notice_ = {screen_, Now(), refused};
}

void ConsoleApp::ExpireMessages() {
  if (!snapshot_.notice.empty()) {
    const Screen& screen = *screens_[static_cast<int>(notice_.screen)];
    const bool stale =
        notice_.screen != screen_ || Now() - notice_.made >= kNoticeLife ||
        (notice_.refused && RefusalNow(screen, *notice_.refused, snapshot_) != snapshot_.notice);
    if (stale) SetNotice("");
  }
  // An open question says what it asks about as it is now, not as it was.
  Question& q = snapshot_.question;
  if (q.kind == Question::Kind::kQuit) {
    q.text = QuitQuestion(snapshot_);
    if (q.text.empty()) q.text = "nothing runs now: quit? y/n";
  } else if (q.kind == Question::Kind::kCancelTraining) {
    if (!snapshot_.train.running) {
      q = {};
      SetNotice("training ended: nothing to cancel");
    } else {
      q.text = CancelTrainingQuestion(snapshot_);
    }
  }
}

void ConsoleApp::CancelQuestion() {
  if (!snapshot_.question.open()) return;
  SetNotice("E-STOP: " + std::exchange(snapshot_.question, {}).declined);
}

void ConsoleApp::CopyStop(const RigStatus& rs) {
  // A stop latched elsewhere (the gamepad's button) cancels the question too.
  if (rs.stops > snapshot_.stops) CancelQuestion();
  snapshot_.estopped = rs.estopped;
  snapshot_.stops = rs.stops;
  snapshot_.held_ok = rs.held_ok;
  snapshot_.stop_failed = rs.stop_failed;
  snapshot_.held = rs.held;
  snapshot_.estop_fault = rs.estop_fault;
  if (!rs.estopped && snapshot_.question.kind == Question::Kind::kReleaseStop) {
    snapshot_.question = {};
  }
}

void ConsoleApp::LoadStore() {
  try {
    std::map<std::string, PlacementCounts> by;
    snapshot_.demo_total = 0;
    snapshot_.pool.clear();
    exclusions_.clear();
    for (const DemoInfo& d : store_.ListDemos()) {
      exclusions_[d.id] = d.excluded;
      if (d.driver != rig_.driver()) continue;  // what this console trains on
      PlacementCounts& c = by[d.placement];
      c.placement = d.placement;
      ++snapshot_.demo_total;
      if (d.excluded) {
        ++c.excluded;
        continue;
      }
      if (d.status == DemoStatus::kComplete)
        snapshot_.pool.push_back({d.id, d.offset, d.frame_count});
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
    }
    snapshot_.demos.clear();
    for (auto& [label, c] : by) snapshot_.demos.push_back(c);
    const std::vector<TrialInfo> trials = store_.ListTrials();
    std::map<std::int64_t, reports::SuccessCount> kn;
    for (const TrialInfo& t : trials) kn[t.model_id].Add(t.outcome);
    snapshot_.models.clear();
    for (const ModelRecord& m : store_.ListModels()) {
      ModelSummary s;
      s.id = m.id;
      s.rep = m.rep;
      s.demos = static_cast<int>(m.train_demo_ids.size());
      s.test_mse = m.test_mse.overall;
      s.success = kn[m.id];
      s.superseded_by = m.superseded_by;
      snapshot_.models.push_back(s);
    }
    snapshot_.trial_total = static_cast<int>(trials.size());
    snapshot_.recent_trials.assign(trials.end() - std::min<std::size_t>(trials.size(), 8),
                                   trials.end());
    // Table I of this console's work (one model per cell), else what
    // `report` shows by default.
    std::optional<std::int64_t> scope = DefaultReportScope(store_);
    for (const ExperimentRecord& e : store_.ListExperiments()) {
      if (IsConsoleWork(e) && ConsoleWorkDriver(e) == rig_.driver()) scope = e.id;
    }
    snapshot_.table1 = reports::BuildTable1(LoadReportData(store_, scope));
  } catch (const std::exception& e) {
    snapshot_.last_fault = e.what();
  }
}

void ConsoleApp::LoadReference() {
  reference_offset_ = collect_->offset();
  snapshot_.reference = FirstFrameAt(reference_offset_);
  ++snapshot_.reference_version;
}

std::optional<Frame> ConsoleApp::FirstFrameAt(double offset) {
  const std::string label = PlacementLabel(offset);
  try {
    for (const DemoInfo& d : store_.ListDemos()) {
      if (d.placement != label || d.status != DemoStatus::kComplete) continue;
      std::vector<FrameRecord> frames = store_.LoadFrames(d.id);
      if (!frames.empty()) return frames.front().frame;
    }
  } catch (const std::exception& e) {
    snapshot_.last_fault = e.what();
  }
  return std::nullopt;
}

}  // namespace bc::app::console
