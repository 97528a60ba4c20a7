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
};

/// Actions every screen shares (quit, e-stop, screen switching); nullopt when
/// `action` is not one of them.
std::optional<KeyResult> HandleGlobal(Action action, ScreenId current, std::vector<Command>& out);

/// Placements offered for collection and trials: left, right and three
/// never-demonstrated offsets.
const std::vector<double>& PlacementChoices();

std::unique_ptr<Screen> MakeStationScreen();
std::unique_ptr<Screen> MakeCollectScreen();
std::unique_ptr<Screen> MakeTrainScreen();
std::unique_ptr<Screen> MakeTrialsScreen();
std::unique_ptr<Screen> MakeReportsScreen();
std::unique_ptr<Screen> MakeScreen(ScreenId id);

/// "[#####.....]" of `width` cells; "▁▃▇" of the last `width` values scaled to their range.
std::string ProgressBar(double fraction, int width);
std::string Sparkline(const std::deque<double>& values, int width);

/// The collect screen's extra state the tests look at.
class CollectScreen : public Screen {
 public:
  ScreenId id() const override { return ScreenId::kCollect; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  double offset() const { return PlacementChoices()[placement_]; }

 private:
  int placement_ = 0;
};

/// Train form: representation, demo count (or sweep), epochs, min steps, seed.
class TrainScreen : public Screen {
 public:
  enum Field { kRep, kDemos, kEpochs, kMinSteps, kSeed, kFieldCount };
  ScreenId id() const override { return ScreenId::kTrain; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  /// The models Start would train, given the store's complete demos.
  std::vector<TrainRequest> Plan(const StationSnapshot& s) const;

 private:
  int field_ = 0;
  int rep_ = 0;  // delta, position, both
  // Defaults are the command line's: 8 demos, 30 epochs, at least 300 steps.
  int demos_ = 5;      // index into kDemoChoices; the last is the sweep
  int epochs_ = 5;     // index into kEpochChoices
  int min_steps_ = 2;  // index into kMinStepChoices
  int seed_ = 0;
};

/// Trials form: model, placement, pace (sim); live run and scoring.
class TrialsScreen : public Screen {
 public:
  enum Field { kModel, kPlacement, kPace, kFieldCount };
  ScreenId id() const override { return ScreenId::kTrials; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;

 private:
  int field_ = 0;
  int model_ = -1;  // index into s.models; -1: the newest
  int placement_ = 0;
  bool paced_ = true;
};

class ReportsScreen : public Screen {
 public:
  ScreenId id() const override { return ScreenId::kReports; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
  std::string path() const;

 private:
  int format_ = 0;  // csv, latex, markdown
};

class StationScreen : public Screen {
 public:
  ScreenId id() const override { return ScreenId::kStation; }
  KeyResult HandleKey(Action action, const StationSnapshot& s, std::vector<Command>& out) override;
  View Draw(const StationSnapshot& s) const override;
};

}  // namespace bc::app::console
