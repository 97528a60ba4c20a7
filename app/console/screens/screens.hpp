#pragma once
// The console's five screens as small state machines (STYLE.md 9): each takes
// named actions, may hand back commands for the console to carry out, and
// draws a View from the latest StationSnapshot. No terminal, no threads, no
// store: they test headless. Not thread-safe (the UI thread owns them).
#include <memory>
#include <optional>
#include <vector>

#include "app/console/keys.hpp"
#include "app/console/snapshot.hpp"
#include "app/console/view.hpp"

namespace bc::app::console {

struct KeyResult {
  enum Kind { kUnchanged, kChanged, kClosed, kSwitch };
  Kind kind = kUnchanged;
  ScreenId target = ScreenId::kStation;  ///< for kSwitch
  static KeyResult Unchanged() { return {kUnchanged, {}}; }
  static KeyResult Changed() { return {kChanged, {}}; }
  static KeyResult Closed() { return {kClosed, {}}; }
  static KeyResult Switch(ScreenId s) { return {kSwitch, s}; }
};

class Screen {
 public:
  virtual ~Screen() = default;
  virtual ScreenId id() const = 0;
  /// One action (already mapped from a key for this screen). Commands go to `out`.
  virtual KeyResult HandleKey(Action action, const StationSnapshot& s,
                              std::vector<Command>& out) = 0;
  virtual View Draw(const StationSnapshot& s) const = 0;
  /// Why `action` does nothing in state `s` ("training running: c cancels"),
  /// or "" when HandleKey would act on it. HandleKey refuses exactly these,
  /// and the key line and help overlay show them.
  virtual std::string Refusal(Action action, const StationSnapshot& s) const;
  /// Sees each new snapshot (the console calls it every tick); true when the
  /// screen changed something the rig must hear of (the collect placement).
  virtual bool Observe(const StationSnapshot&) { return false; }
};

/// One action as the console runs it: HandleGlobal, then a refusal with its
/// reason as a Notice, then the screen's HandleKey.
KeyResult Dispatch(Screen& screen, Action action, const StationSnapshot& s,
                   std::vector<Command>& out);

/// Actions every screen shares (quit, e-stop and its release, screen
/// switching), and the stop's gate: under a latched stop an action that moves
/// the arm (MovesArm) is refused here with a Notice saying why, whatever the
/// screen. nullopt when the screen should handle `action`.
std::optional<KeyResult> HandleGlobal(Action action, ScreenId current, const StationSnapshot& s,
                                      std::vector<Command>& out);

/// The stop's gate, the same for dispatch, the key line and help: under a
/// latched stop an action that moves the arm (MovesArm) says kEstopRefusal;
/// else "".
std::string StopRefusal(ScreenId screen, Action action, const StationSnapshot& s);

/// Why `action` does nothing now on `screen`: the stop's gate, then the
/// screen's own reason (a key that ends the rig's job says the stop when the
/// stop ended it). Dispatch refuses exactly these, and the console draws the
/// key line and help from it, so a key drawn as available acts.
std::string RefusalNow(const Screen& screen, Action action, const StationSnapshot& s);

/// What quitting now would lose or cut short, asked as y/n ("training runs:
/// quit and lose it? y/n"); "" when nothing runs (quit at once).
std::string QuitQuestion(const StationSnapshot& s);
/// "cancel training delta N=4 at 40% (epoch 2/5) and lose it? y/n", as the
/// run is now (the console redraws the open question from it each frame).
std::string CancelTrainingQuestion(const StationSnapshot& s);
/// What a quit now keeps, for the line printed once the terminal is back.
std::string QuitKeeps(const StationSnapshot& s);

/// The header under a latched stop, what the arm did, within `width` columns:
/// "E-STOP: held at base +0.20 shoulder -0.25 ..." (shorter names when narrow),
/// or that the stop failed. Empty when not stopped.
std::string EstopBanner(const StationSnapshot& s, int width);

/// Placements offered for collection and trials: left, right and three
/// never-demonstrated offsets.
const std::vector<double>& PlacementChoices();

/// Benches offered for sim demos: the default fixed bench first (bench:1),
/// two other fixed ones, then the randomised scenes.
const std::vector<sim::Bench>& BenchChoices();

std::unique_ptr<Screen> MakeStationScreen();
std::unique_ptr<Screen> MakeCollectScreen();
std::unique_ptr<Screen> MakeTrainScreen();
std::unique_ptr<Screen> MakeTrialsScreen();
std::unique_ptr<Screen> MakeReportsScreen();
std::unique_ptr<Screen> MakeScreen(ScreenId id);

/// "[#####.....]" of `width` cells; "▁▃▇" of the last `width` values scaled to their range.
std::string ProgressBar(double fraction, int width);
std::string Sparkline(const std::deque<double>& values, int width);

/// Collect. The placement follows one rule, shown on the screen: n toggles
/// left/right, p steps through the intermediate offsets, and after a demo is
/// kept at left or right (keyboard or expert alike) the next goes to the other
/// side; discarded or cut-short demos are redone at the same placement. The
/// bench (sim) is chosen with b and shown beside the placement.
class CollectScreen : public Screen {
 public:
  ScreenId id() const override { return ScreenId::kCollect; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  std::string Refusal(Action action, const StationSnapshot& s) const override;
  bool Observe(const StationSnapshot& s) override;
  double offset() const { return PlacementChoices()[placement_]; }
  const sim::Bench& bench() const { return BenchChoices()[bench_]; }

 private:
  int placement_ = 0;
  int bench_ = 0;                          // index into BenchChoices()
  std::optional<std::int64_t> seen_demo_;  ///< last_demo id already followed
  bool seen_any_ = false;
};

/// Train form: representation, demo count (or sweep), epochs, min steps, seed.
class TrainScreen : public Screen {
 public:
  enum Field { kRep, kDemos, kEpochs, kMinSteps, kSeed, kFieldCount };
  ScreenId id() const override { return ScreenId::kTrain; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  std::string Refusal(Action action, const StationSnapshot& s) const override;
  /// The models Start would train, given the store's complete demos.
  std::vector<TrainRequest> Plan(const StationSnapshot& s) const;
  /// The demo counts the form offers: those the split of the store's complete
  /// demos can serve (1.. MaxTrainDemos), then 0 for the sweep.
  static std::vector<int> DemoChoices(const StationSnapshot& s);
  /// The demo count the form shows (0: the sweep), within DemoChoices.
  int demos(const StationSnapshot& s) const;

 private:
  int field_ = 0;
  int rep_ = 0;  // delta, position, both
  // Defaults are the command line's: 8 demos, 30 epochs, at least 300 steps.
  int demos_ = 8;      // wanted count (0: the sweep); shown as the nearest choice
  int epochs_ = 5;     // index into kEpochChoices
  int min_steps_ = 2;  // index into kMinStepChoices
  int seed_ = 0;
};

/// "5 trials: 3/4 success [0.30, 0.95] (1 aborted, not counted)": a series'
/// outcomes, k/n of the scored ones with their Wilson 95% interval.
std::string SeriesSummary(int run, const reports::SuccessCount& c);

/// Trials form: model, placement, trials per Enter, pace (sim); the live run,
/// the hardware's "place the plant" between a series' trials, scoring, and the
/// rerun of a trial that was not counted.
class TrialsScreen : public Screen {
 public:
  enum Field { kModel, kPlacement, kPace, kCount, kFieldCount };
  static constexpr int kMaxSeries = 50;  ///< trials per Enter, 1..kMaxSeries
  ScreenId id() const override { return ScreenId::kTrials; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  std::string Refusal(Action action, const StationSnapshot& s) const override;

 private:
  int field_ = 0;
  int model_ = -1;  // index into s.models; -1: the newest
  int placement_ = 0;
  int count_ = 1;
  bool paced_ = true;
};

/// `text` broken at spaces into lines of at most `width` columns (a longer
/// word stands alone on its line).
std::vector<std::string> WrapWords(const std::string& text, int width);

/// Table I for the Reports screen within `width` (>= 62) columns: the
/// export's cells under two-level headers, and its note on the trials not
/// counted in k/n, wrapped.
std::vector<Line> Table1Preview(const std::vector<reports::Table1Row>& rows, int width);
/// Success rate and test MSE against demo count as two braille charts side
/// by side (2x4 dots a cell, log2 x axis, log y for MSE), delta and position
/// in their own colours; nothing when no cell has a trial or an MSE.
std::vector<Line> Table1Charts(const std::vector<reports::Table1Row>& rows);

class ReportsScreen : public Screen {
 public:
  /// The preview's width: an 80-column terminal, less the cell curses leaves.
  static constexpr int kPreviewWidth = 78;
  ScreenId id() const override { return ScreenId::kReports; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  std::string Refusal(Action action, const StationSnapshot& s) const override;
  /// exports/<name>-table1.<ext>: the export of the current format, for the
  /// snapshot's export_name (its folder is created on export).
  std::string path(const StationSnapshot& s) const;
  /// Every file the screen can export to (one per format) for `name`,
  /// relative to the working folder.
  static std::vector<std::string> ExportPaths(const std::string& name);

 private:
  int format_ = 0;  // csv, latex, markdown
};

class StationScreen : public Screen {
 public:
  ScreenId id() const override { return ScreenId::kStation; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  std::string Refusal(Action action, const StationSnapshot& s) const override;
};

}  // namespace bc::app::console
